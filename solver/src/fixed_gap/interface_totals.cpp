// One interface's totals from its two gears' results (egm/fixed_gap.hpp).
#include <cmath>
#include <limits>

#include "egm/fixed_gap.hpp"

namespace egm {

void combine_gears(FixedGapResult& R) {
  R.drain_leakage_m3_per_s = R.leakage_power_w = R.shear_power_w = R.torque_n_m = R.film_force_n = 0;
  double mass_net = 0, drain_mass = 0, fx = 0, fy = 0, film_area = 0, cav_area = 0;
  for (const GearGapResult& G : R.gears) {
    if (!G.gap || G.patches.empty()) continue;
    const StructuredGrid& SG = G.gap->grid;
    for (int c = 0; c < SG.cells(); ++c)
      if (G.problem.cell_patch[c] == kFilmCell) {
        film_area += G.problem.film_area(c);
        if (!G.film.cavitated.empty() && G.film.cavitated[c]) cav_area += G.problem.film_area(c);
      }
    R.drain_leakage_m3_per_s += G.drain_leakage_m3_per_s;
    R.leakage_power_w += G.leakage_power_w;
    R.shear_power_w += G.shear_power_w;
    R.torque_n_m += G.torque_n_m;
    R.film_force_n += G.film_force_n;
    fx += G.film_force_n * G.film_force_point_m.x;
    fy += G.film_force_n * G.film_force_point_m.y;
    mass_net += G.net_mass_error_kg_per_s;
    drain_mass += G.film.patch_mass_flow_kg_per_s[GapGrid::kDrain];
  }
  R.cavitated_area_percent = 100 * (film_area > 0 ? cav_area / film_area : 0);
  if (R.film_force_n != 0) R.film_force_point_m = {fx / R.film_force_n, fy / R.film_force_n};
  R.net_flow_error = drain_mass != 0 ? std::abs(mass_net / drain_mass) : std::numeric_limits<double>::infinity();
}

}  // namespace egm
