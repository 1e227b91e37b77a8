#pragma once
// One evaluation of an optimization study: a design vector at one of the
// study's operating conditions, run by egm::evaluate with the study's model
// settings; its metrics by the names of metric_names() (egmopt/problem.hpp).
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "egm/evaluate.hpp"
#include "egmopt/study.hpp"

namespace egmopt {

// The evaluation options of the study's [model] settings.
egm::ModelOptions model_options(const StudyModel& m);
// The metrics a study's objectives and constraints may use, by name.
std::map<std::string, double> metric_map(const egm::Metrics& m);
// The design x (physical units) at condition c: its metrics, status and
// message; ok if converged (or not periodic, with accept_not_periodic).
// Thread-safe (the Evaluator runs it in parallel).
EvalRecord evaluate_study_point(const DesignSpace& space, const OptimizationStudy& st, const egm::ModelOptions& mo,
                                bool accept_np, const std::vector<double>& x, std::size_t c);

}  // namespace egmopt
