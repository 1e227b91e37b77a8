// The `egmopt optimize` command end to end with the real solver: outputs,
// a front point's design file through `egmopt evaluate`, refusing to
// overwrite, --resume, and a study killed at an arbitrary moment.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "egm/design_io.hpp"
#include "test_support.hpp"
#include "egmopt/problem.hpp"

namespace fs = std::filesystem;

namespace {
using egm_test::fresh_dir;
using egm_test::kSrc;
}  // namespace

// ------------------------------------------------------------ CLI end to end
namespace {
int sh(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}
// Case 1B at one condition, the balance area as the one variable, a coarse
// march (8 steps per pitch, at most 6 period-map iterations) so that a design
// costs about a second.
std::string small_study(const fs::path& dir, const std::string& out) {
  const std::string body = "[study]\nname = \"small\"\ndesign = \"" + kSrc + "/designs/case1b.toml\"\noutput = \"" + out +
                           "\"\nseed = 3\n"
                           "[[operating_conditions]]\nname = \"p100\"\npressure_bar = 100.0\nspeed_rpm = 1000.0\n"
                           "[[variables]]\nname = \"hp_area_ratio\"\nlower = 0.99\nupper = 1.05\n"
                           "[[objectives]]\nmetric = \"total_power_w\"\n[[objectives]]\nmetric = \"gni\"\naggregate = \"mean\"\n"
                           "[algorithm]\nname = \"dms\"\nmax_evaluations = 3\n"
                           "[model]\nsteps_per_period = 8\nmax_periods = 6\n";
  const fs::path p = dir / ("study_" + out + ".toml");
  std::ofstream(p) << body;
  return p.string();
}
std::size_t log_lines(const fs::path& p, std::set<std::string>* keys = nullptr) {
  std::ifstream in(p);
  std::size_t n = 0;
  for (std::string line; std::getline(in, line);) {
    try {
      const auto j = nlohmann::json::parse(line);
      if (keys) keys->insert(j.at("key").get<std::string>());
      ++n;
    } catch (const std::exception&) {
    }
  }
  return n;
}
}  // namespace

TEST(OptimizeCli, RunsExportsResumesAndRefusesToOverwrite) {
  const fs::path dir = fresh_dir("optimize_cli");
  const std::string study = small_study(dir, "out");
  const std::string bin = std::string(EGM_BINARY_DIR) + "/egmopt";
  ASSERT_EQ(sh(bin + " optimize " + study + " --quiet > " + (dir / "run1.txt").string() + " 2>&1"), 0);
  const fs::path out = dir / "out";
  for (const char* f : {"pareto.csv", "pareto.json", "front.png", "hypervolume.png", "hypervolume.csv", "evaluations.csv",
                        "run.json", "pareto_designs/point_001.toml"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_EQ(log_lines(out / "evaluations.jsonl"), 3u);  // 3 designs x 1 condition
  const auto pj = read_json(out / "pareto.json");
  ASSERT_GE(pj.at("front").size(), 1u);
  // Every metric a study may name is one the evaluation reports.
  for (const std::string& m : egmopt::metric_names())
    EXPECT_TRUE(pj["front"][0]["conditions"]["p100"].contains(m)) << m;
  // A front point's design file is a design egmopt evaluates, and with the
  // study's model settings it gives the front's numbers.
  const std::string point = pj["front"][0]["design_file"];
  ASSERT_NO_THROW(egm::load_design(point));
  ASSERT_EQ(sh(bin + " evaluate " + point + " --op pressure_bar=100,speed_rpm=1000 --steps-per-period 8 --max-periods 6 "
               "--isothermal --quiet --out " + (dir / "eval").string() + " > /dev/null 2>&1"), 0);
  const auto sj = read_json(dir / "eval" / "summary.json");
  const double p_front = pj["front"][0]["objectives"]["total_power_w[sum]"];
  const double p_eval = sj.at("interface").at("total_power_w");
  constexpr double kSame = 1e-9;  // relative: the same model on the same design
  EXPECT_NEAR(p_eval, p_front, kSame * p_front);
  // A second run does not silently overwrite the first ...
  EXPECT_EQ(sh(bin + " optimize " + study + " --quiet > " + (dir / "run2.txt").string() + " 2>&1"), 2);
  // ... and --resume re-runs nothing that is finished.
  ASSERT_EQ(sh(bin + " optimize " + study + " --resume --quiet > /dev/null 2>&1"), 0);
  const auto rj = read_json(out / "run.json");
  EXPECT_EQ(rj.at("evaluations_run").get<int>(), 0);
  EXPECT_EQ(rj.at("evaluations_reused_from_log").get<int>(), 3);
  EXPECT_EQ(log_lines(out / "evaluations.jsonl"), 3u);
}

TEST(OptimizeCli, KilledStudyResumesToTheUninterruptedFront) {
  const fs::path dir = fresh_dir("optimize_kill");
  const std::string bin = std::string(EGM_BINARY_DIR) + "/egmopt";
  const std::string whole = small_study(dir, "whole"), cut = small_study(dir, "cut");
  ASSERT_EQ(sh(bin + " optimize " + whole + " --quiet --max-evaluations 5 > /dev/null 2>&1"), 0);
  // SIGKILL after 2.5 s: wherever the study is (inside an evaluation, writing the log).
  sh("timeout -s KILL 2.5 " + bin + " optimize " + cut + " --quiet --max-evaluations 5 > /dev/null 2>&1");
  const std::size_t before = log_lines(dir / "cut" / "evaluations.jsonl");
  ASSERT_EQ(sh(bin + " optimize " + cut + " --resume --quiet --max-evaluations 5 > /dev/null 2>&1"), 0);
  std::set<std::string> keys;
  const std::size_t after = log_lines(dir / "cut" / "evaluations.jsonl", &keys);
  EXPECT_EQ(after, keys.size()) << "an evaluation was run twice";
  EXPECT_EQ(after, 5u);
  const auto rj = read_json(dir / "cut" / "run.json");
  EXPECT_EQ(rj.at("evaluations_reused_from_log").get<std::size_t>(), before);
  const auto a = read_json(dir / "whole" / "pareto.json"), b = read_json(dir / "cut" / "pareto.json");
  EXPECT_EQ(a.at("front").size(), b.at("front").size());
  for (std::size_t i = 0; i < a["front"].size() && i < b["front"].size(); ++i)
    EXPECT_EQ(a["front"][i]["objectives"], b["front"][i]["objectives"]);
}
