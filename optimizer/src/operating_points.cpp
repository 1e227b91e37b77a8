// Sweep kind "operating_points": full evaluations of the design over
// pressures x speeds x film models, optionally elastic (the FE influence
// matrices built once for all points).
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "egm/ehd.hpp"
#include "egm/evaluate.hpp"
#include "logged_points.hpp"
#include "sweep_runs.hpp"

namespace egmopt {

using nlohmann::json;

namespace {

struct OperatingPoint {
  std::string model;  // "mixed" | "full_film"
  double rpm, bar;    // bar: above the case pressure
};

// Every model x speed x pressure, in that order of loops.
std::vector<OperatingPoint> operating_points(const SweepStudy& st) {
  std::vector<OperatingPoint> pts;
  for (const std::string& m : st.models)
    for (double n : st.speeds_rpm)
      for (double p : st.pressures_bar) pts.push_back({m, n, p});
  return pts;
}

// (an elastic point is keyed apart: a study switched to deformation does
// not pick up its rigid results from the log, nor the other way round)
// (and so is one given more periods than the default: its status may differ)
std::string point_key(const SweepStudy& st, const OperatingPoint& p) {
  char b[140];
  std::snprintf(b, sizeof b, "%s/%.6g/%.6g%s%s", p.model.c_str(), p.rpm, p.bar, st.deformation ? "/elastic" : "",
                st.thermal ? "" : "/isothermal");
  std::string k = b;
  if (st.max_periods != egm::ModelOptions{}.max_periods) k += "/periods" + std::to_string(st.max_periods);
  return k;
}

// The FE influence matrices, built (or read from the cache) once for all
// points; none without deformation.
std::shared_ptr<const egm::DeformationModel> sweep_deformation_model(const SweepStudy& st, const egm::Design& base,
                                                                     std::ostream& out) {
  std::shared_ptr<const egm::DeformationModel> model;
  if (st.deformation) {
    egm::StructureOptions so;
    so.cache_dir = egm::default_structure_cache_dir();
    auto m = std::make_shared<egm::DeformationModel>(base, so);
    if (!m->ok()) throw std::runtime_error("structure model failed: " + m->report());
    out << "deformation: " << m->report() << '\n';
    model = m;
  }
  return model;
}

egm::OperatingCondition point_condition(const SweepStudy& st, const OperatingPoint& p) {
  egm::OperatingCondition op = st.op;
  op.outlet_pressure_pa = op.case_pressure_pa + p.bar * 1e5;
  op.speed_rad_per_s = p.rpm * egm::kPi / 30;
  return op;
}

// The evaluation options of a point.
egm::ModelOptions point_options(const SweepStudy& st, const OperatingPoint& p,
                                const std::shared_ptr<const egm::DeformationModel>& model) {
  egm::ModelOptions o;
  o.film.flow_factors = p.model == "mixed";
  o.contact = p.model == "mixed";
  o.film.cavitation = *egm::from_name(egm::kCavitationModels, st.cavitation);
  o.thermal = st.thermal;
  o.max_periods = st.max_periods;
  if (model) {  // elastic only: thermal deformation would need the thermal model's heat fluxes, which a sweep does not tune
    o.deformation = model;
    o.elastic = true;
    o.thermal_deformation = false;
  }
  return o;
}

// A point's result into the log's JSON (j: the point's settings).
json point_result(json j, const egm::Result& r) {
  const egm::Metrics& m = r.metrics;
  const egm::GapMetrics& g = m.gaps[0];
  j["status"] = egm::to_string(r.status);
  j["message"] = r.message;
  j["wall_time_s"] = r.wall_time_s;
  if (r.status == egm::EvalStatus::Failed) return j;  // no results of a failed state
  j["h_um"] = {r.snapshot_state.h0_m * 1e6, r.snapshot_state.h1_m * 1e6, r.snapshot_state.h2_m * 1e6};
  j["h_min_um"] = g.h_min_m * 1e6;
  j["h_avg_um"] = g.h_avg_m * 1e6;
  j["gni"] = g.gni;
  j["shear_power_w"] = g.shear_power_w;
  j["leakage_power_w"] = g.leakage_power_w;
  j["total_power_w"] = g.total_power_w;
  j["machine_total_power_w"] = m.machine_total_power_w;
  j["drain_leakage_l_per_min"] = m.machine_drain_leakage_m3_per_s * 6e4;
  j["lateral_torque_n_m"] = m.machine_torque_lateral_n_m;
  j["contact_area_percent"] = g.contact_area_percent;
  j["cavitated_area_percent"] = g.cavitated_area_percent;
  j["t_nd"] = m.t_nd;
  return j;
}

json run_point(const SweepStudy& st, const egm::Design& base, const OperatingPoint& p,
               const std::shared_ptr<const egm::DeformationModel>& model) {
  const egm::OperatingCondition op = point_condition(st, p);
  const egm::ModelOptions o = point_options(st, p, model);
  json j{{"model", p.model}, {"speed_rpm", p.rpm}, {"pressure_bar", p.bar}, {"deformation", st.deformation}, {"thermal", st.thermal}};
  const egm::Result r = egm::evaluate(base, op, o);
  return point_result(std::move(j), r);
}

// A number as a stream writes it by default (6 significant digits).
std::string num_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// A logged point's value of a metric: under its name, or the name it had
// before (a log written by an older egmopt resumes with all its columns).
const char* old_name(const std::string& key) { return key == "lateral_torque_n_m" ? "lateral_torque_nm" : ""; }
bool is_number(const json& j, const std::string& key) {
  return (j.contains(key) && j[key].is_number()) || (j.contains(old_name(key)) && j[old_name(key)].is_number());
}
double value(const json& j, const std::string& key) {
  return j.contains(key) ? j.value(key, 0.0) : j.value(old_name(key), 0.0);
}

// The plotted metrics: their axis labels and titles.
const std::map<std::string, std::string> kPlotLabels = {{"drain_leakage_l_per_min", "drain leakage, machine [l/min]"},
                                                         {"total_power_w", "gap power loss per interface [W]"},
                                                         {"h_min_um", "minimum film thickness [um]"},
                                                         {"lateral_torque_n_m", "lateral-gap torque, machine [N m]"}};
const std::map<std::string, std::string> kPlotTitles = {{"drain_leakage_l_per_min", "drain leakage"},
                                                         {"total_power_w", "power loss"},
                                                         {"h_min_um", "h min"},
                                                         {"lateral_torque_n_m", "lateral torque"}};

using SeriesByMetric = std::map<std::string, std::map<std::string, egm::img::Series>>;  // metric -> label -> series

// operating_points.csv, one row per point, and the plotted metrics' series
// against pressure, one per model and speed; returns the number of failed
// points.
int write_operating_points_csv(const SweepStudy& st, const std::vector<OperatingPoint>& pts,
                               std::map<std::string, json>& done, SeriesByMetric& plots) {
  std::ofstream csv(st.out_dir + "/operating_points.csv");
  const char* cols[] = {"h_min_um", "h_avg_um", "gni", "shear_power_w", "leakage_power_w", "total_power_w",
                        "machine_total_power_w", "drain_leakage_l_per_min", "lateral_torque_n_m", "contact_area_percent",
                        "cavitated_area_percent", "t_nd"};
  csv << "model,speed_rpm,pressure_bar,status,h0_um,h1_um,h2_um";
  for (const char* c : cols) csv << ',' << c;
  csv << ",message\n";
  int failed = 0;
  for (const OperatingPoint& p : pts) {
    const json& j = done[point_key(st, p)];
    const std::string status = j.value("status", std::string("failed"));
    if (status == "failed") ++failed;
    csv << p.model << ',' << p.rpm << ',' << p.bar << ',' << status;
    // (a failed point has no values: empty cells, never zeros)
    for (int k = 0; k < 3; ++k) csv << ',' << (j.contains("h_um") ? num_text(j["h_um"][k].get<double>()) : "");
    for (const char* c : cols) csv << ',' << (is_number(j, c) ? num_text(value(j, c)) : "");
    csv << ",\"" << j.value("message", std::string()) << "\"\n";
    if (status == "failed") continue;
    char lab[64];
    std::snprintf(lab, sizeof lab, "%s, %.0f rpm", p.model == "mixed" ? "mixed" : "full film", p.rpm);
    for (const char* c : {"drain_leakage_l_per_min", "total_power_w", "h_min_um", "lateral_torque_n_m"}) {
      egm::img::Series& se = plots[c][lab];
      se.label = lab;
      se.x.push_back(p.bar);
      se.y.push_back(value(j, c));
    }
  }
  return failed;
}

// One picture per plotted metric (METRIC.png).
void write_operating_point_plots(const SweepStudy& st, const egm::Design& base, const SeriesByMetric& plots) {
  for (const auto& [metric, series_map] : plots) {
    std::vector<egm::img::Series> series;
    for (const auto& [lab, se] : series_map) series.push_back(se);
    egm::img::PlotOptions po;
    po.title = base.name + ": " + kPlotTitles.at(metric) + (st.deformation ? ", elastic" : ", rigid") +
               (st.thermal ? ", thermal" : ", isothermal");
    po.xlabel = "delivery pressure [bar]";
    po.ylabel = kPlotLabels.at(metric);
    std::string err;
    if (!egm::img::write_line_plot(st.out_dir + "/" + metric + ".png", series, po, &err)) throw std::runtime_error(err);
  }
}

}  // namespace

int run_operating_points(const SweepStudy& st, const egm::Design& base, const SweepArgs& a, std::ostream& out) {
  const std::vector<OperatingPoint> pts = operating_points(st);
  const std::shared_ptr<const egm::DeformationModel> model = sweep_deformation_model(st, base, out);
  std::vector<std::string> keys;
  for (const OperatingPoint& p : pts) keys.push_back(point_key(st, p));
  auto work = [&](std::size_t i) { return run_point(st, base, pts[i], model); };
  auto label = [&](std::size_t i) {
    char b[64];
    std::snprintf(b, sizeof b, "%s %.0f rpm %.0f bar", pts[i].model.c_str(), pts[i].rpm, pts[i].bar);
    return std::string(b);
  };
  std::map<std::string, json> done = run_logged_points(st.out_dir, st.name, keys, work, label, a, out);
  SeriesByMetric plots;
  const int failed = write_operating_points_csv(st, pts, done, plots);
  write_operating_point_plots(st, base, plots);
  out << "wrote " << st.out_dir << "/operating_points.csv, {drain_leakage_l_per_min,total_power_w,h_min_um,lateral_torque_n_m}.png, results.jsonl";
  if (failed) out << " (" << failed << " points failed; reasons in the CSV)";
  out << '\n';
  return failed ? 1 : 0;
}

}  // namespace egmopt
