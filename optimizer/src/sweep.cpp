#include "egmopt/sweep.hpp"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>

#include "egm/design_io.hpp"
#include "egm/evaluate.hpp"
#include "egm/fixed_gap.hpp"
#include "egm/image.hpp"
#include "egm/text_input.hpp"
#include "egm/toml_reader.hpp"

namespace egmopt {

namespace fs = std::filesystem;
using nlohmann::json;

SweepStudy read_sweep_study(const std::string& path) {
  return read_sweep_study_text(egm::read_text_file(path, "study file"), path);
}

SweepStudy read_sweep_study_text(std::string_view toml_text, const std::string& path) {
  const toml::table root = egm::parse_toml_text(toml_text, path);
  const egm::TomlReader r(root, path, "");
  SweepStudy s;
  const fs::path base = fs::path(path).parent_path();
  {
    const egm::TomlReader t = r.table("study");
    s.name = t.string("name", "study name");
    s.kind = t.choice("kind", {"load_support", "operating_points"});
    s.design_path = (base / t.string("design", "design file, relative to the study file")).lexically_normal().string();
    s.out_dir = t.has("output") ? (base / t.string("output", "output folder")).lexically_normal().string()
                                : ("out/" + s.name);
    t.finish();
  }
  {
    const egm::TomlReader t = r.table("operating_condition");
    s.op.outlet_pressure_pa = egm::kAtmosphere_Pa + 1e5 * t.number("pressure_bar", egm::Range::closed(0, 2000), "delivery pressure, bar gauge");
    s.op.speed_rad_per_s = egm::kPi / 30 * t.number("speed_rpm", egm::Range::open_closed(0, 1e5), "shaft speed, rpm");
    s.op.inlet_pressure_pa = egm::kAtmosphere_Pa + 1e5 * t.number_or("inlet_bar", 0.0, egm::Range::closed(-1, 2000), "inlet pressure, bar gauge");
    s.op.case_pressure_pa = egm::kAtmosphere_Pa + 1e5 * t.number_or("case_bar", 0.0, egm::Range::closed(-1, 2000), "case pressure, bar gauge");
    s.op.temperature_k = 273.15 + t.number_or("temperature_c", 50.0, {-60, 300, true, true}, "fluid temperature, C");
    t.finish();
  }
  if (s.kind == "operating_points") {
    const egm::TomlReader t = r.table("sweep");
    for (double v : t.numbers("pressures_bar", "delivery pressures, bar gauge")) {
      if (!(v >= 0 && v <= 2000)) t.fail("pressures_bar", "expected pressures in [0, 2000] bar");
      s.pressures_bar.push_back(v);
    }
    for (double v : t.numbers("speeds_rpm", "shaft speeds, rpm")) {
      if (!(v > 0 && v <= 1e5)) t.fail("speeds_rpm", "expected speeds in (0, 1e5] rpm");
      s.speeds_rpm.push_back(v);
    }
    if (s.pressures_bar.empty() || s.speeds_rpm.empty()) t.fail("pressures_bar", "expected at least one pressure and one speed");
    s.models = t.has("models") ? t.strings("models", {"mixed", "full_film"}) : std::vector<std::string>{"mixed"};
    s.cavitation = t.choice_or("cavitation", "jfo", {"jfo", "swift-stieber", "none"});
    t.finish();
    r.finish();
    return s;
  }
  {
    const egm::TomlReader t = r.table("sweep");
    // 1e-4 .. 1e3 um: any lateral gap; a denormal or huge value made the log-spaced gaps 0 or inf
    s.gap_min_m = 1e-6 * t.number("gap_um_min", egm::Range::closed(1e-4, 1e3), "smallest uniform gap, um");
    s.gap_max_m = 1e-6 * t.number("gap_um_max", egm::Range::closed(1e-4, 1e3), "largest uniform gap, um");
    if (s.gap_max_m <= s.gap_min_m) t.fail("gap_um_max", "expected gap_um_max > gap_um_min");
    s.points = t.integer("points", 2, 1000, "number of gaps (log-spaced)");
    for (double v : t.numbers("roughness_rq_um", "composite RMS roughnesses, um")) {
      if (!(v > 0) || v > 20) t.fail("roughness_rq_um", "expected roughnesses in (0, 20] um");
      s.rq_m.push_back(v * 1e-6);
    }
    if (s.rq_m.empty()) t.fail("roughness_rq_um", "expected at least one roughness");
    s.angle_rad = egm::kPi / 180 * t.number_or("shaft_angle_deg", 0.0, egm::Range::closed(-360, 360), "shaft angle, deg");
    t.finish();
  }
  r.finish();
  return s;
}

namespace {

std::string key_of(double rq, double h) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6e/%.6e", rq, h);
  return b;
}


// Runs the points whose keys are not yet in out_dir/results.jsonl, in
// parallel, appending each result (with its "key") to the log as soon as it is
// done; a line cut short by an interruption is ignored and its point redone.
// Returns every logged result by key.
std::map<std::string, json> run_logged_points(const std::string& out_dir, const std::string& name,
                                              const std::vector<std::string>& keys,
                                              const std::function<json(std::size_t)>& work,
                                              const std::function<std::string(std::size_t)>& label,
                                              const SweepArgs& a, std::ostream& out) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) throw egm::InputError(out_dir + ": cannot create output folder: " + ec.message());
  const std::string log_path = out_dir + "/results.jsonl";
  std::map<std::string, json> done;
  {
    std::ifstream in(log_path);
    for (std::string line; std::getline(in, line);) {
      try {
        const json j = json::parse(line);
        done[j.at("key").get<std::string>()] = j;
      } catch (const std::exception&) {
      }
    }
  }
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < keys.size(); ++i)
    if (!done.count(keys[i])) todo.push_back(i);
  out << name << ": " << keys.size() << " points, " << (keys.size() - todo.size()) << " already done (" << log_path
      << ")\n";
  std::mutex mu;
  std::ofstream log(log_path, std::ios::app);
  if (!log) throw egm::InputError(log_path + ": cannot write the results log");
  std::atomic<int> finished{0};
  const bool bar = !a.quiet && isatty(fileno(stderr));
  std::unique_ptr<tbb::global_control> gc;
  if (a.threads > 0) gc = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, a.threads);
  tbb::parallel_for(std::size_t(0), todo.size(), std::size_t(1), [&](std::size_t t) {
    const std::size_t i = todo[t];
    json j;
    try {
      j = work(i);
    } catch (const std::exception& e) {
      j = json{{"ok", false}, {"status", "failed"}, {"message", e.what()}};
    }
    j["key"] = keys[i];
    std::lock_guard<std::mutex> lock(mu);
    log << j.dump() << '\n';
    log.flush();
    done[keys[i]] = j;
    const int f = ++finished;
    if (bar) {
      std::fprintf(stderr, "\r[%3d/%3zu] %-50s", f, todo.size(), label(i).c_str());
      std::fflush(stderr);
    }
  });
  if (bar) std::fprintf(stderr, "\r%70s\r", "");
  return done;
}
}  // namespace

int run_operating_points(const SweepStudy& st, const egm::Design& base, const SweepArgs& a, std::ostream& out);

int run_sweep(const SweepArgs& a, std::ostream& out) {
  const SweepStudy st = read_sweep_study(a.study);
  const egm::Design base = egm::load_design(st.design_path);
  if (st.kind == "operating_points") return run_operating_points(st, base, a, out);
  struct Point { double rq, h; };
  std::vector<Point> pts;
  std::vector<std::string> keys;
  for (double rq : st.rq_m)
    for (int k = 0; k < st.points; ++k) {
      pts.push_back({rq, st.gap_min_m * std::pow(st.gap_max_m / st.gap_min_m, k / double(st.points - 1))});
      keys.push_back(key_of(pts.back().rq, pts.back().h));
    }
  auto work = [&](std::size_t i) {
    const Point p = pts[i];
    egm::Design d = base;
    d.gears.roughness_rq_m = 0.6 * p.rq;   // sqrt(0.6^2 + 0.8^2) = 1
    d.bushing.roughness_rq_m = 0.8 * p.rq;
    egm::BushingState s;
    s.h0_m = s.h1_m = s.h2_m = p.h;
    const egm::FixedGapResult r = egm::evaluate_fixed_gap(d, st.op, s, st.angle_rad, egm::FixedGapOptions{});
    return json{{"rq_m", p.rq}, {"gap_m", p.h}, {"ok", r.ok}, {"message", r.message},
                {"fluid_force_n", r.film_force_n}, {"contact_force_n", r.contact_force_n},
                {"contact_area_percent", 100 * r.contact_area_fraction}};
  };
  auto label = [&](std::size_t i) {
    char b[64];
    std::snprintf(b, sizeof b, "Rq %.2f um, h %.3f um", pts[i].rq * 1e6, pts[i].h * 1e6);
    return std::string(b);
  };
  std::map<std::string, json> done = run_logged_points(st.out_dir, st.name, keys, work, label, a, out);

  // Table, CSV and plot from everything in the log.
  std::ofstream csv(st.out_dir + "/load_support.csv");
  csv << "roughness_rq_um,gap_um,h_over_sigma,fluid_force_n,contact_force_n,total_force_n,contact_share,contact_area_percent,ok,message\n";
  std::vector<egm::img::Series> forces, shares;
  const egm::img::Rgb palette[6] = {{31, 119, 180}, {255, 127, 14}, {44, 160, 44}, {214, 39, 40}, {148, 103, 189}, {140, 86, 75}};
  int failed = 0, ci = 0;
  for (double rq : st.rq_m) {
    egm::img::Series fl, co, sh;
    char lab[64];
    std::snprintf(lab, sizeof lab, "fluid, Rq %.1f um", rq * 1e6);
    fl.label = lab;
    std::snprintf(lab, sizeof lab, "asperities, Rq %.1f um", rq * 1e6);
    co.label = lab;
    std::snprintf(lab, sizeof lab, "Rq %.1f um", rq * 1e6);
    sh.label = lab;
    fl.color = palette[(2 * ci) % 6];
    co.color = palette[(2 * ci + 1) % 6];
    sh.color = palette[(2 * ci + 1) % 6];
    ++ci;
    fl.markers = false;
    for (const Point& p : pts) {
      if (p.rq != rq) continue;
      const json& j = done[key_of(p.rq, p.h)];
      const bool ok = j.value("ok", false);
      const double ff = j.value("fluid_force_n", 0.0), cf = j.value("contact_force_n", 0.0);
      if (!ok) ++failed;
      csv << rq * 1e6 << ',' << p.h * 1e6 << ',' << p.h / rq << ',' << ff << ',' << cf << ',' << ff + cf << ','
          << (ff + cf > 0 ? cf / (ff + cf) : 0) << ',' << j.value("contact_area_percent", 0.0) << ',' << ok << ",\""
          << j.value("message", std::string()) << "\"\n";
      if (!ok) continue;
      fl.x.push_back(p.h * 1e6); fl.y.push_back(ff);
      if (cf >= 1.0) { co.x.push_back(p.h * 1e6); co.y.push_back(cf); }  // a log axis: below 1 N left out
      sh.x.push_back(p.h * 1e6); sh.y.push_back(ff + cf > 0 ? 100 * cf / (ff + cf) : 0);
    }
    forces.push_back(fl);
    forces.push_back(co);
    shares.push_back(sh);
  }
  char cond[96];
  std::snprintf(cond, sizeof cond, "%s %.0f bar %.0f rpm", base.name.c_str(),
                (st.op.outlet_pressure_pa - egm::kAtmosphere_Pa) / 1e5, st.op.speed_rad_per_s * 30 / egm::kPi);
  egm::img::PlotOptions po;
  po.title = std::string("Load support: ") + cond;
  po.xlabel = "uniform gap h [um]";
  po.ylabel = "force on the bushing [N]";
  po.log_x = true;
  po.log_y = true;
  std::string err;
  if (!egm::img::write_line_plot(st.out_dir + "/load_support.png", forces, po, &err)) throw std::runtime_error(err);
  po.title = std::string("Asperity share: ") + cond;
  po.ylabel = "asperity share of the total load [%]";
  po.log_y = false;
  if (!egm::img::write_line_plot(st.out_dir + "/contact_share.png", shares, po, &err)) throw std::runtime_error(err);
  out << "wrote " << st.out_dir << "/load_support.csv, load_support.png, contact_share.png, results.jsonl";
  if (failed) out << " (" << failed << " points failed; reasons in the CSV)";
  out << '\n';
  return failed ? 1 : 0;
}

int run_operating_points(const SweepStudy& st, const egm::Design& base, const SweepArgs& a, std::ostream& out) {
  struct Point { std::string model; double rpm, bar; };
  std::vector<Point> pts;
  for (const std::string& m : st.models)
    for (double n : st.speeds_rpm)
      for (double p : st.pressures_bar) pts.push_back({m, n, p});
  auto key = [](const Point& p) {
    char b[96];
    std::snprintf(b, sizeof b, "%s/%.6g/%.6g", p.model.c_str(), p.rpm, p.bar);
    return std::string(b);
  };
  std::vector<std::string> keys;
  for (const Point& p : pts) keys.push_back(key(p));
  auto work = [&](std::size_t i) {
    const Point p = pts[i];
    egm::OperatingCondition op = st.op;
    op.outlet_pressure_pa = op.case_pressure_pa + p.bar * 1e5;
    op.speed_rad_per_s = p.rpm * egm::kPi / 30;
    egm::ModelOptions o;
    o.film.flow_factors = p.model == "mixed";
    o.contact = p.model == "mixed";
    egm::cavitation_model_from_name(st.cavitation, &o.film.cavitation);
    json j{{"model", p.model}, {"speed_rpm", p.rpm}, {"pressure_bar", p.bar}};
    const egm::Result r = egm::evaluate(base, op, o);
    const egm::Metrics& m = r.metrics;
    j["status"] = egm::to_string(r.status);
    j["message"] = r.message;
    j["wall_time_s"] = r.wall_time_in_seconds;
    j["h_um"] = {r.snapshot_state.h0_m * 1e6, r.snapshot_state.h1_m * 1e6, r.snapshot_state.h2_m * 1e6};
    j["h_min_um"] = m.h_min_m * 1e6;
    j["h_avg_um"] = m.h_avg_m * 1e6;
    j["gni"] = m.gni;
    j["shear_power_w"] = m.shear_power_w;
    j["leakage_power_w"] = m.leakage_power_w;
    j["total_power_w"] = m.total_power_w;
    j["drain_leakage_l_per_min"] = m.machine_drain_leakage_m3_per_s * 6e4;
    j["lateral_torque_nm"] = m.torque_lateral_nm * base.interfaces;
    j["contact_area_percent"] = m.contact_area_percent;
    j["cavitated_area_percent"] = m.cavitated_area_percent;
    j["t_nd"] = m.t_nd;
    return j;
  };
  auto label = [&](std::size_t i) {
    char b[64];
    std::snprintf(b, sizeof b, "%s %.0f rpm %.0f bar", pts[i].model.c_str(), pts[i].rpm, pts[i].bar);
    return std::string(b);
  };
  std::map<std::string, json> done = run_logged_points(st.out_dir, st.name, keys, work, label, a, out);
  std::ofstream csv(st.out_dir + "/operating_points.csv");
  const char* cols[] = {"h_min_um", "h_avg_um", "gni", "shear_power_w", "leakage_power_w", "total_power_w",
                        "drain_leakage_l_per_min", "lateral_torque_nm", "contact_area_percent", "cavitated_area_percent", "t_nd"};
  csv << "model,speed_rpm,pressure_bar,status,h0_um,h1_um,h2_um";
  for (const char* c : cols) csv << ',' << c;
  csv << ",message\n";
  int failed = 0;
  std::map<std::string, std::map<std::string, egm::img::Series>> plots;  // metric -> series
  for (const Point& p : pts) {
    const json& j = done[key(p)];
    const std::string status = j.value("status", std::string("failed"));
    if (status == "failed") ++failed;
    csv << p.model << ',' << p.rpm << ',' << p.bar << ',' << status;
    for (int k = 0; k < 3; ++k) csv << ',' << (j.contains("h_um") ? j["h_um"][k].get<double>() : 0.0);
    for (const char* c : cols) csv << ',' << j.value(c, 0.0);
    csv << ",\"" << j.value("message", std::string()) << "\"\n";
    if (status == "failed") continue;
    char lab[64];
    std::snprintf(lab, sizeof lab, "%s, %.0f rpm", p.model == "mixed" ? "mixed" : "full film", p.rpm);
    for (const char* c : {"drain_leakage_l_per_min", "total_power_w", "h_min_um", "lateral_torque_nm"}) {
      egm::img::Series& se = plots[c][lab];
      se.label = lab;
      se.x.push_back(p.bar);
      se.y.push_back(j.value(c, 0.0));
    }
  }
  const std::map<std::string, std::string> ylabels = {{"drain_leakage_l_per_min", "drain leakage, machine [l/min]"},
                                                      {"total_power_w", "gap power loss per interface [W]"},
                                                      {"h_min_um", "minimum film thickness [um]"},
                                                      {"lateral_torque_nm", "lateral-gap torque, machine [N m]"}};
  for (auto& [metric, series_map] : plots) {
    std::vector<egm::img::Series> series;
    for (auto& [lab, se] : series_map) series.push_back(se);
    egm::img::PlotOptions po;
    po.title = base.name + ": " + metric;
    po.xlabel = "delivery pressure [bar]";
    po.ylabel = ylabels.at(metric);
    std::string err;
    if (!egm::img::write_line_plot(st.out_dir + "/" + metric + ".png", series, po, &err)) throw std::runtime_error(err);
  }
  out << "wrote " << st.out_dir << "/operating_points.csv, {drain_leakage_l_per_min,total_power_w,h_min_um,lateral_torque_nm}.png, results.jsonl";
  if (failed) out << " (" << failed << " points failed; reasons in the CSV)";
  out << '\n';
  return failed ? 1 : 0;
}

}  // namespace egmopt
