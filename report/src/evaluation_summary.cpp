// summary.json of a full evaluation: the design, the operating condition, the
// model's settings, the status; with results, the losses of the interface
// and the machine, the gap's measures, the deformation and the thermal
// balance, and an asymmetric machine's two gaps.
#include <cmath>
#include <nlohmann/json.hpp>

#include "egm/io.hpp"
#include "renamed_keys.hpp"

namespace egm::io {

using nlohmann::json;

namespace {

double finite_or_null(double v) { return std::isfinite(v) ? v : 0.0; }

json model_json(const ModelOptions& o) {
  return {{"mixed_lubrication", o.film.flow_factors}, {"contact", o.contact},
          {"cavitation", o.film.cavitation == CavitationModel::MassConserving ? "jfo"
                         : o.film.cavitation == CavitationModel::SwiftStieber ? "swift-stieber" : "none"},
          {"deformation", o.deformation != nullptr}, {"thermal", o.thermal},
          {"elastic_deformation", o.deformation != nullptr && o.elastic},
          {"thermal_deformation", o.deformation != nullptr && o.thermal && o.thermal_deformation},
          {"grid_refine", o.grid.refine}, {"steps_per_period", o.steps_per_period},
          {"max_periods", o.max_periods}, {"max_step_iterations", o.max_step_iterations},
          {"linear_solver", o.film.linear_solver == LinearSolverKind::Cholmod   ? "cholmod"
                            : o.film.linear_solver == LinearSolverKind::Umfpack ? "umfpack" : "cg"}};
}

json zoom_json(const ZoomOptions& z, const Metrics& m) {
  return {{"enabled", z.enabled}, {"factor", z.factor}, {"min_cell_um", z.min_cell_m * 1e6},
          {"levels", m.zoom_levels}, {"fine_solves", m.zoom_fine_solves}, {"failed_gear_steps", m.zoom_failures},
          {"cavitated_edge_cells", m.zoom_cavitated_edge_cells}, {"wall_time_s", m.zoom_time_s}};
}

// One interface: the bushing's gap.
json interface_json(const GapMetrics& g) {
  return {{"shear_power_w", g.shear_power_w}, {"contact_friction_power_w", g.contact_friction_power_w},
          {"leakage_power_w", g.leakage_power_w}, {"leakage_power_face_grid_w", g.face_grid_leakage_power_w},
          {"total_power_w", g.total_power_w}, {"drain_leakage_l_per_min", g.drain_leakage_m3_per_s * 6e4},
          {"lateral_torque_n_m", g.torque_n_m}};
}

json machine_json(const Design& d, const Metrics& m) {
  return {{"interfaces", d.interfaces},
          {"total_power_w", m.machine_total_power_w},
          {"drain_leakage_l_per_min", m.machine_drain_leakage_m3_per_s * 6e4},
          {"eta_lat", m.eta_lat},
          {"torque_ideal_n_m", m.torque_ideal_n_m},
          {"torque_lateral_gaps_n_m", m.machine_torque_lateral_n_m},
          {"torque_gear_contact_n_m", m.torque_gear_contact_n_m},
          {"eta_hm_without_journal_bearings", m.eta_hm}};
}

// The bushing's gap: its uniformity, thickness, areas and the film's measures.
json gap_json(const Metrics& m) {
  const GapMetrics& g = m.gaps[0];
  return {{"gni_mean", g.gni}, {"gni_max", g.gni_max},
          {"h_min_um", g.h_min_m * 1e6}, {"h_avg_um", g.h_avg_m * 1e6}, {"h_max_um", g.h_max_m * 1e6},
          {"lambda", finite_or_null(m.lambda)},
          {"contact_area_percent", g.contact_area_percent},
          {"cavitated_area_percent", g.cavitated_area_percent},
          {"net_flow_error", finite_or_null(m.net_flow_error)},
          {"t_nd", m.t_nd}};
}

json thermal_json(const OperatingCondition& op, const ModelOptions& o, const Result& r) {
  const Metrics& m = r.metrics;
  const GapMetrics& g = m.gaps[0];
  const double inlet_c = op.temperature_k - 273.15;
  return {{"on", o.thermal},
          {"max_film_temperature_c", o.thermal ? g.max_film_temperature_k - 273.15 : inlet_c},
          {"mean_film_temperature_c", o.thermal ? g.mean_film_temperature_k - 273.15 : inlet_c},
          {"heat_generated_w", g.heat_generated_w},
          {"heat_convected_w", g.heat_convected_w},
          {"heat_to_solids_w", g.heat_to_solids_w},
          {"heat_balance_error", g.heat_balance_error},
          {"temperature_change_k", m.temperature_change_k},
          {"updates", m.thermal_updates},
          {"thermal_time_s", r.thermal_time_s},
          {"thermal_deformation", {{"on", o.thermal && o.deformation && o.thermal_deformation},
                                   {"min_um", g.thermal_deformation_min_m * 1e6},
                                   {"max_um", g.thermal_deformation_max_m * 1e6},
                                   {"bushing_face_rise_max_k", m.bushing_face_rise_max_k},
                                   {"gear_face_rise_max_k", m.gear_face_rise_max_k},
                                   {"last_change_um", m.thermal_deformation_change_m * 1e6}}}};
}

// One gap of an asymmetric machine.
json asymmetric_gap_json(const GapMetrics& g) {
  auto celsius = [](double t_k) { return t_k > 0 ? t_k - 273.15 : 0.0; };
  return {{"h_min_um", g.h_min_m * 1e6}, {"h_avg_um", g.h_avg_m * 1e6}, {"h_max_um", g.h_max_m * 1e6},
          {"shear_power_w", g.shear_power_w}, {"contact_friction_power_w", g.contact_friction_power_w},
          {"leakage_power_w", g.leakage_power_w}, {"total_power_w", g.total_power_w},
          {"drain_leakage_l_per_min", g.drain_leakage_m3_per_s * 6e4}, {"lateral_torque_n_m", g.torque_n_m},
          {"film_force_n", g.film_force_n}, {"contact_force_n", g.contact_force_n},
          {"contact_area_percent", g.contact_area_percent}, {"cavitated_area_percent", g.cavitated_area_percent},
          {"elastic_deformation_min_um", g.elastic_deformation_min_m * 1e6},
          {"elastic_deformation_max_um", g.elastic_deformation_max_m * 1e6},
          {"thermal_deformation_min_um", g.thermal_deformation_min_m * 1e6},
          {"thermal_deformation_max_um", g.thermal_deformation_max_m * 1e6},
          {"max_film_temperature_c", celsius(g.max_film_temperature_k)},
          {"mean_film_temperature_c", celsius(g.mean_film_temperature_k)}};
}

// The results of an evaluation that has them.
void add_results(const Design& d, const OperatingCondition& op, const ModelOptions& o, const Result& r, json& j) {
  const Metrics& m = r.metrics;
  j["leakage_power_zoom"] = zoom_json(o.zoom, m);
  j["end_state_um"] = {r.snapshot_state.h0_m * 1e6, r.snapshot_state.h1_m * 1e6, r.snapshot_state.h2_m * 1e6};
  j["interface"] = interface_json(m.gaps[0]);
  j["machine"] = machine_json(d, m);
  j["gap"] = gap_json(m);
  j["elastic_deformation"] = {{"on", o.deformation != nullptr && o.elastic},
                              {"min_um", m.gaps[0].elastic_deformation_min_m * 1e6},
                              {"max_um", m.gaps[0].elastic_deformation_max_m * 1e6}};
  j["thermal"] = thermal_json(op, o, r);
  if (!m.asymmetric()) return;
  // "interface" and "gap" above are gap A (the floating block's); "machine" is gap A + gap B
  j["balance"] = "asymmetric";
  j["end_state_hb_um"] = r.snapshot_state.hb_m * 1e6;
  j["gap_a"] = asymmetric_gap_json(m.gaps[0]);
  j["gap_b"] = asymmetric_gap_json(m.gaps[1]);
}

}  // namespace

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
  json j;
  j["design"] = {{"name", d.name}, {"file", d.source_path}};
  j["operating_condition"] = json::parse(operating_condition_json(op));
  j["model"] = model_json(o);
  j["status"] = to_string(r.status);
  j["message"] = r.message;
  j["periods"] = r.periods;
  j["periodic_error"] = r.periodic_error;
  j["film_solves"] = r.film_solves;
  j["wall_time_s"] = r.wall_time_s;
  // A failed evaluation has no results: its metrics would be those of a
  // state that is not one (zeros, or a film at 0 K). The status, the reason
  // and what it cost only.
  if (r.status != EvalStatus::Failed) add_results(d, op, o, r, j);
  return with_old_keys(j).dump(2);
}

}  // namespace egm::io
