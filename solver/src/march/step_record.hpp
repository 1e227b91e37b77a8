#pragma once
// What the march records of each step it takes (StepRecord): the state and
// rates, the loads on the bushing, the equilibrium's residual, and each gap's
// film metrics (docs/model.md §13), with the period's films kept for the
// leakage power's refinement at the mesh.
#include <array>
#include <utility>
#include <vector>

#include "balance/step_evaluator.hpp"
#include "egm/evaluate.hpp"
#include "egm/fixed_gap.hpp"
#include "march/march.hpp"

namespace egm::march {

// A step's films, problem and solution, kept for the zones' refinement
// (gap A's two gears, then gap B's).
using KeptFilms = std::array<std::pair<FilmProblem, FilmSolution>, 4>;

template <int N>
struct StepRecorder {
  March<N>& M;
  // The record of step s of period `period` (1-based) at its final state h
  // and rates; with verify_step_equilibrium the step is evaluated once more
  // there and that evaluation's loads are recorded. fixed[gap]: each gap's
  // film summary (patch flows, powers, torque) for the snapshot; kept: the
  // films, when the zones are refined.
  StepRecord record(int period, int s, const VecN<N>& h, const VecN<N>& rate, const StepEval<N>& E, int iters,
                    const typename ThermalState<N>::Thermals* T, std::array<FixedGapResult, kGaps<N>>& fixed,
                    KeptFilms* kept);

 private:
  void record_loads(int s, const VecN<N>& h, const VecN<N>& rate, const StepEval<N>& E, StepRecord& rec);
  FixedGapResult summarize(int s, const GapEval& G) const;
  void record_gap(int s, const StepEval<N>& E, int gap, const FixedGapResult& summary, GapStep& g) const;
  void record_temperatures(const StepEval<N>& E, const typename ThermalState<N>::Thermals& T,
                           std::array<FixedGapResult, kGaps<N>>& fixed, StepRecord& rec);
};

}  // namespace egm::march
