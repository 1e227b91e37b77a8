#pragma once
// The sweeps' runner: independent points run in parallel, each result logged
// the moment it is done, so that a stopped sweep resumes without redoing
// finished work.
#include <cstddef>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "egmopt/sweep.hpp"

namespace egmopt {

// Runs the points whose keys are not yet in out_dir/results.jsonl, in
// parallel, appending each result (with its "key") to the log as soon as it is
// done; a line cut short by an interruption is ignored and its point redone.
// A point whose work throws is logged as failed with the exception's message.
// Returns every logged result by key. name: the study's, for the report;
// label(i): point i on the progress line.
std::map<std::string, nlohmann::json> run_logged_points(const std::string& out_dir, const std::string& name,
                                                        const std::vector<std::string>& keys,
                                                        const std::function<nlohmann::json(std::size_t)>& work,
                                                        const std::function<std::string(std::size_t)>& label,
                                                        const SweepArgs& a, std::ostream& out);

}  // namespace egmopt
