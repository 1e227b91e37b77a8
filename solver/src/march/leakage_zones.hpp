#pragma once
// The leakage power with the mesh zones refined (docs/model.md §7,
// egm/zoom.hpp), step by step of the last period: each step's films are
// solved again in their zones and the refined local terms replace the face
// grid's; a step whose refinement fails keeps the face grid's value and is
// counted (Result::message says why).
#include <vector>

#include "march/march.hpp"
#include "march/step_record.hpp"

namespace egm::march {

// film_options: the caller's (the zones' solves take the user's film options).
template <int N>
void refine_leakage_zones(March<N>& M, const FilmOptions& film_options, const std::vector<KeptFilms>& films,
                          std::vector<StepRecord>& period, Result& res);

}  // namespace egm::march
