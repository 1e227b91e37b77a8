#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "egm/io.hpp"

namespace egm::io {

using nlohmann::json;

static double finite_or_null(double v) { return std::isfinite(v) ? v : 0.0; }

std::string operating_condition_json(const OperatingCondition& op) {
  const json j{{"outlet_pressure_bar_gauge", (op.outlet_pressure_pa - kAtmosphere_Pa) / 1e5},
               {"inlet_pressure_bar_gauge", (op.inlet_pressure_pa - kAtmosphere_Pa) / 1e5},
               {"case_pressure_bar_gauge", (op.case_pressure_pa - kAtmosphere_Pa) / 1e5},
               {"speed_rpm", op.speed_rad_per_s * 30 / kPi},
               {"temperature_c", op.temperature_k - 273.15}};
  return j.dump();
}

std::string evaluation_summary_json(const Design& d, const OperatingCondition& op, const ModelOptions& o,
                                    const Result& r) {
  const Metrics& m = r.metrics;
  json j;
  j["design"] = {{"name", d.name}, {"file", d.source_path}};
  j["operating_condition"] = json::parse(operating_condition_json(op));
  const char* cav = o.film.cavitation == CavitationModel::MassConserving ? "jfo"
                    : o.film.cavitation == CavitationModel::SwiftStieber ? "swift-stieber" : "none";
  const char* solver = o.film.linear_solver == LinearSolverKind::Cholmod   ? "cholmod"
                       : o.film.linear_solver == LinearSolverKind::Umfpack ? "umfpack" : "cg";
  j["model"] = {{"mixed_lubrication", o.film.flow_factors}, {"contact", o.contact}, {"cavitation", cav},
                {"deformation", o.deformation != nullptr}, {"thermal", o.thermal},
                {"elastic_deformation", o.deformation != nullptr && o.elastic},
                {"thermal_deformation", o.deformation != nullptr && o.thermal && o.thermal_deformation},
                {"grid_refine", o.grid.refine}, {"steps_per_period", o.steps_per_period},
                {"max_periods", o.max_periods}, {"max_step_iterations", o.max_step_iterations},
                {"linear_solver", solver}};
  j["status"] = to_string(r.status);
  j["message"] = r.message;
  j["periods"] = r.periods;
  j["periodic_error"] = r.periodic_error;
  j["film_solves"] = r.film_solves;
  j["wall_time_s"] = r.wall_time_in_seconds;
  // A failed evaluation has no results: its metrics would be those of a
  // state that is not one (zeros, or a film at 0 K). The status, the reason
  // and what it cost only.
  if (r.status == EvalStatus::Failed) return j.dump(2);
  j["leakage_power_zoom"] = {{"enabled", o.zoom.enabled}, {"factor", o.zoom.factor},
                             {"min_cell_um", o.zoom.min_cell_m * 1e6}, {"levels", m.zoom_levels},
                             {"fine_solves", m.zoom_fine_solves}, {"failed_gear_steps", m.zoom_failures},
                             {"cavitated_edge_cells", m.zoom_cavitated_edge_cells},
                             {"wall_time_s", m.zoom_time_s}};
  j["end_state_um"] = {r.snapshot_state.h0_m * 1e6, r.snapshot_state.h1_m * 1e6, r.snapshot_state.h2_m * 1e6};
  j["interface"] = {{"shear_power_w", m.shear_power_w},
                    {"contact_friction_power_w", m.contact_friction_power_w},
                    {"leakage_power_w", m.leakage_power_w},
                    {"leakage_power_face_grid_w", m.face_grid_leakage_power_w},
                    {"total_power_w", m.total_power_w},
                    {"drain_leakage_l_per_min", m.drain_leakage_m3_per_s * 6e4},
                    {"lateral_torque_nm", m.torque_lateral_nm}};
  j["machine"] = {{"interfaces", d.interfaces},
                  {"total_power_w", m.machine_total_power_w},
                  {"drain_leakage_l_per_min", m.machine_drain_leakage_m3_per_s * 6e4},
                  {"eta_lat", m.eta_lat},
                  {"torque_ideal_nm", m.torque_ideal_nm},
                  {"torque_lateral_gaps_nm", m.machine_torque_lateral_nm},
                  {"torque_gear_contact_nm", m.torque_gear_contact_nm},
                  {"eta_hm_without_journal_bearings", m.eta_hm}};
  j["gap"] = {{"gni_mean", m.gni}, {"gni_max", m.gni_max},
              {"h_min_um", m.h_min_m * 1e6}, {"h_avg_um", m.h_avg_m * 1e6}, {"h_max_um", m.h_max_m * 1e6},
              {"lambda", finite_or_null(m.lambda)},
              {"contact_area_percent", m.contact_area_percent},
              {"cavitated_area_percent", m.cavitated_area_percent},
              {"net_flow_error", finite_or_null(m.net_flow_error)},
              {"t_nd", m.t_nd}};
  j["elastic_deformation"] = {{"on", o.deformation != nullptr && o.elastic},
                              {"min_um", m.elastic_deformation_min_m * 1e6},
                              {"max_um", m.elastic_deformation_max_m * 1e6}};
  const double Tin_c = op.temperature_k - 273.15;
  j["thermal"] = {{"on", o.thermal},
                  {"max_film_temperature_c", o.thermal ? m.max_film_temperature_k - 273.15 : Tin_c},
                  {"mean_film_temperature_c", o.thermal ? m.mean_film_temperature_k - 273.15 : Tin_c},
                  {"heat_generated_w", m.heat_generated_w},
                  {"heat_convected_w", m.heat_convected_w},
                  {"heat_to_solids_w", m.heat_to_solids_w},
                  {"heat_balance_error", m.heat_balance_error},
                  {"temperature_change_k", m.temperature_change_k},
                  {"updates", m.thermal_updates},
                  {"thermal_time_s", r.thermal_time_in_seconds},
                  {"thermal_deformation", {{"on", o.thermal && o.deformation && o.thermal_deformation},
                                           {"min_um", m.thermal_deformation_min_m * 1e6},
                                           {"max_um", m.thermal_deformation_max_m * 1e6},
                                           {"bushing_face_rise_max_k", m.bushing_face_rise_max_k},
                                           {"gear_face_rise_max_k", m.gear_face_rise_max_k},
                                           {"last_change_um", m.thermal_deformation_change_m * 1e6}}}};
  if (m.asymmetric) {
    // asymmetric machine: "interface" and "gap" above are gap A (floating
    // block); per gap here, "machine" is gap A + gap B
    auto gap = [](const GapMetrics& g) {
      return json{{"h_min_um", g.h_min_m * 1e6}, {"h_avg_um", g.h_avg_m * 1e6}, {"h_max_um", g.h_max_m * 1e6},
                  {"shear_power_w", g.shear_power_w}, {"contact_friction_power_w", g.contact_friction_power_w},
                  {"leakage_power_w", g.leakage_power_w},
                  {"total_power_w", g.total_power_w}, {"drain_leakage_l_per_min", g.drain_leakage_m3_per_s * 6e4},
                  {"lateral_torque_nm", g.torque_nm}, {"film_force_n", g.film_force_n},
                  {"contact_force_n", g.contact_force_n}, {"contact_area_percent", g.contact_area_percent},
                  {"cavitated_area_percent", g.cavitated_area_percent},
                  {"elastic_deformation_min_um", g.elastic_deformation_min_m * 1e6},
                  {"elastic_deformation_max_um", g.elastic_deformation_max_m * 1e6},
                  {"thermal_deformation_min_um", g.thermal_deformation_min_m * 1e6},
                  {"thermal_deformation_max_um", g.thermal_deformation_max_m * 1e6},
                  {"max_film_temperature_c", g.max_film_temperature_k > 0 ? g.max_film_temperature_k - 273.15 : 0.0},
                  {"mean_film_temperature_c", g.mean_film_temperature_k > 0 ? g.mean_film_temperature_k - 273.15 : 0.0}};
    };
    j["balance"] = "asymmetric";
    j["end_state_hb_um"] = r.snapshot_state.hb_m * 1e6;
    j["gap_a"] = gap(m.gap_a);
    j["gap_b"] = gap(m.gap_b);
  }
  return j.dump(2);
}

void write_evaluation_outputs(const std::string& dir, const Design& d, const OperatingCondition& op,
                              const ModelOptions& o, const Result& r) {
  {
    std::ofstream out(dir + "/summary.json");
    if (!out) throw std::runtime_error("cannot write '" + dir + "/summary.json'");
    out << evaluation_summary_json(d, op, o, r) << '\n';
  }
  {
    std::ofstream csv(dir + "/history.csv");
    if (!csv) throw std::runtime_error("cannot write '" + dir + "/history.csv'");
    csv << "period,shaft_angle_deg,h0_um,h1_um,h2_um,dh0_um_per_s,dh1_um_per_s,dh2_um_per_s,film_force_n,contact_force_n,"
           "face_force_n,balance_force_n,residual,iterations,h_min_um,h_avg_um,h_max_um,gni,drain_leakage_l_per_min,"
           "leakage_power_w,shear_power_w,torque_nm,contact_friction_power_w,contact_area_percent,cavitated_area_percent,"
           "max_film_temperature_c,mean_film_temperature_c,heat_generated_w,heat_convected_w,heat_to_solids_w,friction_force_n";
    // asymmetric machines: gap B (solid bearing) and the balance of the gears
    const bool asym = r.metrics.asymmetric;
    if (asym)
      csv << ",hb_um,dhb_um_per_s,film_force_b_n,contact_force_b_n,block_residual,gear_residual,h_min_b_um,h_avg_b_um,"
             "h_max_b_um,drain_leakage_b_l_per_min,leakage_power_b_w,shear_power_b_w,torque_b_nm,contact_area_b_percent,"
             "max_film_temperature_b_c,mean_film_temperature_b_c";
    csv << ",leakage_power_face_grid_w\n";  // (leakage_power_w: the mesh zones refined, in the last period)
    for (const StepRecord& s : r.history) {
      csv << s.period << ',' << s.phi_deg << ',' << s.h_m[0] * 1e6 << ',' << s.h_m[1] * 1e6 << ',' << s.h_m[2] * 1e6 << ','
          << s.dh_m_per_s[0] * 1e6 << ',' << s.dh_m_per_s[1] * 1e6 << ',' << s.dh_m_per_s[2] * 1e6 << ','
          << s.film.force_n << ',' << s.contact.force_n << ',' << s.face.force_n << ',' << s.balance.force_n << ','
          << s.residual << ',' << s.iterations << ',' << s.h_min_m * 1e6 << ',' << s.h_avg_m * 1e6 << ','
          << s.h_max_m * 1e6 << ',' << s.gni << ',' << s.drain_leakage_m3_per_s * 6e4 << ',' << s.leakage_power_w << ','
          << s.shear_power_w << ',' << s.torque_nm << ',' << s.contact_friction_power_w << ','
          << 100 * s.contact_area_fraction << ','
          << 100 * s.cavitated_area_fraction << ',' << (o.thermal ? s.max_film_temperature_k - 273.15 : 0.0) << ','
          << (o.thermal ? s.mean_film_temperature_k - 273.15 : 0.0) << ',' << s.heat_generated_w << ','
          << s.heat_convected_w << ',' << s.heat_to_solids_w << ',' << s.friction.force_n;
      if (asym)
        csv << ',' << s.hb_m * 1e6 << ',' << s.dhb_m_per_s * 1e6 << ',' << s.film_force_b_n << ',' << s.contact_force_b_n
            << ',' << s.block_residual << ',' << s.gear_residual << ',' << s.h_min_b_m * 1e6 << ',' << s.h_avg_b_m * 1e6
            << ',' << s.h_max_b_m * 1e6 << ',' << s.drain_leakage_b_m3_per_s * 6e4 << ',' << s.leakage_power_b_w << ','
            << s.shear_power_b_w << ',' << s.torque_b_nm << ',' << 100 * s.contact_area_fraction_b << ','
            << (o.thermal ? s.max_film_temperature_b_k - 273.15 : 0.0) << ','
            << (o.thermal ? s.mean_film_temperature_b_k - 273.15 : 0.0);
      csv << ',' << s.face_grid_leakage_power_w << '\n';
    }
  }
  // Fields and maps of results only (a failed march's last snapshot is not
  // one); those of an earlier run into the same folder would pass for this
  // one's, so they go.
  if (r.status == EvalStatus::Failed) {
    for (const char* f : {"fields.vtk", "h.png", "p.png", "theta.png", "contact.png", "mean_h.png", "mean_p.png",
                          "mean_theta.png", "mean_contact.png", "temperature.png", "mean_temperature.png",
                          "elastic_deformation.png", "thermal_deformation.png"})
      std::filesystem::remove(dir + "/" + f);
    return;
  }
  std::vector<const GapGrid*> grids;
  for (const GearGapResult& G : r.snapshot.gears)
    if (G.gap) grids.push_back(G.gap.get());
  if (grids.size() != 2) return;
  const GearPair pair(d.gears);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CellField h{"h_um", {}}, p{"p_bar", {}}, th{"theta", {}}, pc{"contact_bar", {}};
  CellField mh{"mean_h_um", {}}, mp{"mean_p_bar", {}}, mth{"mean_theta", {}}, mpc{"mean_contact_bar", {}};
  for (int g = 0; g < 2; ++g) {
    const GearGapResult& G = r.snapshot.gears[g];
    const std::size_t n = G.problem.h_m.size();
    std::vector<double> hv(n, nan), pv(n, nan), tv(n, nan), cv(n, nan);
    for (std::size_t c = 0; c < n; ++c) {
      pv[c] = (G.film.p_pa[c] - kAtmosphere_Pa) / 1e5;
      if (G.problem.cell_patch[c] != kFilmCell) continue;
      hv[c] = G.problem.h_m[c] * 1e6;
      tv[c] = G.film.theta.empty() ? 1.0 : G.film.theta[c];
      cv[c] = r.snapshot_contact_pa[g].empty() ? 0.0 : r.snapshot_contact_pa[g][c] / 1e5;
    }
    h.per_gear.push_back(hv);
    p.per_gear.push_back(pv);
    th.per_gear.push_back(tv);
    pc.per_gear.push_back(cv);
    std::vector<double> a(n), b(n), e(n), f(n);
    for (std::size_t c = 0; c < n; ++c) {
      a[c] = r.mean_h_m[g][c] * 1e6;
      b[c] = (r.mean_p_pa[g][c] - kAtmosphere_Pa) / 1e5;
      e[c] = r.mean_theta[g][c];
      f[c] = r.mean_contact_pa[g][c] / 1e5;
    }
    mh.per_gear.push_back(a);
    mp.per_gear.push_back(b);
    mth.per_gear.push_back(e);
    mpc.per_gear.push_back(f);
  }
  std::vector<CellField> fields{h, p, th, pc, mh, mp, mth, mpc};
  // the optional maps' fields, alive until the maps are drawn
  CellField tf{"temperature_c", {}}, mtf{"mean_temperature_c", {}}, uef{"elastic_deformation_um", {}},
      utf{"thermal_deformation_um", {}};
  std::vector<FieldMap> maps{
      {dir + "/h.png", &h, "film thickness", "h [um]"},
      {dir + "/p.png", &p, "pressure (gauge)", "p [bar]"},
      {dir + "/theta.png", &th, "fluid fraction theta", "theta"},
      {dir + "/contact.png", &pc, "asperity contact pressure", "p_c [bar]"},
      {dir + "/mean_h.png", &mh, "period-averaged film thickness", "h [um]"},
      {dir + "/mean_p.png", &mp, "period-averaged pressure (gauge)", "p [bar]"},
      {dir + "/mean_theta.png", &mth, "period-averaged fluid fraction", "theta"},
      {dir + "/mean_contact.png", &mpc, "period-averaged contact pressure", "p_c [bar]"}};
  if (o.thermal && r.mean_temperature_k[0].size() == r.snapshot.gears[0].problem.h_m.size() &&
      r.mean_temperature_k[1].size() == r.snapshot.gears[1].problem.h_m.size()) {
    for (int g = 0; g < 2; ++g) {
      const GearGapResult& G = r.snapshot.gears[g];
      std::vector<double> tc(G.problem.h_m.size(), nan), mt(G.problem.h_m.size(), nan);
      for (std::size_t c = 0; c < tc.size(); ++c) {
        mt[c] = r.mean_temperature_k[g][c] - 273.15;
        if (G.problem.cell_patch[c] == kFilmCell && !G.thermal.temperature_k.empty()) tc[c] = G.thermal.temperature_k[c] - 273.15;
      }
      tf.per_gear.push_back(tc);
      mtf.per_gear.push_back(mt);
    }
    fields.push_back(tf);
    fields.push_back(mtf);
    maps.push_back({dir + "/temperature.png", &tf, "film temperature", "T [C]"});
    maps.push_back({dir + "/mean_temperature.png", &mtf, "period-averaged film temperature", "T [C]"});
  }
  if (r.snapshot_elastic_deformation_m[0].size() == r.snapshot.gears[0].problem.h_m.size() &&
      r.snapshot_elastic_deformation_m[1].size() == r.snapshot.gears[1].problem.h_m.size()) {
    for (int g = 0; g < 2; ++g) {
      const GearGapResult& G = r.snapshot.gears[g];
      std::vector<double> u(G.problem.h_m.size(), nan);
      for (std::size_t c = 0; c < u.size(); ++c)
        if (G.problem.cell_patch[c] == kFilmCell) u[c] = r.snapshot_elastic_deformation_m[g][c] * 1e6;
      uef.per_gear.push_back(u);
    }
    fields.push_back(uef);
    maps.push_back({dir + "/elastic_deformation.png", &uef, "elastic deformation, bushing + gears (+ opens the gap)", "u [um]"});
  }
  if (r.snapshot_thermal_deformation_m[0].size() == r.snapshot.gears[0].problem.h_m.size() &&
      r.snapshot_thermal_deformation_m[1].size() == r.snapshot.gears[1].problem.h_m.size()) {
    for (int g = 0; g < 2; ++g) {
      const GearGapResult& G = r.snapshot.gears[g];
      std::vector<double> u(G.problem.h_m.size(), nan);
      for (std::size_t c = 0; c < u.size(); ++c)
        if (G.problem.cell_patch[c] == kFilmCell) u[c] = r.snapshot_thermal_deformation_m[g][c] * 1e6;
      utf.per_gear.push_back(u);
    }
    fields.push_back(utf);
    maps.push_back({dir + "/thermal_deformation.png", &utf, "thermal deformation (+ opens the gap)", "u_T [um]"});
  }
  write_gap_vtk(dir + "/fields.vtk", grids, fields);
  write_field_pngs(d, pair, grids, maps);
}

}  // namespace egm::io
