#pragma once
// The period's fields as the bushing sees them (Result::mean_*), on each
// gear's grid at the end angle: a cell holds the mean over the period of
// whatever passed under that bushing point -- h, contact pressure and theta
// over the film passages, p over all passages, and the film temperature.
#include <array>
#include <vector>

#include "balance/step_eval.hpp"
#include "balance/step_geometry.hpp"
#include "egm/evaluate.hpp"
#include "egm/thermal.hpp"

namespace egm::march {

class PeriodAverages {
 public:
  PeriodAverages(StepGeometries& geometry, bool thermal);
  // Adds step s's gap A films (temperatures: its faces' solutions, or null).
  void add(int step, const GapEval& A, const ThermalSolution* temperatures);
  // The means into res.mean_h_m, mean_p_pa, mean_contact_pa, mean_theta
  // (NaN where nothing of the kind passed) and mean_temperature_k.
  void finish(Result& res) const;

 private:
  StepGeometries& geometry_;
  bool thermal_;
  // sums and counts per end-angle cell: h, p, contact pressure, theta, T
  // (film passages: n), p (every passage: np)
  std::array<std::vector<double>, 2> h_, p_, c_, t_, n_, np_, T_;
};

}  // namespace egm::march
