// A study killed at an arbitrary moment resumes without losing or repeating
// anything, on the coarsest real model (4 steps per pitch, 2 periods, not
// necessarily periodic: accepted), so that the kill, the log and the resume
// also run under the sanitizers (optimize_cli_test's studies are left out
// there).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "test_support.hpp"

namespace fs = std::filesystem;

namespace {
std::string coarse_study(const fs::path& dir, const std::string& out) {
  const std::string body = "[study]\nname = \"coarse\"\ndesign = \"" + egm_test::kSrc + "/designs/case1b.toml\"\noutput = \"" +
                           out + "\"\nseed = 4\n"
                           "[[operating_conditions]]\nname = \"p100\"\npressure_bar = 100.0\nspeed_rpm = 1000.0\n"
                           "[[variables]]\nname = \"hp_area_ratio\"\nlower = 0.99\nupper = 1.05\n"
                           "[[objectives]]\nmetric = \"total_power_w\"\n[[objectives]]\nmetric = \"gni\"\n"
                           "[algorithm]\nname = \"dms\"\nmax_evaluations = 4\n"
                           "[model]\ncavitation = \"none\"\nsteps_per_period = 4\nmax_periods = 2\n"
                           "accept_not_periodic = true\n";
  const fs::path p = dir / ("study_" + out + ".toml");
  std::ofstream(p) << body;
  return p.string();
}
}  // namespace

TEST(StudyResume, KilledCoarseStudyResumesToTheUninterruptedFront) {
  const fs::path dir = egm_test::fresh_dir("study_resume");
  egm_test::expect_killed_study_resumes(dir, coarse_study(dir, "whole"), coarse_study(dir, "cut"), 4, 1);
}
