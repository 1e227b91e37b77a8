#pragma once
// `egmopt sweep STUDY`: grids and sequences of operating conditions or gaps
// run on a design. A study file names the design it starts from (never copies
// it). Finished points are logged as they complete (results.jsonl in the
// output folder), failed ones with their reason; a stopped sweep resumes from
// the log without redoing finished work.
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "egm/design.hpp"

namespace egmopt {

// A study file (studies/*.toml), validated, SI units.
struct SweepStudy {
  std::string kind;  // "load_support" | "operating_points"
  std::string name, design_path, out_dir;  // design_path relative to the study file's folder
  // kind "operating_points": full evaluations over pressures x speeds x models
  std::vector<double> pressures_bar, speeds_rpm;
  std::vector<std::string> models;  // "mixed", "full_film"
  std::string cavitation = "jfo";
  egm::OperatingCondition op;
  // kind "load_support": `points` log-spaced uniform gaps x roughnesses at one shaft angle
  double gap_min_m = 0, gap_max_m = 0, angle_rad = 0;
  int points = 0;
  std::vector<double> rq_m;
};

// Reads and checks a study file (not the design it names); throws
// egm::InputError with the one-line "file:line: key: expected ..." message.
SweepStudy read_sweep_study(const std::string& path);
// The same from the file's text; path names it in messages and anchors the
// relative design and output paths. read_sweep_study reads the file (at most
// 16 MiB) and calls this.
SweepStudy read_sweep_study_text(std::string_view toml_text, const std::string& path);

struct SweepArgs {
  std::string study;
  bool quiet = false;
  int threads = 0;  // 0 = all cores
};

// Returns 0 if every point succeeded, 1 if some failed (recorded), throws
// egm::InputError on a bad study file.
int run_sweep(const SweepArgs& a, std::ostream& out);

}  // namespace egmopt
