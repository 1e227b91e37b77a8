#pragma once
// The thermal deformation of the faces (docs/model.md §10): the heat the
// films conduct into the solids over a period -- on the bearing's face
// panels in the bushing frame, over the revolution (rings) on the gears --
// gives each solid's face temperature rise (the lumped law: q L / k above
// the bulk), and the thermal influence matrices the displacement at every
// step's cells. Updated with the temperatures, once per period.
#include <array>
#include <vector>

#include <Eigen/Dense>

#include "balance/step_eval.hpp"
#include "balance/step_geometry.hpp"
#include "egm/ehd.hpp"
#include "march/thermal_state.hpp"

namespace egm::march {

template <int N>
class ThermalShape {
 public:
  using Thermals = typename ThermalState<N>::Thermals;
  ThermalShape(const ModelOptions& o, int steps);
  bool enabled() const { return qb_sum_[0].size() > 0; }
  const std::vector<FaceFields<N>>& all() const { return uT_; }
  const std::vector<double>& at(int step, int face) const { return uT_[step][face]; }
  // Adds a step's heat fluxes into the solids to the current round's sums.
  void add_heat(const StepEval<N>& E, int step, const Thermals& T, StepGeometries& geometry);
  // The face rises from the accumulated fluxes (relaxed) and the
  // displacements at every step; returns the largest change of a cell's
  // thermal displacement (m) and resets the sums. closure: the largest
  // closing change of a film cell (any gap). With apply false: only the
  // change the update would make (unrelaxed); nothing changes but the sums.
  double update(double relax, double bushing_conductance, double gear_conductance, StepGeometries& geometry,
                Metrics* m, double* closure = nullptr, bool apply = true);
  std::array<std::vector<double>, kGaps<N>> bearing_rises() const;
  std::array<std::vector<double>, kFaces<N>> gear_rises() const;
  // A restart's state (MarchState): every step's displacement and the rises.
  FaceFields<N>& at(int step) { return uT_[step]; }
  Eigen::VectorXd& bearing_rise(int gap) { return dTb_[gap]; }
  Eigen::VectorXd& gear_rise(int face) { return dTg_[face]; }

 private:
  // The face panels of gap `gap`'s bearing: the block's (gap A) or the solid bearing's (gap B).
  const PanelGrid& bearing_face(int gap) const;
  // The new rises from this round's heat sums (relaxed from the current), the sums reset.
  void rises_from_heat(double relax, double kb, double kg, StepGeometries& geometry,
                       std::array<Eigen::VectorXd, kGaps<N>>& nb, std::array<Eigen::VectorXd, kFaces<N>>& ng);
  // The displacements of those rises at every step; returns the largest change.
  double displacements(const std::array<Eigen::VectorXd, kGaps<N>>& nb, const std::array<Eigen::VectorXd, kFaces<N>>& ng,
                       StepGeometries& geometry, double* closure, bool apply);

  const ModelOptions& o_;
  std::vector<FaceFields<N>> uT_;                        // per step: displacement per face cell (m)
  std::array<Eigen::VectorXd, kGaps<N>> qb_sum_, dTb_;   // per gap's bearing: heat sum (W) and face rise (K) per panel
  std::array<std::vector<double>, kFaces<N>> qg_sum_, ag_sum_;  // per gear face: heat (W) and area (m^2) per ring
  std::array<Eigen::VectorXd, kFaces<N>> dTg_;           // per gear face: rise per panel (K)
  int heat_steps_ = 0;
};

}  // namespace egm::march
