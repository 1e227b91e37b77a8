#include "egmopt/study.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "egm/design_io.hpp"
#include "egm/evaluate.hpp"
#include "egm/image.hpp"
#include "egm/input_error.hpp"
#include "egm/toml_reader.hpp"

namespace egmopt {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

// ---------------------------------------------------------------- running
namespace {

std::map<std::string, double> metric_map(const egm::Metrics& m) {
  return {{"total_power_w", m.total_power_w},
          {"shear_power_w", m.shear_power_w},
          {"leakage_power_w", m.leakage_power_w},
          {"contact_friction_power_w", m.contact_friction_power_w},
          {"machine_total_power_w", m.machine_total_power_w},
          {"drain_leakage_lpm", m.drain_leakage_m3_per_s * 6e4},
          {"machine_drain_leakage_lpm", m.machine_drain_leakage_m3_per_s * 6e4},
          {"gni", m.gni},
          {"gni_max", m.gni_max},
          {"h_min_um", m.h_min_m * 1e6},
          {"h_avg_um", m.h_avg_m * 1e6},
          {"h_max_um", m.h_max_m * 1e6},
          {"lambda", m.lambda},
          {"contact_area_percent", m.contact_area_percent},
          {"cavitated_area_percent", m.cavitated_area_percent},
          {"net_flow_error", m.net_flow_error},
          {"torque_lateral_nm", m.torque_lateral_nm},
          {"t_nd", m.t_nd},
          {"eta_lat", m.eta_lat},
          {"eta_hm", m.eta_hm}};
}

egm::ModelOptions model_options(const StudyModel& m) {
  egm::ModelOptions o;
  o.grid.refine = m.refine;
  o.film.flow_factors = m.mixed;
  o.contact = m.mixed;
  o.steps_per_period = m.steps_per_period;
  o.max_periods = m.max_periods;
  o.thermal = m.thermal;
  o.film.cavitation = *egm::from_name(egm::kCavitationModels, m.cavitation);  // (checked on reading)
  o.zoom.enabled = o.film.cavitation != egm::CavitationModel::SwiftStieber;  // (egm/zoom.hpp: not with it)
  return o;
}

class StudyBar {
 public:
  explicit StudyBar(bool on) : on_(on && isatty(fileno(stderr))) {}
  void show(const Progress& p, std::size_t done, std::size_t total) {
    if (!on_) return;
    const int width = 24;
    const double f = p.budget ? static_cast<double>(p.evaluations) / static_cast<double>(p.budget) : 0;
    const int fill = static_cast<int>(std::lround(f * width));
    std::fprintf(stderr, "\r[%s%s] %zu/%zu designs | iter %d | front %zu | HV %.4g | batch %zu/%zu   ",
                 std::string(static_cast<std::size_t>(fill), '#').c_str(),
                 std::string(static_cast<std::size_t>(width - fill), '.').c_str(), p.evaluations, p.budget, p.iteration,
                 p.front_size, p.hypervolume, done, total);
    std::fflush(stderr);
  }
  void clear() {
    if (on_) std::fprintf(stderr, "\r%110s\r", "");
  }

 private:
  bool on_;
};

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
  if (!f) throw std::runtime_error(path + ": cannot write");
}

std::string csv_escape(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return o + "\"";
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.8g", v);
  return b;
}

}  // namespace

StudyOutcome run_optimization(const OptimizationStudy& st, const OptimizeArgs& a, std::ostream& out) {
  const auto t0 = std::chrono::steady_clock::now();
  const egm::Design base = egm::load_design(st.design_path);
  DesignSpace space;
  try {
    space = DesignSpace(base, st.variables);
  } catch (const std::invalid_argument& e) {
    throw egm::InputError(st.path + ": variables: " + e.what());
  }
  std::error_code ec;
  fs::create_directories(st.out_dir, ec);
  if (ec) throw egm::InputError(st.out_dir + ": cannot create the output folder: " + ec.message());
  const std::string log_path = st.out_dir + "/evaluations.jsonl";
  if (fs::exists(log_path) && fs::file_size(log_path) > 0 && !a.resume) {
    if (!a.restart)
      throw egm::InputError(log_path + ": holds evaluations of an earlier run of this study; pass --resume to continue it "
                                       "or --restart to start over (the old log is kept, renamed)");
    const std::string kept = log_path + "." + std::to_string(std::time(nullptr)) + ".old";
    fs::rename(log_path, kept, ec);
    if (ec) throw egm::InputError(log_path + ": cannot rename to " + kept + ": " + ec.message());
    out << "restart: the earlier log is kept as " << kept << '\n';
  }

  const egm::ModelOptions mo = model_options(st.model);
  std::vector<std::string> ckeys;
  for (const auto& c : st.conditions) ckeys.push_back(c.spec);
  // The cache key: model settings + the base design file's text.
  const std::string model_key = st.model.key() + "|design=" + read_text(st.design_path);
  const bool accept_np = st.model.accept_not_periodic;
  auto f = [&space, &st, mo, accept_np](const std::vector<double>& x, std::size_t c) {
    EvalRecord r;
    egm::Design d;
    try {
      d = space.apply(x);
    } catch (const std::exception& e) {
      r.status = "invalid_design";
      r.message = e.what();
      return r;
    }
    const egm::Result res = egm::evaluate(d, st.conditions[c].op, mo);
    r.metrics = metric_map(res.metrics);
    r.metrics["periods"] = res.periods;
    r.metrics["periodic_error"] = res.periodic_error;
    r.status = egm::to_string(res.status);
    r.message = res.message;
    r.ok = res.status == egm::EvalStatus::Converged || (accept_np && res.status == egm::EvalStatus::NotPeriodic);
    return r;
  };
  auto evaluator = std::make_shared<Evaluator>(f, ckeys, model_key, log_path, a.threads);
  if (evaluator->loaded() > 0) out << "resume: " << evaluator->loaded() << " evaluations read from " << log_path << '\n';
  StudyProblem problem(space, st.objectives, st.constraints, evaluator);
  const std::size_t budget = a.max_evaluations > 0 ? static_cast<std::size_t>(a.max_evaluations) : st.max_evaluations;
  Session session(problem, budget, st.hypervolume_reference);
  std::unique_ptr<Algorithm> alg;
  try {
    alg = make_algorithm(st.algorithm);
  } catch (const std::invalid_argument& e) {
    throw egm::InputError(st.path + ": algorithm: " + e.what());
  }
  StudyBar bar(!a.quiet);
  Progress last;
  last.budget = budget;
  session.on_progress = [&](const Progress& p) {
    last = p;
    bar.show(p, 0, 0);
  };
  evaluator->on_evaluation = [&](std::size_t done, std::size_t total) { bar.show(last, done, total); };

  out << st.name << ": " << alg->name() << " on " << space.dimension() << " variables, " << st.conditions.size()
      << " operating condition(s), " << st.objectives.size() << " objective(s), budget " << budget << " designs\n";
  // The nominal design first: it anchors the hypervolume reference and the plot.
  const std::vector<double> u0 = problem.start();
  const Fitness f0 = session.evaluate(u0);
  alg->run(session);
  bar.clear();

  // ---------------------------------------------------------------- outputs
  const auto& all = session.all();
  const auto& front = session.archive().front();
  const std::vector<std::string> onames = problem.objective_names(), cnames = problem.constraint_names();
  StudyOutcome oc;
  oc.evaluations = session.used();
  oc.runs = evaluator->runs();
  oc.reused = evaluator->reused();
  oc.busy_seconds = evaluator->busy_seconds();
  oc.front = front;
  for (const auto& p : front) oc.front_x.push_back(space.to_physical(p.u));
  oc.hypervolume = session.reference().empty() ? 0.0 : session.archive().hypervolume(session.reference());
  for (const auto& p : all) oc.failed += p.fitness.ok ? 0 : 1;

  auto header = [&](std::ostringstream& s) {
    for (const auto& v : st.variables) s << v.name << ',';
    for (const auto& n : onames) s << n << ',';
    for (const auto& n : cnames) s << n << ',';
  };
  {  // every design evaluated
    std::ostringstream s;
    s << "index,";
    header(s);
    s << "ok,feasible,on_front,message\n";
    for (const auto& p : all) {
      s << p.order << ',';
      for (double x : space.to_physical(p.u)) s << num(x) << ',';
      for (std::size_t k = 0; k < onames.size(); ++k) s << (p.fitness.ok ? num(p.fitness.objectives[k]) : "") << ',';
      for (std::size_t k = 0; k < cnames.size(); ++k) s << (p.fitness.ok ? num(p.fitness.constraints[k]) : "") << ',';
      bool on = false;
      for (const auto& q : front) on = on || q.u == p.u;
      s << (p.fitness.ok ? 1 : 0) << ',' << (p.fitness.feasible() ? 1 : 0) << ',' << (on ? 1 : 0) << ','
        << csv_escape(p.fitness.message) << '\n';
    }
    write_text(st.out_dir + "/evaluations.csv", s.str());
  }
  {  // the front: CSV, JSON, one design file per point
    const fs::path ddir = fs::path(st.out_dir) / "pareto_designs";
    fs::create_directories(ddir, ec);
    for (const auto& e : fs::directory_iterator(ddir, ec))
      if (e.path().extension() == ".toml") fs::remove(e.path(), ec);  // a rerun's front replaces the last one
    const toml::table base_file = egm::parse_toml_file(st.design_path);
    std::ostringstream s;
    s << "point,";
    header(s);
    s << "design_file\n";
    json jf = json::array();
    for (std::size_t i = 0; i < front.size(); ++i) {
      const auto& p = front[i];
      const std::vector<double> x = space.to_physical(p.u);
      char name[32];
      std::snprintf(name, sizeof name, "point_%03zu.toml", i + 1);
      const std::string dpath = (ddir / name).string();
      {
        std::ostringstream t;
        t << "# Pareto point " << i + 1 << " of study \"" << st.name << "\" (egmopt optimize " << st.path << ")\n# from "
          << st.design_path << " with";
        for (std::size_t k = 0; k < x.size(); ++k) t << ' ' << st.variables[k].name << " = " << num(x[k]);
        t << "\n# objectives:";
        for (std::size_t k = 0; k < onames.size(); ++k) t << ' ' << onames[k] << " = " << num(p.fitness.objectives[k]);
        t << "\n\n" << space.apply_toml(base_file, x) << '\n';
        write_text(dpath, t.str());
      }
      s << i + 1 << ',';
      for (double v : x) s << num(v) << ',';
      for (double v : p.fitness.objectives) s << num(v) << ',';
      for (double v : p.fitness.constraints) s << num(v) << ',';
      s << dpath << '\n';
      json jp;
      jp["point"] = i + 1;
      jp["design_file"] = dpath;
      for (std::size_t k = 0; k < x.size(); ++k) jp["variables"][st.variables[k].name] = x[k];
      for (std::size_t k = 0; k < onames.size(); ++k) jp["objectives"][onames[k]] = p.fitness.objectives[k];
      for (std::size_t k = 0; k < cnames.size(); ++k) jp["constraints"][cnames[k]] = p.fitness.constraints[k];
      const auto recs = evaluator->evaluate({x})[0];  // cached
      for (std::size_t c = 0; c < recs.size(); ++c) {
        json m = json::object();
        for (const auto& [k, v] : recs[c].metrics) m[k] = std::isfinite(v) ? json(v) : json(nullptr);
        jp["conditions"][st.conditions[c].name] = m;
      }
      jf.push_back(jp);
    }
    write_text(st.out_dir + "/pareto.csv", s.str());
    json j;
    j["study"] = st.name;
    j["algorithm"] = alg->name();
    j["objectives"] = onames;
    j["constraints"] = cnames;
    j["hypervolume_reference"] = session.reference();
    j["hypervolume"] = oc.hypervolume;
    j["evaluations"] = oc.evaluations;
    {
      json n;
      const std::vector<double> x0 = space.to_physical(u0);
      for (std::size_t k = 0; k < x0.size(); ++k) n["variables"][st.variables[k].name] = x0[k];
      n["ok"] = f0.ok;
      n["message"] = f0.message;
      if (f0.ok)
        for (std::size_t k = 0; k < onames.size(); ++k) n["objectives"][onames[k]] = f0.objectives[k];
      j["nominal"] = n;
    }
    j["front"] = jf;
    write_text(st.out_dir + "/pareto.json", j.dump(2) + "\n");
  }
  {  // hypervolume history
    std::ostringstream s;
    s << "iteration,evaluations,front_size,hypervolume\n";
    for (const auto& h : session.history())
      s << h.iteration << ',' << h.evaluations << ',' << h.front_size << ',' << num(h.hypervolume) << '\n';
    write_text(st.out_dir + "/hypervolume.csv", s.str());
    egm::img::Series hv{"hypervolume", {}, {}};
    for (const auto& h : session.history()) {
      hv.x.push_back(static_cast<double>(h.evaluations));
      hv.y.push_back(h.hypervolume);
    }
    std::string err;
    egm::img::PlotOptions po;
    po.title = st.name + ": hypervolume of the front";
    po.xlabel = "designs evaluated";
    po.ylabel = "hypervolume";
    if (!egm::img::write_line_plot(st.out_dir + "/hypervolume.png", {hv}, po, &err)) out << "warning: " << err << '\n';
  }
  {  // the front picture: first two objectives (or objective vs evaluation)
    std::string err;
    egm::img::PlotOptions po;
    po.title = st.name + ": Pareto front";
    std::vector<egm::img::Series> ser;
    egm::img::Series pts{"evaluated (feasible)", {}, {}, {170, 170, 170}, true, false};
    egm::img::Series bad{"infeasible", {}, {}, {240, 170, 120}, true, false};
    egm::img::Series fr{"Pareto front", {}, {}, {31, 119, 180}, true, true};
    egm::img::Series nom{"nominal design", {}, {}, {214, 39, 40}, true, false};
    const bool two = onames.size() >= 2;
    po.xlabel = two ? onames[0] : "design evaluated";
    po.ylabel = two ? onames[1] : onames[0];
    for (const auto& p : all) {
      if (!p.fitness.ok) continue;
      auto& target = p.fitness.feasible() ? pts : bad;
      target.x.push_back(two ? p.fitness.objectives[0] : static_cast<double>(p.order));
      target.y.push_back(two ? p.fitness.objectives[1] : p.fitness.objectives[0]);
    }
    for (const auto& p : front) {
      fr.x.push_back(two ? p.fitness.objectives[0] : static_cast<double>(p.order));
      fr.y.push_back(two ? p.fitness.objectives[1] : p.fitness.objectives[0]);
    }
    if (f0.ok) {
      nom.x.push_back(two ? f0.objectives[0] : 0.0);
      nom.y.push_back(two ? f0.objectives[1] : f0.objectives[0]);
    }
    for (auto* se : {&pts, &bad, &fr, &nom})
      if (!se->x.empty()) ser.push_back(*se);
    if (!ser.empty() && !egm::img::write_line_plot(st.out_dir + "/front.png", ser, po, &err))
      out << "warning: " << err << '\n';
  }
  oc.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  {
    json j;
    j["study"] = st.path;
    j["design"] = st.design_path;
    j["model"] = st.model.key();
    j["algorithm"] = st.algorithm.name;
    j["seed"] = st.algorithm.seed;
    j["budget"] = budget;
    j["designs_evaluated"] = oc.evaluations;
    j["evaluations_run"] = oc.runs;
    j["evaluations_reused_from_log"] = oc.reused;
    j["designs_failed"] = oc.failed;
    j["wall_seconds"] = oc.wall_seconds;
    j["evaluation_seconds_summed"] = oc.busy_seconds;
    j["evaluations_per_minute"] = oc.wall_seconds > 0 ? 60.0 * static_cast<double>(oc.runs) / oc.wall_seconds : 0.0;
    write_text(st.out_dir + "/run.json", j.dump(2) + "\n");
  }
  // A readable report.
  out << "designs evaluated  " << oc.evaluations << " (" << oc.runs << " evaluations run now, " << oc.reused
      << " reused from the log, " << oc.failed << " designs failed)\n";
  out << "wall time          " << num(oc.wall_seconds) << " s";
  if (oc.runs > 0) out << " (" << num(60.0 * static_cast<double>(oc.runs) / oc.wall_seconds) << " evaluations per minute)";
  out << "\nPareto front       " << front.size() << " points, hypervolume " << num(oc.hypervolume) << '\n';
  std::ostringstream tab;
  tab << std::left;
  for (const auto& v : st.variables) tab << std::setw(18) << v.name;
  for (const auto& n : onames) tab << std::setw(26) << n;
  out << "  " << tab.str() << '\n';
  auto row = [&](const std::vector<double>& x, const Fitness& fit, const std::string& tag) {
    std::ostringstream r;
    r << std::left;
    for (double v : x) r << std::setw(18) << num(v);
    for (std::size_t k = 0; k < onames.size(); ++k) r << std::setw(26) << (fit.ok ? num(fit.objectives[k]) : "-");
    out << "  " << r.str() << tag << '\n';
  };
  row(space.to_physical(u0), f0, f0.ok ? std::string("(nominal)") : "(nominal: " + f0.message + ")");
  for (const auto& p : front) row(space.to_physical(p.u), p.fitness, "");
  out << "wrote              " << st.out_dir << "/{pareto.csv,pareto.json,pareto_designs/,evaluations.csv,"
      << "evaluations.jsonl,hypervolume.csv,front.png,hypervolume.png,run.json}\n";
  return oc;
}

int run_optimize(const OptimizeArgs& a, std::ostream& out) {
  if (a.resume && a.restart) throw egm::InputError("optimize: --resume and --restart exclude each other");
  if (a.threads < 0) throw egm::InputError("optimize: --threads: expected >= 0");
  const OptimizationStudy st = read_optimization_study(a.study);
  const StudyOutcome oc = run_optimization(st, a, out);
  return oc.front.empty() ? 1 : 0;
}

}  // namespace egmopt
