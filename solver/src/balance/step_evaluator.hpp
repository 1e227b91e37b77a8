#pragma once
// The bushing at one step of the period, evaluated at a state h with rates r
// (docs/model.md §11): both gears' films of each gap at the film thickness
// the state, the gears' shaping and the faces' deformation give, their loads
// and derivatives, the asperity contact, the elastic deformation of the new
// pressures, and the equilibrium's residual. Gap A: the floating bushing's
// plane (h0, h1, h2); N = 4, gap B: the solid bearing at the uniform rigid
// gap h_B, on gap A's grids (its face is the mirror of the block's: the
// same Reynolds problem, docs/model.md §11).
#include <memory>

#include "balance/bushing_balance.hpp"
#include "balance/step_eval.hpp"
#include "balance/step_geometry.hpp"
#include "balance/tabulated_contact.hpp"
#include "march/deformation_state.hpp"
#include "march/thermal_shape.hpp"
#include "march/thermal_state.hpp"
#include "march/warm_starts.hpp"

namespace egm::march {

template <int N>
class StepEvaluator {
 public:
  using Vec = VecN<N>;
  StepEvaluator(const Design& d, const OperatingCondition& op, const ModelOptions& o, const GearPair& pair,
                StepGeometries& geometry, WarmStarts& warm, DeformationState<N>& deformation,
                const ThermalState<N>& thermal, const ThermalShape<N>& shape, const BushingBalance<N>& balance);
  // Films, contact and the equilibrium's residual at state h with rates r.
  // With `relax_deformation` (the settling) the step's deformation moves by
  // ehd_relaxation towards the one of the new pressures; without (the
  // implicit step, which accelerates it itself) it is left as it is. Either
  // way E.deformation_change is the max |u_new - u| and E.u_new u_new.
  // Without `responses` gap A's linear responses are not solved for, and E's
  // damping and film stiffness are left zero (for a film whose loads are not
  // balanced: the quasi-static temperatures).
  StepEval<N> eval(int step, const Vec& h, const Vec& r, bool relax_deformation = true, bool responses = true);
  // The film thickness's range over gap `gap`'s films of an evaluation, with
  // the film's boundary (film_thickness_range, the gear's shaping held).
  FilmThicknessRange film_range(const StepEval<N>& E, int step, int gap) const;
  int film_solves() const { return film_solves_; }
  double phi(int step) const { return geometry_.built(step).phi; }  // the step's shaft angle (rad)
  // the composite roughness the flow factors see (0: smooth)
  double sigma() const { return sigma_; }
  bool contact_active() const { return contact_.active(); }

 private:
  // Each gear's film problem of a gap at the step: gap A's from the geometry
  // and the plane, gap B's from gap A's (its films share the grids, the
  // boundaries and the sliding) at the uniform gap hb.
  void gap_a_problem(int step, int g, const Vec& h, const Vec& r, FilmProblem& pr) const;
  void gap_b_problem(int step, int g, double hb, double rb, const FilmProblem& pa, FilmProblem& pr) const;
  // Solves a gap's films and integrates their loads; false (E.message) if one fails.
  bool solve_gap(int step, int gap, const Vec& h, const Vec& r, bool responses, StepEval<N>& E);
  // The loads of one gear's film over each cell's exact film part
  // (GapGrid::film_load_area_m2): film cells and the film slivers of the
  // patch cells beside them, there at the patch pressure the film meets.
  void integrate_loads(const GapGrid& gg, const FilmProblem& pr, const FilmSolution& S,
                       const std::vector<std::vector<double>>& modes, bool responses, GapEval& G, int g,
                       double* hsum, double* asum) const;
  // The EHD update: the deformation of the new film + contact pressures.
  void update_deformation(int step, bool relax, StepEval<N>& E);
  // The residual and its derivatives from the gaps' loads, with the casing friction.
  void assemble(const StepGeometry& sg, const Vec& r, StepEval<N>& E) const;

  const Design& d_;
  OperatingCondition op_;
  const ModelOptions& o_;
  const GearPair& pair_;
  StepGeometries& geometry_;
  WarmStarts& warm_;
  DeformationState<N>& deformation_;
  const ThermalState<N>& thermal_;
  const ThermalShape<N>& shape_;
  const BushingBalance<N>& balance_;
  double sigma_ = 0;
  std::unique_ptr<ContactLaw> law_;
  TabulatedContact contact_;
  double contact_threshold_ = 0;  // contact pressure (Pa) above which a film cell counts as in contact
  int film_solves_ = 0;
};

}  // namespace egm::march
