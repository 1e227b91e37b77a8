#pragma once
// Wall time of the film solver's stages (FilmSummary's *_time_s).
#include <chrono>

namespace egm::film {

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace egm::film
