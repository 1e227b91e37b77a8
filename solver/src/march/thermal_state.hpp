#pragma once
// The film temperatures each step of the period carries (docs/model.md §10):
// one field per face on that step's grid, used by the film solves (viscosity
// and density per cell), updated from the energy equation of the step's films.
#include <string>
#include <vector>

#include "balance/step_eval.hpp"
#include "balance/step_geometry.hpp"
#include "egm/thermal.hpp"

namespace egm::march {

template <int N>
class ThermalState {
 public:
  using Thermals = std::array<ThermalSolution, kFaces<N>>;  // a step's film temperatures, face by face
  ThermalState(const Design& d, const OperatingCondition& op, const ModelOptions& o, int steps)
      : d_(d), op_(op), o_(o), T_(steps) {}
  const std::vector<double>& at(int step, int face) const { return T_[step][face]; }
  FaceFields<N>& at(int step) { return T_[step]; }
  // The energy equation of each face's film of an evaluated step (N = 4:
  // gap B's too; the solid bearing is of the bushing's material, so the same
  // walls), with the asperity friction's heat where `contact`; false (and
  // *msg, the first failure) if one fails.
  bool solve(const StepEval<N>& E, bool contact, Thermals& out, std::string* msg);
  // Replaces step's temperatures by the solutions' film temperatures, relaxed
  // (non-film cells keep the inlet value); returns the largest change (K).
  double set(int step, const Thermals& T, double relax, StepGeometries& geometry);
  // The unrelaxed change set() would make, cell by cell (film cells, in its
  // order), appended to r.
  void append_change(int step, const Thermals& T, StepGeometries& geometry, std::vector<double>* r) const;
  // Step `to`'s temperatures from step `from`'s, turned with the gear: a
  // bushing-fixed field seen from the gear frame moves against the rotation
  // by the cells the gear turns between the two steps.
  void copy(int to, int from, StepGeometries& geometry);
  // The solids' wall conductances k/L of the last solve (gap A's), W/(m^2 K).
  double bushing_conductance() const { return bushing_conductance_; }
  double gear_conductance() const { return gear_conductance_; }
  double time_s() const { return time_s_; }

 private:
  const Design& d_;
  OperatingCondition op_;
  const ModelOptions& o_;
  std::vector<FaceFields<N>> T_;  // per step of the period
  double bushing_conductance_ = 0, gear_conductance_ = 0;
  double time_s_ = 0;
};

}  // namespace egm::march
