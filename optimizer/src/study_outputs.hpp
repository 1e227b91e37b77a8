#pragma once
// The outputs of a finished optimization study, in its output folder: every
// design evaluated (evaluations.csv), the Pareto front (pareto.csv,
// pareto.json, one design file per point in pareto_designs/), the
// hypervolume history (hypervolume.csv, hypervolume.png), the front's picture
// (front.png), the run's record (run.json); and the printed report.
#include <cstddef>
#include <ostream>
#include <string>
#include <vector>

#include "egmopt/algorithm.hpp"
#include "egmopt/study.hpp"

namespace egmopt {

// What the outputs read of a finished study.
struct FinishedStudy {
  const OptimizationStudy& study;
  const DesignSpace& space;
  const Session& session;         // every design evaluated, the front, the hypervolume history
  Evaluator& evaluator;           // the front's records per condition (from its cache)
  std::string algorithm;          // the algorithm's name()
  std::size_t budget = 0;         // distinct designs
  std::vector<std::string> objective_names, constraint_names;
  std::vector<double> nominal_u;  // the nominal design (normalised) and its fitness
  Fitness nominal;
};

// The counts, the front and its hypervolume (wall_time_s left 0).
StudyOutcome outcome_of(const FinishedStudy& f);

void write_evaluations_csv(const FinishedStudy& f);
void write_front(const FinishedStudy& f, const StudyOutcome& oc);
// The pictures: a warning on `out` if one cannot be written.
void write_hypervolume_history(const FinishedStudy& f, std::ostream& out);
void write_front_picture(const FinishedStudy& f, std::ostream& out);
void write_run_json(const FinishedStudy& f, const StudyOutcome& oc);
// The counts, the wall time and the table of the nominal design and the front.
void print_study_report(const FinishedStudy& f, const StudyOutcome& oc, std::ostream& out);

}  // namespace egmopt
