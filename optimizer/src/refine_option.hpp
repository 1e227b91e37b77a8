#pragma once
// The grid refinement the verbs accept (--refine, a study's [model] refine).
#include <string>

#include "egm/gap.hpp"
#include "egm/input_error.hpp"

namespace egmopt {

// Geometry and the fixed-gap evaluation take what the grid supports
// (egm::GridOptions::IsValid). A full evaluation (evaluate without
// --fixed-gap-um, each evaluation of an optimization study) marches the film
// through many steps per period, each level 4x the cells of every film solve:
// its cost, not the grid, stops it at this level.
inline constexpr int kMaxFullEvaluationRefine = 3;

// Throws "--refine: expected an integer in [0, max_refine]" unless the grid is
// valid (egm::GridOptions::IsValid) with refine <= max_refine.
inline void check_refine_option(const egm::GridOptions& grid, int max_refine = egm::GridOptions::kMaxRefine) {
  if (!grid.IsValid(nullptr) || grid.refine > max_refine)
    throw egm::InputError("--refine: expected an integer in [0, " + std::to_string(max_refine) + "]");
}

}  // namespace egmopt
