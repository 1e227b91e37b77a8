#include "march/leakage_zones.hpp"

#include <algorithm>
#include <chrono>

#include "egm/zoom.hpp"

namespace egm::march {

template <int N>
void refine_leakage_zones(March<N>& M, const FilmOptions& film_options, const std::vector<KeptFilms>& films,
                          std::vector<StepRecord>& period, Result& res) {
  const auto t0 = std::chrono::steady_clock::now();
  Metrics& m = res.metrics;
  std::string failure;
  for (std::size_t s = 0; s < period.size(); ++s)
    for (int slot = 0; slot < kFaces<N>; ++slot) {
      const auto& [pr, sol] = films[s][slot];
      if (sol.p_pa.empty()) continue;
      const GapGrid& gg = *M.geometry.built(static_cast<int>(s)).gg[slot % 2];
      const ZoomResult z = zoom_leakage_power(M.d, M.pair, gg, pr, sol, film_options, M.op.speed_rad_per_s, M.o.zoom);
      m.zoom_levels = std::max(m.zoom_levels, z.levels);
      m.zoom_fine_solves += z.fine_solves;
      m.zoom_cavitated_edge_cells += z.cavitated_edge_cells;
      if (!z.ok) {
        ++m.zoom_failures;
        if (failure.empty()) failure = "step " + std::to_string(s + 1) + ": " + z.message;
        continue;
      }
      period[s].gaps[slot / 2].leakage_power_w += z.correction_w;
      if (s + 1 == period.size()) {
        FixedGapResult& snap = slot < 2 ? res.snapshot : res.snapshot_b;
        snap.gears[slot % 2].zoom = z;
        snap.gears[slot % 2].leakage_power_w += z.correction_w;
        snap.leakage_power_w += z.correction_w;
      }
    }
  // the history's last period alike
  if (res.history.size() >= period.size())
    std::copy(period.begin(), period.end(), res.history.end() - static_cast<std::ptrdiff_t>(period.size()));
  if (m.zoom_failures)
    res.message += (res.message.empty() ? "" : "; ") + std::string("the mesh zones' refinement of the leakage power failed at ") +
                   std::to_string(m.zoom_failures) + " gear step(s), the face grid's value kept (" + failure + ")";
  m.zoom_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template void refine_leakage_zones<3>(March<3>&, const FilmOptions&, const std::vector<KeptFilms>&,
                                      std::vector<StepRecord>&, Result&);
template void refine_leakage_zones<4>(March<4>&, const FilmOptions&, const std::vector<KeptFilms>&,
                                      std::vector<StepRecord>&, Result&);

}  // namespace egm::march
