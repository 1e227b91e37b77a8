#pragma once
// Optimization algorithms behind one interface. Every algorithm talks to the
// problem through a Session, which enforces the evaluation budget (distinct
// design vectors), offers every evaluated point to the Pareto archive and
// records the hypervolume history. Algorithms are deterministic given their
// seed and the problem's values, so the front does not depend on the thread
// count, and a resumed study (served from the log) retraces the same path.
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "egmopt/algorithm_settings.hpp"
#include "egmopt/pareto.hpp"
#include "egmopt/problem.hpp"

namespace egmopt {

struct Progress {
  int iteration = 0;
  std::size_t evaluations = 0;      // distinct design vectors so far
  std::size_t budget = 0;
  std::size_t front_size = 0;
  double hypervolume = 0;
};

struct HistoryEntry {
  int iteration = 0;
  std::size_t evaluations = 0, front_size = 0;
  double hypervolume = 0;
};

class Session {
 public:
  // ref: hypervolume reference point; if empty it is set from the first
  // feasible point evaluated (1.1 x its objectives, or +1 where 0).
  Session(Problem& p, std::size_t budget, std::vector<double> ref = {});
  Problem& problem() { return p_; }
  // Evaluates the batch. Points beyond the budget are not evaluated: their
  // Fitness has not_evaluated = true, ok = false, message "budget exhausted". Revisited points
  // are not counted again.
  std::vector<Fitness> evaluate(const std::vector<std::vector<double>>& u);
  Fitness evaluate(const std::vector<double>& u) { return evaluate(std::vector<std::vector<double>>{u})[0]; }
  std::size_t used() const { return seen_.size(); }
  std::size_t budget() const { return budget_; }
  std::size_t remaining() const { return budget_ > used() ? budget_ - used() : 0; }
  bool exhausted() const { return remaining() == 0; }
  // Ends an iteration: records the hypervolume history, reports progress.
  void end_iteration();
  const ParetoArchive& archive() const { return archive_; }
  const std::vector<HistoryEntry>& history() const { return history_; }
  const std::vector<double>& reference() const { return ref_; }
  // Every distinct point evaluated, in order.
  const std::vector<ArchivePoint>& all() const { return all_; }
  std::function<void(const Progress&)> on_progress;

 private:
  Problem& p_;
  std::size_t budget_;
  std::vector<double> ref_;
  std::map<std::vector<double>, Fitness> seen_;
  std::vector<ArchivePoint> all_;
  ParetoArchive archive_;
  std::vector<HistoryEntry> history_;
  int iteration_ = 0;
};

class Algorithm {
 public:
  virtual ~Algorithm() = default;
  virtual std::string name() const = 0;
  virtual void run(Session& s) = 0;
};

// The algorithm s.name names, with its settings (s.dms, s.nlopt or s.ipopt)
// and s.seed. Throws std::invalid_argument naming the setting if the name or
// the settings (IsValid) are invalid.
std::unique_ptr<Algorithm> make_algorithm(const AlgorithmSettings& s);

std::unique_ptr<Algorithm> make_dms(const AlgorithmSettings& s);
std::unique_ptr<Algorithm> make_nlopt_scalarization(const AlgorithmSettings& s);
std::unique_ptr<Algorithm> make_ipopt_epsilon(const AlgorithmSettings& s);

}  // namespace egmopt
