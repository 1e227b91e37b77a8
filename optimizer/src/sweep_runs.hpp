#pragma once
// The kinds of sweep (egmopt/sweep.hpp), each run from its study: its points
// through run_logged_points (logged_points.hpp), then its table and pictures
// from everything in the log. Each returns 0 if every point succeeded, 1 if
// some failed (recorded with the reason in its table).
#include <ostream>

#include "egm/design.hpp"
#include "egm/image.hpp"
#include "egmopt/sweep.hpp"

namespace egmopt {

// Fluid and asperity load of uniform gaps x roughnesses (load_support.cpp).
int run_load_support(const SweepStudy& st, const egm::Design& base, const SweepArgs& a, std::ostream& out);
// Full evaluations over pressures x speeds x models (operating_points.cpp).
int run_operating_points(const SweepStudy& st, const egm::Design& base, const SweepArgs& a, std::ostream& out);
// Legs of conditions marched in order (sequence.cpp).
int run_sequence(const SweepStudy& st, const egm::Design& base, const SweepArgs& a, std::ostream& out);

// The colours of the sweeps' curves, taken in turn.
inline constexpr egm::img::Rgb kCurveColours[6] = {{31, 119, 180}, {255, 127, 14}, {44, 160, 44},
                                                   {214, 39, 40},  {148, 103, 189}, {140, 86, 75}};

}  // namespace egmopt
