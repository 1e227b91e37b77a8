#pragma once
// The metrics of the last period (docs/model.md §13): period means of the
// steps' records, per gap and for the machine, the deformation's range over
// the film, the torque-loss breakdown and the non-dimensional shear.
#include <vector>

#include "egm/evaluate.hpp"
#include "march/march.hpp"

namespace egm::march {

template <int N>
void compute_metrics(March<N>& M, const std::vector<StepRecord>& period, Result& res);

}  // namespace egm::march
