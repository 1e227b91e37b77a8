// `egmopt optimize`: a study run. Its top, run_optimization, reads like the
// run: open (or resume) the evaluation log, build the problem and its
// evaluator, evaluate the nominal design, run the algorithm, write the
// outputs (study_outputs.cpp), report.
#include "egmopt/study.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "egm/design_io.hpp"
#include "egm/input_error.hpp"
#include "study_evaluation.hpp"
#include "study_outputs.hpp"

namespace egmopt {

namespace fs = std::filesystem;

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The progress bar on stderr (only when it is a terminal): the algorithm's
// last iteration and the evaluations of the batch in flight.
class StudyBar {
 public:
  StudyBar(bool on, std::size_t budget) : on_(on && isatty(fileno(stderr))) { last_.budget = budget; }
  void iteration(const Progress& p) {
    last_ = p;
    show(p, 0, 0);
  }
  void evaluation(std::size_t done, std::size_t total) { show(last_, done, total); }
  void clear() {
    if (on_) std::fprintf(stderr, "\r%110s\r", "");
  }

 private:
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
  bool on_;
  Progress last_;
};

DesignSpace study_design_space(const OptimizationStudy& st) {
  const egm::Design base = egm::load_design(st.design_path);
  try {
    return DesignSpace(base, st.variables);
  } catch (const std::invalid_argument& e) {
    throw egm::InputError(st.path + ": variables: " + e.what());
  }
}

// The output folder and its evaluation log (evaluations.jsonl): an earlier
// run's log is resumed (--resume) or kept aside, renamed (--restart); without
// either it is an error. Returns the log's path.
std::string open_evaluation_log(const OptimizationStudy& st, const OptimizeArgs& a, std::ostream& out) {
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
  return log_path;
}

// The evaluator of the study's designs at its conditions, on the log
// (space: alive as long as the evaluator).
std::shared_ptr<Evaluator> study_evaluator(const OptimizationStudy& st, const DesignSpace& space, const std::string& log_path,
                                           int threads) {
  const egm::ModelOptions mo = model_options(st.model);
  std::vector<std::string> ckeys;
  for (const auto& c : st.conditions) ckeys.push_back(c.spec);
  // The cache key: model settings + the base design file's text.
  const std::string model_key = st.model.key() + "|design=" + read_text(st.design_path);
  const bool accept_np = st.model.accept_not_periodic;
  auto f = [&space, &st, mo, accept_np](const std::vector<double>& x, std::size_t c) {
    return evaluate_study_point(space, st, mo, accept_np, x, c);
  };
  return std::make_shared<Evaluator>(f, ckeys, model_key, log_path, threads);
}

std::unique_ptr<Algorithm> study_algorithm(const OptimizationStudy& st) {
  try {
    return make_algorithm(st.algorithm);
  } catch (const std::invalid_argument& e) {
    throw egm::InputError(st.path + ": algorithm: " + e.what());
  }
}

// Every output file, then the printed report (the wall time up to the last picture).
StudyOutcome write_outputs(const FinishedStudy& f, std::chrono::steady_clock::time_point t0, std::ostream& out) {
  StudyOutcome oc = outcome_of(f);
  write_evaluations_csv(f);
  write_front(f, oc);
  write_hypervolume_history(f, out);
  write_front_picture(f, out);
  oc.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_run_json(f, oc);
  print_study_report(f, oc, out);
  return oc;
}

}  // namespace

StudyOutcome run_optimization(const OptimizationStudy& st, const OptimizeArgs& a, std::ostream& out) {
  const auto t0 = std::chrono::steady_clock::now();
  const DesignSpace space = study_design_space(st);
  const std::string log_path = open_evaluation_log(st, a, out);
  const std::shared_ptr<Evaluator> evaluator = study_evaluator(st, space, log_path, a.threads);
  if (evaluator->loaded() > 0) out << "resume: " << evaluator->loaded() << " evaluations read from " << log_path << '\n';
  StudyProblem problem(space, st.objectives, st.constraints, evaluator);
  const std::size_t budget = a.max_evaluations > 0 ? static_cast<std::size_t>(a.max_evaluations) : st.max_evaluations;
  Session session(problem, budget, st.hypervolume_reference);
  const std::unique_ptr<Algorithm> alg = study_algorithm(st);
  StudyBar bar(!a.quiet, budget);
  session.on_progress = [&bar](const Progress& p) { bar.iteration(p); };
  evaluator->on_evaluation = [&bar](std::size_t done, std::size_t total) { bar.evaluation(done, total); };

  for (const std::string& n : st.notices) out << "notice: " << n << '\n';
  out << st.name << ": " << alg->name() << " on " << space.dimension() << " variables, " << st.conditions.size()
      << " operating condition(s), " << st.objectives.size() << " objective(s), budget " << budget << " designs\n";
  // The nominal design first: it anchors the hypervolume reference and the plot.
  const std::vector<double> u0 = problem.start();
  const Fitness f0 = session.evaluate(u0);
  alg->run(session);
  bar.clear();

  const FinishedStudy finished{st,     space, session, *evaluator, alg->name(), budget, problem.objective_names(),
                               problem.constraint_names(), u0, f0};
  return write_outputs(finished, t0, out);
}

int run_optimize(const OptimizeArgs& a, std::ostream& out) {
  if (a.resume && a.restart) throw egm::InputError("optimize: --resume and --restart exclude each other");
  if (a.threads < 0) throw egm::InputError("optimize: --threads: expected >= 0");
  const OptimizationStudy st = read_optimization_study(a.study);
  const StudyOutcome oc = run_optimization(st, a, out);
  return oc.front.empty() ? 1 : 0;
}

}  // namespace egmopt
