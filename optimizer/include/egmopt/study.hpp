#pragma once
// `egmopt optimize STUDY`: an optimization study read from a TOML study file
// (format in studies/README.md): the base design, the design variables with
// bounds, the operating conditions, objectives and constraints, the algorithm
// and its settings, the model settings, the output folder. Validated like a
// design file: every error names the file, the key and what was expected.
#include <cstddef>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "egm/design.hpp"
#include "egmopt/algorithm.hpp"
#include "egmopt/design_space.hpp"
#include "egmopt/problem.hpp"

namespace egmopt {

// Model settings of every evaluation of a study (a subset of egm::ModelOptions).
struct StudyModel {
  bool mixed = true;                  // "mixed" (flow factors + contact) or "full_film"
  std::string cavitation = "jfo";     // jfo | swift-stieber | none
  int refine = 0;
  int steps_per_period = 16;
  int max_periods = 10;
  bool accept_not_periodic = false;   // use metrics of an evaluation that did not reach the periodic state
  bool thermal = false;               // thermal coupling (docs/model.md §10)
  std::string key() const;            // everything that changes a result, for the evaluation cache
};

struct NamedCondition {
  std::string name;
  egm::OperatingCondition op;
  std::string spec;                   // canonical text, part of the cache key
};

struct OptimizationStudy {
  std::string path, name, design_path, out_dir;
  std::vector<NamedCondition> conditions;
  std::vector<Variable> variables;
  std::vector<ObjectiveSpec> objectives;
  std::vector<ConstraintSpec> constraints;
  AlgorithmSettings algorithm;
  std::size_t max_evaluations = 50;   // distinct designs
  std::vector<double> hypervolume_reference;  // empty: 1.1 x the nominal design's objectives
  StudyModel model;
  std::vector<std::string> notices;   // one line each, printed when the study starts (a metric's old name)
};

// Throws egm::InputError ("file:line: key: expected ...") on any bad input.
OptimizationStudy read_optimization_study(const std::string& path);
// The same from the file's text (path: for messages and relative paths).
OptimizationStudy read_optimization_study_text(const std::string& text, const std::string& path);

struct OptimizeArgs {
  std::string study;
  bool resume = false;    // continue a stopped study from its evaluation log
  bool restart = false;   // start over (the old log is kept, renamed)
  bool quiet = false;
  int threads = 0;        // 0 = all cores
  int max_evaluations = 0;  // > 0 overrides the study's budget
};

// Runs the study and writes its outputs; 0 on success (a front was found),
// 1 if no feasible design was found. InputError on bad input.
int run_optimize(const OptimizeArgs& a, std::ostream& out);

// What run_optimize produced (for tests and benchmarks).
struct StudyOutcome {
  std::vector<ArchivePoint> front;    // normalised u
  std::vector<std::vector<double>> front_x;  // physical design vectors
  std::size_t evaluations = 0;        // distinct designs
  std::size_t runs = 0;               // evaluations run by this process (designs x conditions)
  std::size_t reused = 0;             // served from an earlier run's log
  std::size_t failed = 0;             // designs with a failed condition
  double hypervolume = 0, wall_time_s = 0, busy_time_s = 0;
};
StudyOutcome run_optimization(const OptimizationStudy& st, const OptimizeArgs& a, std::ostream& out);

}  // namespace egmopt
