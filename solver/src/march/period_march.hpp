#pragma once
// One period of the bushing's motion (docs/model.md §12): the implicit steps
// over a tooth pitch from h_start, each recorded, with the temperatures of
// its films (thermal model), the monodromy matrix d h_end / d h_start
// propagated through the steps, and, at the period's end, the snapshot and
// the period-averaged fields in the result.
#include <string>
#include <vector>

#include "march/march.hpp"
#include "march/step_record.hpp"

namespace egm::march {

template <int N>
struct PeriodRun {
  bool ok = false;
  std::string message;                 // why not (the step that failed)
  VecN<N> h_end;                       // the state at the period's end
  MatN<N> monodromy = MatN<N>::Identity();
  std::vector<StepRecord> records;     // one per step
  std::vector<typename ThermalState<N>::Thermals> temperatures;  // per step (thermal model)
  std::vector<KeptFilms> films;        // per step, when the zones are refined
};

// Marches period `period` (0-based) from h_start; `rate`: the predictor's
// rates on entry, the last step's on return. res gets the history, the
// snapshot (the last step) and the period-averaged fields.
template <int N>
PeriodRun<N> march_period(March<N>& M, int period, const VecN<N>& h_start, VecN<N>& rate, Result& res);

}  // namespace egm::march
