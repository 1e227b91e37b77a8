#pragma once
// The Swift-Stieber cavitation model of the film solver (docs/model.md §5).
#include <vector>

#include "egm/film.hpp"

namespace egm::cavitation {

// Swift-Stieber (Reynolds condition): solve, clamp every film cell whose
// pressure fell below p_cav at p_cav (as an extra Dirichlet patch), re-solve,
// until no free cell is below p_cav. Not mass conserving: the flow absorbed
// by the clamped cells is the net flow error it reports.
FilmSolution solve_swift_stieber(const FilmProblem& pr, const FilmOptions& o, const std::vector<std::vector<double>>* modes,
                                 const std::vector<std::vector<double>>* gap_modes);

}  // namespace egm::cavitation
