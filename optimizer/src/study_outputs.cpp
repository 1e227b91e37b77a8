#include "study_outputs.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "egm/image.hpp"
#include "egm/toml_reader.hpp"

namespace egmopt {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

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

// The columns of a design: its variables, objectives and constraints ("a,b,c,").
void design_columns(const FinishedStudy& f, std::ostringstream& s) {
  for (const auto& v : f.study.variables) s << v.name << ',';
  for (const auto& n : f.objective_names) s << n << ',';
  for (const auto& n : f.constraint_names) s << n << ',';
}

// The text of the front's i-th design file: where it comes from, then the
// base design file with the point's variables.
std::string front_design_file(const FinishedStudy& f, std::size_t i, const ArchivePoint& p, const std::vector<double>& x,
                              const toml::table& base_file) {
  const OptimizationStudy& st = f.study;
  std::ostringstream t;
  t << "# Pareto point " << i + 1 << " of study \"" << st.name << "\" (egmopt optimize " << st.path << ")\n# from "
    << st.design_path << " with";
  for (std::size_t k = 0; k < x.size(); ++k) t << ' ' << st.variables[k].name << " = " << num(x[k]);
  t << "\n# objectives:";
  for (std::size_t k = 0; k < f.objective_names.size(); ++k) t << ' ' << f.objective_names[k] << " = " << num(p.fitness.objectives[k]);
  t << "\n\n" << f.space.apply_toml(base_file, x) << '\n';
  return t.str();
}

// The front's i-th point in pareto.json, with its metrics at every condition.
json front_point_json(const FinishedStudy& f, std::size_t i, const ArchivePoint& p, const std::vector<double>& x,
                      const std::string& dpath) {
  const OptimizationStudy& st = f.study;
  json jp;
  jp["point"] = i + 1;
  jp["design_file"] = dpath;
  for (std::size_t k = 0; k < x.size(); ++k) jp["variables"][st.variables[k].name] = x[k];
  for (std::size_t k = 0; k < f.objective_names.size(); ++k) jp["objectives"][f.objective_names[k]] = p.fitness.objectives[k];
  for (std::size_t k = 0; k < f.constraint_names.size(); ++k) jp["constraints"][f.constraint_names[k]] = p.fitness.constraints[k];
  const auto recs = f.evaluator.evaluate({x})[0];  // cached
  for (std::size_t c = 0; c < recs.size(); ++c) {
    json m = json::object();
    for (const auto& [k, v] : recs[c].metrics) m[k] = std::isfinite(v) ? json(v) : json(nullptr);
    jp["conditions"][st.conditions[c].name] = m;
  }
  return jp;
}

json nominal_json(const FinishedStudy& f) {
  json n;
  const std::vector<double> x0 = f.space.to_physical(f.nominal_u);
  for (std::size_t k = 0; k < x0.size(); ++k) n["variables"][f.study.variables[k].name] = x0[k];
  n["ok"] = f.nominal.ok;
  n["message"] = f.nominal.message;
  if (f.nominal.ok)
    for (std::size_t k = 0; k < f.objective_names.size(); ++k) n["objectives"][f.objective_names[k]] = f.nominal.objectives[k];
  return n;
}

void write_pareto_json(const FinishedStudy& f, const StudyOutcome& oc, const json& front) {
  json j;
  j["study"] = f.study.name;
  j["algorithm"] = f.algorithm;
  j["objectives"] = f.objective_names;
  j["constraints"] = f.constraint_names;
  j["hypervolume_reference"] = f.session.reference();
  j["hypervolume"] = oc.hypervolume;
  j["evaluations"] = oc.evaluations;
  j["nominal"] = nominal_json(f);
  j["front"] = front;
  write_text(f.study.out_dir + "/pareto.json", j.dump(2) + "\n");
}

// A point of the front picture: the first two objectives, or (one objective)
// the objective against the point's order of evaluation.
void add_point(egm::img::Series& s, bool two, const Fitness& fit, double order) {
  s.x.push_back(two ? fit.objectives[0] : order);
  s.y.push_back(two ? fit.objectives[1] : fit.objectives[0]);
}

}  // namespace

StudyOutcome outcome_of(const FinishedStudy& f) {
  const auto& front = f.session.archive().front();
  StudyOutcome oc;
  oc.evaluations = f.session.used();
  oc.runs = f.evaluator.runs();
  oc.reused = f.evaluator.reused();
  oc.busy_time_s = f.evaluator.busy_time_s();
  oc.front = front;
  for (const auto& p : front) oc.front_x.push_back(f.space.to_physical(p.u));
  oc.hypervolume = f.session.reference().empty() ? 0.0 : f.session.archive().hypervolume(f.session.reference());
  for (const auto& p : f.session.all()) oc.failed += p.fitness.ok ? 0 : 1;
  return oc;
}

void write_evaluations_csv(const FinishedStudy& f) {
  const auto& front = f.session.archive().front();
  std::ostringstream s;
  s << "index,";
  design_columns(f, s);
  s << "ok,feasible,on_front,message\n";
  for (const auto& p : f.session.all()) {
    s << p.order << ',';
    for (double x : f.space.to_physical(p.u)) s << num(x) << ',';
    for (std::size_t k = 0; k < f.objective_names.size(); ++k) s << (p.fitness.ok ? num(p.fitness.objectives[k]) : "") << ',';
    for (std::size_t k = 0; k < f.constraint_names.size(); ++k) s << (p.fitness.ok ? num(p.fitness.constraints[k]) : "") << ',';
    bool on = false;
    for (const auto& q : front) on = on || q.u == p.u;
    s << (p.fitness.ok ? 1 : 0) << ',' << (p.fitness.feasible() ? 1 : 0) << ',' << (on ? 1 : 0) << ','
      << csv_escape(p.fitness.message) << '\n';
  }
  write_text(f.study.out_dir + "/evaluations.csv", s.str());
}

void write_front(const FinishedStudy& f, const StudyOutcome& oc) {
  const OptimizationStudy& st = f.study;
  const auto& front = f.session.archive().front();
  std::error_code ec;
  const fs::path ddir = fs::path(st.out_dir) / "pareto_designs";
  fs::create_directories(ddir, ec);
  for (const auto& e : fs::directory_iterator(ddir, ec))
    if (e.path().extension() == ".toml") fs::remove(e.path(), ec);  // a rerun's front replaces the last one
  const toml::table base_file = egm::parse_toml_file(st.design_path);
  std::ostringstream s;
  s << "point,";
  design_columns(f, s);
  s << "design_file\n";
  json jf = json::array();
  for (std::size_t i = 0; i < front.size(); ++i) {
    const auto& p = front[i];
    const std::vector<double> x = f.space.to_physical(p.u);
    char name[32];
    std::snprintf(name, sizeof name, "point_%03zu.toml", i + 1);
    const std::string dpath = (ddir / name).string();
    write_text(dpath, front_design_file(f, i, p, x, base_file));
    s << i + 1 << ',';
    for (double v : x) s << num(v) << ',';
    for (double v : p.fitness.objectives) s << num(v) << ',';
    for (double v : p.fitness.constraints) s << num(v) << ',';
    s << dpath << '\n';
    jf.push_back(front_point_json(f, i, p, x, dpath));
  }
  write_text(st.out_dir + "/pareto.csv", s.str());
  write_pareto_json(f, oc, jf);
}

void write_hypervolume_history(const FinishedStudy& f, std::ostream& out) {
  const OptimizationStudy& st = f.study;
  std::ostringstream s;
  s << "iteration,evaluations,front_size,hypervolume\n";
  for (const auto& h : f.session.history())
    s << h.iteration << ',' << h.evaluations << ',' << h.front_size << ',' << num(h.hypervolume) << '\n';
  write_text(st.out_dir + "/hypervolume.csv", s.str());
  egm::img::Series hv{"hypervolume", {}, {}};
  for (const auto& h : f.session.history()) {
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

// The first two objectives (or the objective against the order of evaluation).
void write_front_picture(const FinishedStudy& f, std::ostream& out) {
  const std::vector<std::string>& onames = f.objective_names;
  std::string err;
  egm::img::PlotOptions po;
  po.title = f.study.name + ": Pareto front";
  std::vector<egm::img::Series> ser;
  egm::img::Series pts{"evaluated (feasible)", {}, {}, {170, 170, 170}, true, false};
  egm::img::Series bad{"infeasible", {}, {}, {240, 170, 120}, true, false};
  egm::img::Series fr{"Pareto front", {}, {}, {31, 119, 180}, true, true};
  egm::img::Series nom{"nominal design", {}, {}, {214, 39, 40}, true, false};
  const bool two = onames.size() >= 2;
  po.xlabel = two ? onames[0] : "design evaluated";
  po.ylabel = two ? onames[1] : onames[0];
  for (const auto& p : f.session.all()) {
    if (!p.fitness.ok) continue;
    add_point(p.fitness.feasible() ? pts : bad, two, p.fitness, static_cast<double>(p.order));
  }
  for (const auto& p : f.session.archive().front()) add_point(fr, two, p.fitness, static_cast<double>(p.order));
  if (f.nominal.ok) add_point(nom, two, f.nominal, 0.0);
  for (auto* se : {&pts, &bad, &fr, &nom})
    if (!se->x.empty()) ser.push_back(*se);
  if (!ser.empty() && !egm::img::write_line_plot(f.study.out_dir + "/front.png", ser, po, &err))
    out << "warning: " << err << '\n';
}

void write_run_json(const FinishedStudy& f, const StudyOutcome& oc) {
  const OptimizationStudy& st = f.study;
  json j;
  j["study"] = st.path;
  j["design"] = st.design_path;
  j["model"] = st.model.key();
  j["algorithm"] = st.algorithm.name;
  j["seed"] = st.algorithm.seed;
  j["budget"] = f.budget;
  j["designs_evaluated"] = oc.evaluations;
  j["evaluations_run"] = oc.runs;
  j["evaluations_reused_from_log"] = oc.reused;
  j["designs_failed"] = oc.failed;
  j["wall_time_s"] = oc.wall_time_s;
  j["evaluation_time_summed_s"] = oc.busy_time_s;
  j["evaluations_per_minute"] = oc.wall_time_s > 0 ? 60.0 * static_cast<double>(oc.runs) / oc.wall_time_s : 0.0;
  write_text(st.out_dir + "/run.json", j.dump(2) + "\n");
}

void print_study_report(const FinishedStudy& f, const StudyOutcome& oc, std::ostream& out) {
  const std::vector<std::string>& onames = f.objective_names;
  out << "designs evaluated  " << oc.evaluations << " (" << oc.runs << " evaluations run now, " << oc.reused
      << " reused from the log, " << oc.failed << " designs failed)\n";
  out << "wall time          " << num(oc.wall_time_s) << " s";
  if (oc.runs > 0) out << " (" << num(60.0 * static_cast<double>(oc.runs) / oc.wall_time_s) << " evaluations per minute)";
  out << "\nPareto front       " << f.session.archive().front().size() << " points, hypervolume " << num(oc.hypervolume) << '\n';
  std::ostringstream tab;
  tab << std::left;
  for (const auto& v : f.study.variables) tab << std::setw(18) << v.name;
  for (const auto& n : onames) tab << std::setw(26) << n;
  out << "  " << tab.str() << '\n';
  auto row = [&](const std::vector<double>& x, const Fitness& fit, const std::string& tag) {
    std::ostringstream r;
    r << std::left;
    for (double v : x) r << std::setw(18) << num(v);
    for (std::size_t k = 0; k < onames.size(); ++k) r << std::setw(26) << (fit.ok ? num(fit.objectives[k]) : "-");
    out << "  " << r.str() << tag << '\n';
  };
  const Fitness& f0 = f.nominal;
  row(f.space.to_physical(f.nominal_u), f0, f0.ok ? std::string("(nominal)") : "(nominal: " + f0.message + ")");
  for (const auto& p : f.session.archive().front()) row(f.space.to_physical(p.u), p.fitness, "");
  out << "wrote              " << f.study.out_dir << "/{pareto.csv,pareto.json,pareto_designs/,evaluations.csv,"
      << "evaluations.jsonl,hypervolume.csv,front.png,hypervolume.png,run.json}\n";
}

}  // namespace egmopt
