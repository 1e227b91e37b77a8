// Fuzz target: study files (egmopt::read_sweep_study_text, the text behind
// egmopt::read_sweep_study; the design the study names is not read).
#include <cmath>

#include "egmopt/sweep.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/nonexistent/egm-fuzz/study.toml";
  try {
    const egmopt::SweepStudy s = egmopt::read_sweep_study_text(egm_fuzz::text_of(data, size), path);
    if (s.kind == "load_support") {
      // The gaps run_sweep will evaluate: log-spaced, finite, positive.
      egm_fuzz::check(s.points >= 2 && !s.rq_m.empty(), "load_support study without points");
      for (int k = 0; k < s.points; ++k) {
        const double h = s.gap_min_m * std::pow(s.gap_max_m / s.gap_min_m, k / double(s.points - 1));
        egm_fuzz::check(std::isfinite(h) && h > 0, "gap not finite and positive");
      }
    } else if (s.kind == "sequence") {
      // The conditions run_sweep will march: finite, positive speeds, pressures and start gaps.
      egm_fuzz::check(!s.legs.empty(), "sequence study without legs");
      for (const auto& leg : s.legs) {
        egm_fuzz::check(!leg.outlet_pressures_pa.empty(), "sequence leg without pressures");
        egm_fuzz::check(std::isfinite(leg.speed_rad_per_s) && leg.speed_rad_per_s > 0, "leg speed not positive");
        egm_fuzz::check(std::isfinite(leg.initial_gap_m) && leg.initial_gap_m > 0, "leg start gap not positive");
        for (double p : leg.outlet_pressures_pa) egm_fuzz::check(std::isfinite(p) && p > 0, "leg pressure not positive");
      }
    } else {
      egm_fuzz::check(s.kind == "operating_points", "unknown study kind accepted");
      egm_fuzz::check(!s.pressures_bar.empty() && !s.speeds_rpm.empty(), "operating_points study without points");
    }
  } catch (const egm::InputError& e) {
    egm_fuzz::check_message(e, path);
  }
  return 0;
}
