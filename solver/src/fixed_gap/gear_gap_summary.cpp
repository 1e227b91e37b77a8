// One gear's gap metrics from its solved film (egm/fixed_gap.hpp): patch
// flows, leakage power (docs/model.md §7, refined at the mesh zones by the
// zoom), torque, shear power and film force (docs/model.md §8).
#include "egm/fixed_gap.hpp"

namespace egm {

bool summarize_gear_gap(const GearPair& pair, const OperatingCondition& op, const FilmOptions& fo, GearGapResult& G) {
  const GapGrid& gg = *G.gap;
  if (G.film.p_pa.empty() || G.film.patch_mass_flow_kg_per_s.empty()) return false;
  G.shear = film_shear(G.problem, G.film, fo);
  const StructuredGrid& SG = gg.grid;
  G.patches.clear();
  G.leakage_power_w = 0;
  for (std::size_t k = 0; k < gg.patches.size(); ++k) {
    PatchFlow pf;
    pf.name = gg.patches[k].name;
    pf.pressure_pa = G.problem.patch_pressure_pa[k];
    pf.volume_flow_m3_per_s = G.film.patch_volume_flow_m3_per_s[k];
    pf.mass_flow_kg_per_s = G.film.patch_mass_flow_kg_per_s[k];
    G.leakage_power_w -= G.film.patch_pressure_flow_w[k];
    G.patches.push_back(pf);
  }
  G.face_grid_leakage_power_w = G.leakage_power_w;
  G.zoom = ZoomResult{};
  G.drain_leakage_m3_per_s = G.patches[GapGrid::kDrain].volume_flow_m3_per_s;  // out of the gap into the bore
  // torque resisting the rotation: -sign(w_g) sum r tau_theta dA
  const double wg = pair.angular_velocity(gg.gear, op.speed_rad_per_s);
  double t = 0;
  for (int c = 0; c < SG.cells(); ++c)
    if (G.problem.cell_patch[c] == kFilmCell) t += SG.xi_c(c % SG.n_xi()) * G.shear.tau_eta_pa[c] * G.problem.film_area(c);
  G.torque_n_m = -(wg > 0 ? 1.0 : -1.0) * t;
  G.shear_power_w = G.shear.power_loss_w;
  const FilmForce ff = film_force(G.problem, G.film, op.case_pressure_pa);
  G.film_force_n = ff.force_n;
  G.film_force_point_m = gg.to_bushing({ff.x_m, ff.y_m});
  G.net_mass_error_kg_per_s = G.film.net_mass_error_kg_per_s;
  return true;
}

void refine_leakage_power(const Design& d, const GearPair& pair, const OperatingCondition& op, const FilmOptions& fo,
                          const ZoomOptions& zo, GearGapResult& G) {
  if (!zo.enabled || !G.gap || G.film.p_pa.empty()) return;
  G.zoom = zoom_leakage_power(d, pair, *G.gap, G.problem, G.film, fo, op.speed_rad_per_s, zo);
  if (G.zoom.ok) G.leakage_power_w = G.zoom.leakage_power_w;
}

}  // namespace egm
