#include "egmopt/sweep.hpp"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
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
#include "egm/ehd.hpp"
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
    s.kind = t.choice("kind", {"load_support", "operating_points", "sequence"});
    s.design_path = (base / t.string("design", "design file, relative to the study file")).lexically_normal().string();
    s.out_dir = t.has("output") ? (base / t.string("output", "output folder")).lexically_normal().string()
                                : ("out/" + s.name);
    t.finish();
  }
  if (s.kind == "sequence") {
    if (auto t = r.table_opt("operating_condition")) {  // shared by every leg
      s.op.case_pressure_pa = egm::kAtmosphere_Pa + 1e5 * t->number_or("case_bar", 0.0, egm::Range::closed(-1, 2000), "case pressure, bar gauge");
      s.op.temperature_k = 273.15 + t->number_or("temperature_c", 50.0, {-60, 300, true, true}, "fluid temperature, C");
      t->finish();
    }
    if (auto t = r.table_opt("sweep")) {
      s.carry_state = t->boolean_or("carry_state", true);
      t->finish();
    }
    if (auto t = r.table_opt("model")) {
      s.models = {t->choice_or("film", "mixed", {"mixed", "full_film"})};
      s.cavitation = t->choice_or("cavitation", "jfo", egm::names(egm::kCavitationModels));
      s.march = t->choice_or("march", "transient", {"transient", "periodic"});
      s.steps_per_period = t->integer_or("steps_per_period", 16, 2, 1024, "march steps per tooth pitch (divides 32 x 2^refine)");
      s.max_periods = t->integer_or("max_periods", 40, 1, 100000, "periods marched per condition at most");
      s.periodic_tolerance = t->number_or("periodic_tolerance", 2e-3, egm::Range::open_closed(0, 1),
                                          "change of h over a period / mean h that ends a condition");
      s.thermal = t->boolean_or("thermal", false);
      t->finish();
    } else {
      s.models = {"mixed"};
    }
    const std::vector<egm::TomlReader> legs = r.tables("legs");
    if (legs.empty()) r.fail("legs", "expected at least one [[legs]] table");
    for (const egm::TomlReader& t : legs) {
      SweepStudy::Leg g;
      g.name = t.string("name", "leg name");
      for (const SweepStudy::Leg& o : s.legs)
        if (o.name == g.name) t.fail("name", "expected a name no other leg has");
      g.speed_rad_per_s = egm::kPi / 30 * t.number("speed_rpm", egm::Range::open_closed(0, 1e5), "shaft speed, rpm");
      g.inlet_pressure_pa = egm::kAtmosphere_Pa + 1e5 * t.number_or("inlet_bar", 0.0, egm::Range::closed(-1, 2000), "inlet pressure, bar gauge");
      for (double v : t.numbers("pressures_bar", "outlet pressures in marching order, bar gauge")) {
        if (!(v >= 0 && v <= 2000)) t.fail("pressures_bar", "expected pressures in [0, 2000] bar");
        g.outlet_pressures_pa.push_back(egm::kAtmosphere_Pa + 1e5 * v);
      }
      if (g.outlet_pressures_pa.empty()) t.fail("pressures_bar", "expected at least one pressure");
      g.initial_gap_m = 1e-6 * t.number("initial_gap_um", egm::Range::closed(0.01, 100), "uniform gap of the leg's first condition, um");
      if (t.has("friction_coefficient")) {
        g.friction_coefficient = t.number("friction_coefficient", egm::Range::closed(0, 1), "casing friction coefficient mu_f");
        g.friction_where = t.where("friction_coefficient");
      }
      if (t.has("breakaway_velocity_mm_per_s")) {
        g.breakaway_velocity_m_per_s =
            1e-3 * t.number("breakaway_velocity_mm_per_s", egm::Range::open_closed(0, 1e3), "breakaway velocity v_brk, mm/s");
        g.friction_where = t.where("breakaway_velocity_mm_per_s");
      }
      if (t.has("nose_pressure_percent")) {
        for (double v : t.numbers("nose_pressure_percent", "LP-area pressure per condition, percent from inlet to outlet")) {
          if (!(v >= 0 && v <= 100)) t.fail("nose_pressure_percent", "expected percentages in [0, 100]");
          g.nose_pressure_percent.push_back(v);
        }
        if (g.nose_pressure_percent.size() != 1 && g.nose_pressure_percent.size() != g.outlet_pressures_pa.size())
          t.fail("nose_pressure_percent", "expected one value or one per pressure (" +
                                              std::to_string(g.outlet_pressures_pa.size()) + ")");
      }
      if (t.has("lp_area_mm2")) {
        g.lp_area_m2 = 1e-6 * t.number("lp_area_mm2", egm::Range::non_negative(), "LP balance area of the design, mm^2");
        g.lp_area_where = t.where("lp_area_mm2");
      }
      t.finish();
      s.legs.push_back(g);
    }
    r.finish();
    return s;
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
    s.cavitation = t.choice_or("cavitation", "jfo", egm::names(egm::kCavitationModels));
    s.deformation = t.boolean_or("deformation", false);
    s.thermal = t.boolean_or("thermal", true);
    s.max_periods = t.integer_or("max_periods", egm::ModelOptions{}.max_periods, 1, 100000,
                                 "period-map iterations per condition at most");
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
int run_sequence(const SweepStudy& st, const egm::Design& base, const SweepArgs& a, std::ostream& out);

egm::ModelOptions sequence_options(const SweepStudy& st, const SweepStudy::Leg& leg,
                                   const std::optional<egm::BushingState>& carried) {
  egm::ModelOptions o;
  const bool mixed = st.models.empty() || st.models.front() == "mixed";
  o.film.flow_factors = mixed;
  o.contact = mixed;
  o.film.cavitation = *egm::from_name(egm::kCavitationModels, st.cavitation);
  o.thermal = st.thermal;
  o.steps_per_period = st.steps_per_period;
  o.max_periods = st.max_periods;
  o.periodic_tolerance = st.periodic_tolerance;
  o.initial_gap_m = leg.initial_gap_m;
  if (st.march == "transient") {
    o.quasi_static_start = false;
    o.periodic_solver = egm::ModelOptions::PeriodicSolver::PlainMarch;
  }
  if (carried) o.initial_state = *carried;
  return o;
}

egm::Design sequence_design(const egm::Design& base, const SweepStudy::Leg& leg) {
  egm::Design d = base;
  if (leg.friction_coefficient || leg.breakaway_velocity_m_per_s) {
    if (!d.bushing.friction)
      throw egm::InputError(leg.friction_where + ": the design " + base.source_path +
                            " has no [bushing.friction] table to override (a bearing block needs one)");
    if (leg.friction_coefficient) d.bushing.friction->coefficient = *leg.friction_coefficient;
    if (leg.breakaway_velocity_m_per_s) d.bushing.friction->breakaway_velocity_m_per_s = *leg.breakaway_velocity_m_per_s;
  }
  if (leg.lp_area_m2) {
    d.bushing.balance.lp_area_m2 = *leg.lp_area_m2;
    const double face = d.bushing.outline_m.area();
    if (d.bushing.balance.hp_area_m2 + d.bushing.balance.lp_area_m2 > face)
      throw egm::InputError(leg.lp_area_where + ": HP + LP balance areas exceed the bushing's back face (" +
                            std::to_string(face * 1e6) + " mm^2)");
  }
  return d;
}

std::vector<egm::Result> run_sequence_leg(const SweepStudy& st, const SweepStudy::Leg& leg, const egm::Design& design) {
  std::vector<egm::Result> out;
  std::optional<egm::BushingState> carried;
  egm::Design d = design;
  for (std::size_t k = 0; k < leg.outlet_pressures_pa.size(); ++k) {
    egm::OperatingCondition op = st.op;
    op.outlet_pressure_pa = leg.outlet_pressures_pa[k];
    op.inlet_pressure_pa = leg.inlet_pressure_pa;
    op.speed_rad_per_s = leg.speed_rad_per_s;
    if (!leg.nose_pressure_percent.empty())
      d.bushing.balance.lp_pressure_fraction = leg.nose_pressure_percent[leg.nose_pressure_percent.size() == 1 ? 0 : k] / 100;
    out.push_back(egm::evaluate(d, op, sequence_options(st, leg, carried)));
    if (out.back().status == egm::EvalStatus::Failed) break;
    if (st.carry_state) carried = out.back().snapshot_state;
  }
  return out;
}

int run_sweep(const SweepArgs& a, std::ostream& out) {
  const SweepStudy st = read_sweep_study(a.study);
  const egm::Design base = egm::load_design(st.design_path);
  if (st.kind == "operating_points") return run_operating_points(st, base, a, out);
  if (st.kind == "sequence") return run_sequence(st, base, a, out);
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

// A number as a stream writes it by default (6 significant digits).
static std::string num_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

int run_operating_points(const SweepStudy& st, const egm::Design& base, const SweepArgs& a, std::ostream& out) {
  struct Point { std::string model; double rpm, bar; };
  std::vector<Point> pts;
  for (const std::string& m : st.models)
    for (double n : st.speeds_rpm)
      for (double p : st.pressures_bar) pts.push_back({m, n, p});
  // (an elastic point is keyed apart: a study switched to deformation does
  // not pick up its rigid results from the log, nor the other way round)
  // (and so is one given more periods than the default: its status may differ)
  auto key = [&st](const Point& p) {
    char b[140];
    std::snprintf(b, sizeof b, "%s/%.6g/%.6g%s%s", p.model.c_str(), p.rpm, p.bar, st.deformation ? "/elastic" : "",
                  st.thermal ? "" : "/isothermal");
    std::string k = b;
    if (st.max_periods != egm::ModelOptions{}.max_periods) k += "/periods" + std::to_string(st.max_periods);
    return k;
  };
  // The FE influence matrices, built (or read from the cache) once for all points.
  std::shared_ptr<const egm::DeformationModel> model;
  if (st.deformation) {
    egm::StructureOptions so;
    so.cache_dir = egm::default_structure_cache_dir();
    auto m = std::make_shared<egm::DeformationModel>(base, so);
    if (!m->ok()) throw std::runtime_error("structure model failed: " + m->report());
    out << "deformation: " << m->report() << '\n';
    model = m;
  }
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
    o.film.cavitation = *egm::from_name(egm::kCavitationModels, st.cavitation);
    o.thermal = st.thermal;
    o.max_periods = st.max_periods;
    if (model) {  // elastic only: thermal deformation would need the thermal model's heat fluxes, which a sweep does not tune
      o.deformation = model;
      o.elastic = true;
      o.thermal_deformation = false;
    }
    json j{{"model", p.model}, {"speed_rpm", p.rpm}, {"pressure_bar", p.bar}, {"deformation", st.deformation}, {"thermal", st.thermal}};
    const egm::Result r = egm::evaluate(base, op, o);
    const egm::Metrics& m = r.metrics;
    j["status"] = egm::to_string(r.status);
    j["message"] = r.message;
    j["wall_time_s"] = r.wall_time_in_seconds;
    if (r.status == egm::EvalStatus::Failed) return j;  // no results of a failed state
    j["h_um"] = {r.snapshot_state.h0_m * 1e6, r.snapshot_state.h1_m * 1e6, r.snapshot_state.h2_m * 1e6};
    j["h_min_um"] = m.h_min_m * 1e6;
    j["h_avg_um"] = m.h_avg_m * 1e6;
    j["gni"] = m.gni;
    j["shear_power_w"] = m.shear_power_w;
    j["leakage_power_w"] = m.leakage_power_w;
    j["total_power_w"] = m.total_power_w;
    j["machine_total_power_w"] = m.machine_total_power_w;
    j["drain_leakage_l_per_min"] = m.machine_drain_leakage_m3_per_s * 6e4;
    j["lateral_torque_nm"] = m.machine_torque_lateral_nm;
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
                        "machine_total_power_w", "drain_leakage_l_per_min", "lateral_torque_nm", "contact_area_percent",
                        "cavitated_area_percent", "t_nd"};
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
    // (a failed point has no values: empty cells, never zeros)
    for (int k = 0; k < 3; ++k) csv << ',' << (j.contains("h_um") ? num_text(j["h_um"][k].get<double>()) : "");
    for (const char* c : cols) csv << ',' << (j.contains(c) && j[c].is_number() ? num_text(j[c].get<double>()) : "");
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
    const std::map<std::string, std::string> titles = {{"drain_leakage_l_per_min", "drain leakage"},
                                                       {"total_power_w", "power loss"},
                                                       {"h_min_um", "h min"},
                                                       {"lateral_torque_nm", "lateral torque"}};
    po.title = base.name + ": " + titles.at(metric) + (st.deformation ? ", elastic" : ", rigid") +
               (st.thermal ? ", thermal" : ", isothermal");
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

int run_sequence(const SweepStudy& st, const egm::Design& base, const SweepArgs& a, std::ostream& out) {
  std::vector<egm::Design> designs;
  for (const SweepStudy::Leg& leg : st.legs) designs.push_back(sequence_design(base, leg));  // checks the overrides first
  std::vector<std::string> keys;
  for (const SweepStudy::Leg& leg : st.legs) keys.push_back("leg/" + leg.name);
  auto work = [&](std::size_t i) {
    const SweepStudy::Leg& leg = st.legs[i];
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<egm::Result> rs = run_sequence_leg(st, leg, designs[i]);
    json conds = json::array();
    bool ok = true;
    for (std::size_t k = 0; k < leg.outlet_pressures_pa.size(); ++k) {
      const double bar = (leg.outlet_pressures_pa[k] - st.op.case_pressure_pa) / 1e5;
      if (k >= rs.size()) {
        conds.push_back({{"pressure_bar", bar}, {"status", "skipped"}, {"message", "an earlier condition of the leg failed"}});
        continue;
      }
      const egm::Result& r = rs[k];
      if (r.status == egm::EvalStatus::Failed) ok = false;
      double fmax = 0;
      for (const egm::StepRecord& s : r.last_period) fmax = std::max(fmax, std::abs(s.friction.force_n));
      const double nose = leg.nose_pressure_percent.empty() ? 100 * designs[i].bushing.balance.lp_pressure_fraction
                          : leg.nose_pressure_percent[leg.nose_pressure_percent.size() == 1 ? 0 : k];
      conds.push_back({{"pressure_bar", bar}, {"nose_pressure_percent", nose}, {"status", egm::to_string(r.status)}, {"message", r.message},
                       {"start_h_um", {r.start_state.h0_m * 1e6, r.start_state.h1_m * 1e6, r.start_state.h2_m * 1e6}},
                       {"h_um", {r.snapshot_state.h0_m * 1e6, r.snapshot_state.h1_m * 1e6, r.snapshot_state.h2_m * 1e6}},
                       {"h_avg_um", r.metrics.h_avg_m * 1e6}, {"h_min_um", r.metrics.h_min_m * 1e6},
                       {"periods", r.periods}, {"periodic_error", r.periodic_error},
                       {"max_friction_n", fmax}, {"total_power_w", r.metrics.total_power_w},
                       {"wall_time_s", r.wall_time_in_seconds}});
    }
    return json{{"leg", leg.name}, {"ok", ok}, {"conditions", conds},
                {"wall_time_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}};
  };
  auto label = [&](std::size_t i) { return "leg " + st.legs[i].name; };
  std::map<std::string, json> done = run_logged_points(st.out_dir, st.name, keys, work, label, a, out);

  // CSV and the plot of h_rel = h0 - h0(first condition of the leg) against outlet pressure
  std::ofstream csv(st.out_dir + "/sequence.csv");
  csv << "leg,index,direction,pressure_bar,speed_rpm,inlet_bar,status,start_h0_um,h0_um,h1_um,h2_um,h_rel_um,"
         "h_avg_um,h_min_um,periods,periodic_error,max_friction_n,total_power_w,wall_time_s,nose_pressure_percent,message\n";
  std::vector<egm::img::Series> nose_series;  // h0 against the nose pressure, legs that vary it
  const egm::img::Rgb palette[6] = {{31, 119, 180}, {255, 127, 14}, {44, 160, 44}, {214, 39, 40}, {148, 103, 189}, {140, 86, 75}};
  std::vector<egm::img::Series> series;
  int failed = 0;
  for (std::size_t i = 0; i < st.legs.size(); ++i) {
    const SweepStudy::Leg& leg = st.legs[i];
    const json& j = done[keys[i]];
    const json conds = j.value("conditions", json::array());
    egm::img::Series up, down;
    up.label = leg.name + " rising";
    down.label = leg.name + " falling";
    up.color = palette[(2 * i) % 6];
    down.color = palette[(2 * i + 1) % 6];
    double h_first = std::nan(""), prev_bar = -1e300;
    bool falling = false;
    for (std::size_t k = 0; k < conds.size(); ++k) {
      const json& c = conds[k];
      const std::string status = c.value("status", std::string("failed"));
      if (status == "failed" || status == "skipped") ++failed;
      const double bar = c.value("pressure_bar", 0.0);
      if (k > 0 && bar < prev_bar) falling = true;
      if (k > 0 && bar > prev_bar) falling = false;
      const bool has = c.contains("h_um") && status != "failed";
      const double h0 = has ? c["h_um"][0].get<double>() : std::nan("");
      if (k == 0) h_first = h0;
      const double rel = h0 - h_first;
      csv << leg.name << ',' << k << ',' << (falling ? "falling" : "rising") << ',' << bar << ','
          << leg.speed_rad_per_s * 30 / egm::kPi << ',' << (leg.inlet_pressure_pa - st.op.case_pressure_pa) / 1e5 << ','
          << status << ',' << (c.contains("start_h_um") ? c["start_h_um"][0].get<double>() : std::nan("")) << ',';
      for (int m = 0; m < 3; ++m) csv << (has ? c["h_um"][m].get<double>() : std::nan("")) << ',';
      csv << rel << ',' << c.value("h_avg_um", 0.0) << ',' << c.value("h_min_um", 0.0) << ',' << c.value("periods", 0) << ','
          << c.value("periodic_error", 0.0) << ',' << c.value("max_friction_n", 0.0) << ',' << c.value("total_power_w", 0.0)
          << ',' << c.value("wall_time_s", 0.0) << ',' << c.value("nose_pressure_percent", 0.0) << ",\""
          << c.value("message", std::string()) << "\"\n";
      if (has && leg.nose_pressure_percent.size() > 1) {
        if (nose_series.empty() || nose_series.back().label != leg.name) {
          nose_series.emplace_back();
          nose_series.back().label = leg.name;
          nose_series.back().color = palette[nose_series.size() % 6];
        }
        nose_series.back().x.push_back(c.value("nose_pressure_percent", 0.0));
        nose_series.back().y.push_back(h0);
      }
      if (has && std::isfinite(rel)) {
        // the turning point belongs to both parts, so the loop is closed
        const bool turn_next = k + 1 < conds.size() && conds[k + 1].value("pressure_bar", 0.0) < bar && !falling;
        if (!falling || turn_next) { up.x.push_back(bar); up.y.push_back(rel); }
        if (falling || turn_next) { down.x.push_back(bar); down.y.push_back(rel); }
      }
      prev_bar = bar;
    }
    if (!up.x.empty()) series.push_back(up);
    if (!down.x.empty()) series.push_back(down);
  }
  if (!series.empty()) {
    egm::img::PlotOptions po;
    po.title = base.name + ": h_rel = h0 - h0(first of leg)";
    po.xlabel = "outlet pressure [bar gauge]";
    po.ylabel = "h_rel [um]";
    std::string err;
    if (!egm::img::write_line_plot(st.out_dir + "/h_rel.png", series, po, &err)) throw std::runtime_error(err);
  }
  if (!nose_series.empty()) {
    egm::img::PlotOptions po;
    po.title = base.name + ": h0 against nose pressure";
    po.xlabel = "LP-area (nose) pressure [% from inlet to outlet]";
    po.ylabel = "h0 [um]";
    std::string err;
    if (!egm::img::write_line_plot(st.out_dir + "/h0_vs_nose.png", nose_series, po, &err)) throw std::runtime_error(err);
  }
  out << "wrote " << st.out_dir << "/sequence.csv, h_rel.png" << (nose_series.empty() ? "" : ", h0_vs_nose.png")
      << ", results.jsonl";
  if (failed) out << " (" << failed << " conditions failed or skipped; reasons in the CSV)";
  out << '\n';
  return failed ? 1 : 0;
}

}  // namespace egmopt
