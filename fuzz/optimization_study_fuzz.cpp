// Fuzz target: optimization study files (egmopt::read_optimization_study_text,
// the text behind `egmopt optimize STUDY`). The study "lives" in studies/ of
// the source tree, so a relative design path such as ../designs/case3.toml
// resolves to a real design and the variables are checked against it.
#include <cmath>

#include "egmopt/study.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = std::string(EGM_SOURCE_DIR) + "/studies/fuzzed_study.toml";
  try {
    const egmopt::OptimizationStudy s = egmopt::read_optimization_study_text(std::string(egm_fuzz::text_of(data, size)), path);
    // What run_optimization relies on.
    egm_fuzz::check(!s.conditions.empty() && !s.variables.empty() && !s.objectives.empty(), "study without conditions, variables or objectives");
    egm_fuzz::check(s.max_evaluations >= 1, "empty budget");
    for (const auto& v : s.variables) egm_fuzz::check(std::isfinite(v.lower) && std::isfinite(v.upper) && v.lower < v.upper, "bad bounds");
    for (const auto& c : s.conditions)
      egm_fuzz::check(c.op.speed_rad_per_s > 0 && c.op.outlet_pressure_pa >= c.op.inlet_pressure_pa, "bad operating condition");
    egm_fuzz::check(s.hypervolume_reference.empty() || s.hypervolume_reference.size() == s.objectives.size(), "reference size");
    egm_fuzz::check(s.algorithm.dms.min_step < s.algorithm.dms.initial_step, "steps");
  } catch (const egm::InputError& e) {
    egm_fuzz::check_message(e, path);
  }
  return 0;
}
