#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "egm/io.hpp"
#include "renamed_keys.hpp"

namespace egm::io {

using nlohmann::json;

static json summary_json(const FilmSummary& s) {
  return {{"status", to_string(s.status)}, {"message", s.message}, {"unknowns", s.unknowns},
          {"picard_iterations", s.picard_iterations}, {"linear_iterations", s.linear_iterations},
          {"residual", s.residual}, {"wall_time_s", s.wall_time_s}};
}

namespace {

json interface_json(const FixedGapResult& r) {
  return {{"drain_leakage_l_per_min", r.drain_leakage_m3_per_s * 6e4},
          {"drain_leakage_m3_per_s", r.drain_leakage_m3_per_s},
          {"leakage_power_w", r.leakage_power_w},
          {"shear_power_w", r.shear_power_w},
          {"total_power_w", r.total_power_w()},
          {"torque_n_m", r.torque_n_m},
          {"film_force_n", r.film_force_n},
          {"film_force_point_mm", {r.film_force_point_m.x * 1e3, r.film_force_point_m.y * 1e3}},
          {"net_flow_error", r.net_flow_error},
          {"cavitated_area_percent", r.cavitated_area_percent},
          {"contact_force_n", r.contact_force_n},
          {"contact_force_point_mm", {r.contact_force_point_m.x * 1e3, r.contact_force_point_m.y * 1e3}},
          {"contact_area_percent", r.contact_area_percent},
          {"contact_friction_power_w", r.contact_friction_power_w},
          {"total_force_n", r.film_force_n + r.contact_force_n}};
}

json thermal_json(const FixedGapResult& r, const OperatingCondition& op) {
  return {{"on", r.thermal},
          {"converged", r.thermal_converged},
          {"iterations", r.thermal_iterations},
          {"max_film_temperature_c", r.thermal ? r.max_film_temperature_k - 273.15 : op.temperature_k - 273.15},
          {"mean_film_temperature_c", r.thermal ? r.mean_film_temperature_k - 273.15 : op.temperature_k - 273.15},
          {"heat_generated_w", r.heat_generated_w},
          {"heat_convected_w", r.heat_convected_w},
          {"heat_to_bushing_w", r.heat_to_bushing_w},
          {"heat_to_gears_w", r.heat_to_gears_w},
          {"heat_balance_error", r.heat_balance_error}};
}

json gear_json(const GearGapResult& G, int g) {
  json pj = json::array();
  for (const PatchFlow& p : G.patches)
    pj.push_back({{"name", p.name}, {"pressure_bar_gauge", (p.pressure_pa - kAtmosphere_Pa) / 1e5},
                  {"flow_out_l_per_min", p.volume_flow_m3_per_s * 6e4},
                  {"mass_flow_out_kg_per_s", p.mass_flow_kg_per_s}});
  return {{"gear", g == 0 ? "drive" : "driven"},
          {"drain_leakage_l_per_min", G.drain_leakage_m3_per_s * 6e4},
          {"leakage_power_w", G.leakage_power_w},
          {"leakage_power_face_grid_w", G.face_grid_leakage_power_w},
          {"leakage_power_zoom", {{"ok", G.zoom.ok}, {"message", G.zoom.message},
                                  {"zones", G.zoom.zones.size()}, {"levels", G.zoom.levels},
                                  {"fine_solves", G.zoom.fine_solves},
                                  {"wall_time_s", G.zoom.wall_time_s}}},
          {"shear_power_w", G.shear_power_w},
          {"torque_n_m", G.torque_n_m},
          {"film_force_n", G.film_force_n},
          {"film_force_point_mm", {G.film_force_point_m.x * 1e3, G.film_force_point_m.y * 1e3}},
          {"net_mass_error_kg_per_s", G.net_mass_error_kg_per_s},
          {"film_solve", summary_json(G.film.summary)},
          {"patches", pj}};
}

json fixed_gap_summary(const Design& d, const OperatingCondition& op, const BushingState& s, double phi,
                       const FixedGapResult& r) {
  json j;
  j["design"] = {{"name", d.name}, {"file", d.source_path}};
  j["operating_condition"] = json::parse(operating_condition_json(op));
  j["fixed_gap_um"] = {s.h0_m * 1e6, s.h1_m * 1e6, s.h2_m * 1e6};
  j["shaft_angle_deg"] = phi * 180 / kPi;
  j["ok"] = r.ok;
  j["message"] = r.message;
  j["interface"] = interface_json(r);
  j["thermal"] = thermal_json(r, op);
  if (r.asymmetric)  // one of the two gaps; the machine is gap A + gap B (not written here)
    j["gap"] = r.solid_bearing_gap ? "B (solid bearing)" : "A (floating block)";
  else
    j["machine"] = {{"interfaces", r.interfaces},
                    {"drain_leakage_l_per_min", r.drain_leakage_m3_per_s * 6e4 * r.interfaces},
                    {"leakage_power_w", r.leakage_power_w * r.interfaces},
                    {"shear_power_w", r.shear_power_w * r.interfaces},
                    {"total_power_w", r.total_power_w() * r.interfaces},
                    {"torque_n_m", r.torque_n_m * r.interfaces}};
  for (int g = 0; g < 2; ++g) j["gears"].push_back(gear_json(r.gears[g], g));
  return j;
}

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// A film-cell field of a gear (NaN on the patches), value(c) on each film cell.
template <class F>
std::vector<double> on_film(const GearGapResult& G, F value) {
  std::vector<double> v(G.problem.h_m.size(), kNan);
  for (std::size_t c = 0; c < v.size(); ++c)
    if (G.problem.cell_patch[c] == kFilmCell) v[c] = value(c);
  return v;
}

// The fields of the gap: h, p, theta, the contact pressure, the shear stress
// on the gear face (viscous + asperity friction), the film parameter
// H = h / sigma and the radial Poiseuille flux -h^3/(12 mu) dp/dr.
struct GapFields {
  CellField h{"h_um", {}}, p{"p_bar", {}}, th{"theta", {}}, pc{"contact_bar", {}};
  CellField tau{"shear_stress_kpa", {}}, qr{"radial_flux_um2_per_s", {}}, Hs{"h_over_sigma", {}};
  CellField T{"temperature_c", {}};
};

void add_gear_fields(const GearGapResult& G, double sigma, GapFields& f) {
  f.h.per_gear.push_back(on_film(G, [&](std::size_t c) { return G.problem.h_m[c] * 1e6; }));
  std::vector<double> pv(G.problem.h_m.size());
  for (std::size_t c = 0; c < pv.size(); ++c) pv[c] = G.film.p_pa.empty() ? 0.0 : (G.film.p_pa[c] - kAtmosphere_Pa) / 1e5;
  f.p.per_gear.push_back(pv);
  f.th.per_gear.push_back(on_film(G, [&](std::size_t c) { return G.film.theta.empty() ? 1.0 : G.film.theta[c]; }));
  f.pc.per_gear.push_back(
      on_film(G, [&](std::size_t c) { return G.contact.pressure_pa.empty() ? 0.0 : G.contact.pressure_pa[c] / 1e5; }));
  std::vector<double> tv(G.problem.h_m.size(), kNan), hs(tv), qv(tv);
  for (std::size_t c = 0; c < tv.size(); ++c) {
    if (G.problem.cell_patch[c] != kFilmCell || G.shear.tau_eta_pa.empty()) continue;
    double te = G.shear.tau_eta_pa[c], tx = G.shear.tau_xi_pa[c];
    if (!G.contact.pressure_pa.empty()) { te += G.contact.tau_eta_pa[c]; tx += G.contact.tau_xi_pa[c]; }
    tv[c] = std::hypot(te, tx) / 1e3;
    hs[c] = sigma > 0 ? G.problem.h_m[c] / sigma : kNan;
    qv[c] = -std::pow(G.problem.h_m[c], 3) / (12 * G.film.mu_pa_s[c]) * G.film.dpdxi_pa_per_m[c] * 1e12;
  }
  f.tau.per_gear.push_back(tv);
  f.Hs.per_gear.push_back(hs);
  f.qr.per_gear.push_back(qv);
}

}  // namespace

void write_fixed_gap_outputs(const std::string& dir, const Design& d, const OperatingCondition& op,
                             const BushingState& s, double phi, const FixedGapResult& r) {
  {
    std::ofstream out(dir + "/summary.json");
    if (!out) throw std::runtime_error("cannot write '" + dir + "/summary.json'");
    out << with_old_keys(fixed_gap_summary(d, op, s, phi, r)).dump(2) << '\n';
  }
  const GearPair pair(d.gears);
  const double sigma = std::hypot(d.gears.roughness_rq_m, d.bushing.roughness_rq_m);
  std::vector<const GapGrid*> grids;
  GapFields f;
  for (const GearGapResult& G : r.gears) {
    if (!G.gap) continue;
    grids.push_back(G.gap.get());
    add_gear_fields(G, sigma, f);
  }
  std::vector<CellField> fields{f.h, f.p, f.th, f.pc, f.tau, f.Hs, f.qr};
  std::vector<FieldMap> maps;
  if (r.thermal) {
    for (const GearGapResult& G : r.gears)
      f.T.per_gear.push_back(on_film(G, [&](std::size_t c) {
        return G.thermal.temperature_k.empty() ? kNan : G.thermal.temperature_k[c] - 273.15;
      }));
    fields.push_back(f.T);
    maps.push_back({dir + "/temperature.png", &f.T, "film temperature", "T [C]"});
  }
  write_gap_vtk(dir + "/fields.vtk", grids, fields);
  maps.push_back({dir + "/shear.png", &f.tau, "shear stress on the gear face", "tau [kPa]"});
  maps.push_back({dir + "/radial_flux.png", &f.qr, "radial pressure flux (smooth-film estimate)", "q_r [um^2/s]"});
  if (sigma > 0) maps.push_back({dir + "/film_parameter.png", &f.Hs, "film parameter H = h/sigma", "H"});
  maps.push_back({dir + "/contact.png", &f.pc, "asperity contact pressure", "p_c [bar]"});
  maps.push_back({dir + "/theta.png", &f.th, "fluid fraction theta (1 = full film)", "theta"});
  maps.push_back({dir + "/h.png", &f.h, "film thickness", "h [um]"});
  maps.push_back({dir + "/p.png", &f.p, "film pressure (gauge)", "p [bar]"});
  write_field_pngs(d, pair, grids, maps);
}

}  // namespace egm::io
