// The film thickness of a gear's gap (egm/gap.hpp, docs/model.md §2): the
// bushing's rigid plane through its three tracking points plus the gear
// face's shaping (docs/model.md §1), and their rates.
#include <cmath>

#include "egm/gap.hpp"

namespace egm {

double rigid_gap(const BushingState& s, double d, double R, Vec2 p) {
  return p.x * (2 * s.h2_m - s.h1_m - s.h0_m) / (2 * (d + R)) + p.y * (s.h1_m - s.h0_m) / (2 * R) +
         0.5 * (s.h0_m + s.h1_m);
}

double rigid_gap_rate(const BushingState& s, double d, double R, Vec2 p) {
  return p.x * (2 * s.dh2_m_per_s - s.dh1_m_per_s - s.dh0_m_per_s) / (2 * (d + R)) +
         p.y * (s.dh1_m_per_s - s.dh0_m_per_s) / (2 * R) + 0.5 * (s.dh0_m_per_s + s.dh1_m_per_s);
}

namespace {
// Position within the pitch sector, 0 at the trailing edge, 1 at the leading edge.
double sector_fraction(const GearPair& pair, int gear, double theta) {
  const double pitch = 2 * kPi / pair.gear().teeth();
  const double dir = pair.angular_velocity(gear, 1.0) > 0 ? 1.0 : -1.0;
  double rel = std::fmod(wrap_2pi(theta) + 0.5 * pitch, pitch) - 0.5 * pitch;  // [-pitch/2, pitch/2)
  return 0.5 + dir * rel / pitch;
}
bool shaped(const Design& d, int gear) { return gear == 0 ? d.shaping.on_drive : d.shaping.on_driven; }
}  // namespace

double shaping_depth(const Design& d, const GearPair& pair, int gear, double theta) {
  const Shaping& sh = d.shaping;
  if (!shaped(d, gear) || sh.wedge_depth_m <= 0) return 0;
  const double s = sector_fraction(pair, gear, theta);
  if (s <= sh.step_fraction) return 0;
  return sh.wedge_depth_m * (s - sh.step_fraction) / (1 - sh.step_fraction);
}

double shaping_slope(const Design& d, const GearPair& pair, int gear, double theta) {
  const Shaping& sh = d.shaping;
  if (!shaped(d, gear) || sh.wedge_depth_m <= 0) return 0;
  const double s = sector_fraction(pair, gear, theta);
  if (s <= sh.step_fraction) return 0;
  const double pitch = 2 * kPi / pair.gear().teeth();
  const double dir = pair.angular_velocity(gear, 1.0) > 0 ? 1.0 : -1.0;
  return dir * sh.wedge_depth_m / ((1 - sh.step_fraction) * pitch);
}

void film_thickness(const Design& d, const GearPair& pair, const GapGrid& gg, const BushingState& s,
                    double omega, std::vector<double>& h, std::vector<double>& dhdt) {
  const StructuredGrid& G = gg.grid;
  const double dist = pair.centre_distance(), R = pair.gear().tip_radius();
  const double wg = pair.angular_velocity(gg.gear, omega);
  h.resize(G.cells());
  dhdt.resize(G.cells());
  for (int j = 0; j < G.n_eta; ++j) {
    const double t = G.eta_c(j);
    const double hs = shaping_depth(d, pair, gg.gear, t);
    // Shaping moving past a bushing point: -omega_g dh_s/dtheta, as a difference
    // across the cell so that the jump between sectors is carried too.
    const double dt = G.d_eta();
    const double hs_dt = -wg * (shaping_depth(d, pair, gg.gear, t + 0.5 * dt) -
                                shaping_depth(d, pair, gg.gear, t - 0.5 * dt)) / dt;
    for (int i = 0; i < G.n_xi(); ++i) {
      const int idx = G.index(i, j);
      const Vec2 p = gg.centre_bushing_m[idx];
      h[idx] = rigid_gap(s, dist, R, p) + hs;
      dhdt[idx] = rigid_gap_rate(s, dist, R, p) + hs_dt;
    }
  }
}

}  // namespace egm
