#pragma once
// What an optimization algorithm sees: a Problem maps normalised design
// vectors u in [0, 1]^n to objectives (minimised) and constraints (feasible
// when g <= 0), batch-wise so that the evaluations run in parallel. The
// wrapper checks sizes in and out (as pagmo's problem interface).
//
// StudyProblem is the real one: each u is a design (DesignSpace) evaluated at
// every operating condition of the study through an Evaluator (parallel, cached
// by design vector, every evaluation logged); metrics of the conditions are
// combined into objectives and constraints as the study says.
#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "egm/design.hpp"
#include "egm/names.hpp"
#include "egmopt/design_space.hpp"

namespace egmopt {

struct Fitness {
  bool ok = false;                  // every condition evaluated successfully
  std::string message;              // why not, if !ok
  std::vector<double> objectives;   // minimised
  std::vector<double> constraints;  // g_j <= 0 is feasible
  bool not_evaluated = false;       // skipped by the Session: the budget was exhausted
  bool feasible() const;            // ok and every g_j <= 0
  double violation() const;         // sum of max(g_j, 0); +inf if !ok
};

class Problem {
 public:
  virtual ~Problem() = default;
  virtual std::size_t dimension() const = 0;
  virtual std::size_t objective_count() const = 0;
  virtual std::size_t constraint_count() const = 0;
  virtual std::vector<std::string> objective_names() const = 0;
  // Normalised starting point (the nominal design), in [0, 1]^n.
  virtual std::vector<double> start() const = 0;
  // Evaluate a batch. Checks that every u has dimension() entries in [0, 1]
  // and that every returned Fitness has the declared sizes (a failed one may
  // be empty); std::invalid_argument naming both sizes otherwise.
  std::vector<Fitness> fitness(const std::vector<std::vector<double>>& u);

 protected:
  virtual std::vector<Fitness> fitness_impl(const std::vector<std::vector<double>>& u) = 0;
};

// ---------------------------------------------------------------- evaluator
// One evaluation: one design vector at one operating condition.
struct EvalRecord {
  bool ok = false;
  std::string status;               // "converged", "not_periodic", "failed", "invalid_design"
  std::string message;
  std::map<std::string, double> metrics;  // see metric_names()
  double wall_time_s = 0;
  bool from_cache = false;          // served from memory or from the log of an earlier run
};

// Metric names a study's objectives and constraints may use (the Metrics of
// egm::evaluate, docs/model.md §13, in the units their names say).
const std::vector<std::string>& metric_names();
// Metrics renamed for their units (old -> new): a study file or an
// evaluation log may still name the old one.
const std::map<std::string, std::string>& renamed_metrics();

// x (physical units) at condition c -> record. Must be thread-safe.
using EvalFunction = std::function<EvalRecord(const std::vector<double>& x, std::size_t condition)>;

// Runs evaluations in parallel (TBB, designs x conditions), never runs the
// same (x, condition) twice: results are cached by key, and every finished
// evaluation (failed ones with their reason) is appended to a JSON-lines log
// as one flushed line the moment it ends, so a kill loses at most the
// evaluations in flight. Constructed on an existing log it loads it (a line
// cut by a kill is skipped): a resumed study is served from it.
class Evaluator {
 public:
  // model_key: a string naming everything besides x and the condition that
  // changes a result (model options, design file contents); records logged
  // with another model_key are not reused. condition_keys: one per condition.
  Evaluator(EvalFunction f, std::vector<std::string> condition_keys, std::string model_key,
            std::string log_path, int threads = 0);
  ~Evaluator();

  // records[i][c] for designs xs[i] (physical) at every condition c.
  std::vector<std::vector<EvalRecord>> evaluate(const std::vector<std::vector<double>>& xs);

  std::size_t condition_count() const { return condition_keys_.size(); }
  std::size_t runs() const { return runs_; }              // evaluations actually run by this process
  std::size_t reused() const { return reused_; }          // served from the log of an earlier run
  std::size_t loaded() const { return loaded_; }          // records read from the log at start
  double busy_time_s() const { return busy_time_s_; }   // summed wall time of the runs
  // Called (under a lock) after each evaluation finishes.
  std::function<void(std::size_t done, std::size_t total)> on_evaluation;
  static std::string key_of(const std::vector<double>& x);

 private:
  EvalFunction f_;
  std::vector<std::string> condition_keys_;
  std::string model_key_, log_path_;
  int threads_;
  std::mutex mu_;
  std::map<std::string, EvalRecord> cache_;   // key -> record
  std::map<std::string, bool> from_log_;      // keys loaded from the log not yet served
  std::unique_ptr<std::ofstream> log_;
  std::size_t runs_ = 0, reused_ = 0, loaded_ = 0;
  double busy_time_s_ = 0;
  std::string full_key(const std::vector<double>& x, std::size_t c) const;
};

// ----------------------------------------------------------- study problem
// How a metric over the conditions becomes one number.
struct Aggregate {
  enum class Kind { Sum, Mean, Max, Min, Condition } kind = Kind::Sum;
  // The kinds a study names by a word (Condition: by the condition's name,
  // so these words are no condition's name).
  static constexpr std::array<egm::Named<Kind>, 4> kKinds{
      {{"sum", Kind::Sum}, {"mean", Kind::Mean}, {"max", Kind::Max}, {"min", Kind::Min}}};
  std::size_t condition = 0;        // for Kind::Condition
  std::string text;                 // as written in the study ("sum", or the condition's name)
};

struct ObjectiveSpec {
  std::string metric;               // one of metric_names()
  Aggregate aggregate;
  std::string label() const;        // "total_power_w[sum]"
};

struct ConstraintSpec {
  std::string metric;
  Aggregate aggregate;
  bool has_min = false, has_max = false;
  double min = 0, max = 0;          // metric >= min and/or metric <= max
  // One or two g's: g = (min - v) / scale <= 0 and g = (v - max) / scale <= 0,
  // scale = max(|bound|, 1e-12).
  std::size_t count() const { return (has_min ? 1 : 0) + (has_max ? 1 : 0); }
  std::string label() const;
};

class StudyProblem : public Problem {
 public:
  StudyProblem(DesignSpace space, std::vector<ObjectiveSpec> objectives,
               std::vector<ConstraintSpec> constraints, std::shared_ptr<Evaluator> evaluator);
  std::size_t dimension() const override { return space_.dimension(); }
  std::size_t objective_count() const override { return objectives_.size(); }
  std::size_t constraint_count() const override;
  std::vector<std::string> objective_names() const override;
  std::vector<std::string> constraint_names() const;
  std::vector<double> start() const override;
  const DesignSpace& space() const { return space_; }
  Evaluator& evaluator() { return *evaluator_; }
  // Combine one design's per-condition records into its fitness.
  Fitness combine(const std::vector<EvalRecord>& per_condition) const;

 protected:
  std::vector<Fitness> fitness_impl(const std::vector<std::vector<double>>& u) override;

 private:
  DesignSpace space_;
  std::vector<ObjectiveSpec> objectives_;
  std::vector<ConstraintSpec> constraints_;
  std::shared_ptr<Evaluator> evaluator_;
};

}  // namespace egmopt
