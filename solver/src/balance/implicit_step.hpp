#pragma once
// One implicit (backward Euler) step of the bushing's motion (docs/model.md
// §11): from h_prev to the state at the step's end, R(h, (h - h_prev)/dt) = 0.
#include <string>

#include "balance/step_evaluator.hpp"

namespace egm::march {

// h on entry: the predictor; on return: the state at the end of the step, E
// its last evaluation, *iters the evaluations it took. False (and *msg) if it
// reaches no equilibrium; the step's deformation is then as it was on entry.
template <int N>
bool implicit_step(StepEvaluator<N>& steps, DeformationState<N>& deformation, const BushingBalance<N>& balance,
                   const ModelOptions& o, int step, double dt, const VecN<N>& h_prev, VecN<N>& h, StepEval<N>& E,
                   int* iters, std::string* msg);

}  // namespace egm::march
