// The `egmopt optimize` command end to end with the real solver: outputs,
// a front point's design file through `egmopt evaluate`, refusing to
// overwrite, --resume, and a study killed at an arbitrary moment.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <map>
#include <set>
#include <string>
#include <vector>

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
using egm_test::read_json;
using egm_test::sh;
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
using egm_test::log_lines;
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

// A study killed (SIGKILL) after its 2nd logged evaluation and before its
// last resumes without running anything twice, to the front of the same
// study run without interruption.
TEST(OptimizeCli, KilledStudyResumesToTheUninterruptedFront) {
  const fs::path dir = fresh_dir("optimize_kill");
  egm_test::expect_killed_study_resumes(dir, small_study(dir, "whole"), small_study(dir, "cut"), 5, 2);
}

namespace {
// Case 1B at two conditions, two objectives aggregated differently and a
// constraint with a lower bound, the balance area as the variable; a cheap
// model (no cavitation model, 8 steps, 6 periods).
std::string two_condition_study(const fs::path& dir, const std::string& out, const std::string& algorithm,
                                int budget, const std::string& design = kSrc + "/designs/case1b.toml") {
  const std::string body =
      "[study]\nname = \"two\"\ndesign = \"" + design + "\"\noutput = \"" + out + "\"\nseed = 5\n"
      "[[operating_conditions]]\nname = \"p60\"\npressure_bar = 60.0\nspeed_rpm = 1000.0\n"
      "[[operating_conditions]]\nname = \"p100\"\npressure_bar = 100.0\nspeed_rpm = 1500.0\n"
      "[[variables]]\nname = \"hp_area_ratio\"\nlower = 0.99\nupper = 1.05\n"
      "[[objectives]]\nmetric = \"total_power_w\"\naggregate = \"sum\"\n"
      "[[objectives]]\nmetric = \"gni\"\naggregate = \"p100\"\n"
      "[[constraints]]\nmetric = \"h_min_um\"\naggregate = \"min\"\nmin = 0.2\n"
      "[algorithm]\nname = \"" + algorithm + "\"\nmax_evaluations = " + std::to_string(budget) + "\n"
      "[model]\ncavitation = \"none\"\nsteps_per_period = 8\nmax_periods = 6\n";
  const fs::path p = dir / ("study_" + out + ".toml");
  std::ofstream(p) << body;
  return p.string();
}
// Every front point's objectives and constraint are the aggregates of its
// per-condition metrics in pareto.json; the constraint holds on the front.
void expect_front_aggregates(const nlohmann::json& pj) {
  ASSERT_GE(pj.at("front").size(), 1u);
  for (const auto& p : pj["front"]) {
    const auto& c = p.at("conditions");
    const double sum = c["p60"]["total_power_w"].get<double>() + c["p100"]["total_power_w"].get<double>();
    EXPECT_NEAR(p["objectives"]["total_power_w[sum]"].get<double>(), sum, 1e-12 * sum);
    EXPECT_EQ(p["objectives"]["gni[p100]"].get<double>(), c["p100"]["gni"].get<double>());
    const double hmin = std::min(c["p60"]["h_min_um"].get<double>(), c["p100"]["h_min_um"].get<double>());
    EXPECT_NEAR(p["constraints"]["violation(h_min_um[min]>=0.2)"].get<double>(), (0.2 - hmin) / 0.2, 1e-12);
    EXPECT_GE(hmin, 0.2);
  }
}
}  // namespace

// Each algorithm through a real study file with two conditions and a
// lower-bounded constraint: it runs within its budget and its front is
// what the aggregates of the per-condition metrics say.
TEST(OptimizeCli, EachAlgorithmRunsATwoConditionStudy) {
  const fs::path dir = fresh_dir("optimize_algorithms");
  const std::string bin = std::string(EGM_BINARY_DIR) + "/egmopt";
  for (const char* alg : {"dms", "nlopt", "ipopt"}) {
    const std::string study = two_condition_study(dir, alg, alg, 4);
    ASSERT_EQ(sh(bin + " optimize " + study + " --quiet > " + (dir / (std::string(alg) + ".txt")).string() + " 2>&1"), 0)
        << alg << ": " << egm_test::read_text((dir / (std::string(alg) + ".txt")).string());
    const auto pj = read_json(dir / alg / "pareto.json");
    EXPECT_LE(pj.at("evaluations").get<int>(), 4) << alg;
    EXPECT_EQ(log_lines(dir / alg / "evaluations.jsonl"), 2u * pj.at("evaluations").get<std::size_t>()) << alg;
    expect_front_aggregates(pj);
  }
}

// --restart keeps the earlier log (renamed) and runs the study again from
// nothing; --resume and --restart together are refused.
TEST(OptimizeCli, RestartKeepsTheOldLogAndStartsOver) {
  const fs::path dir = fresh_dir("optimize_restart");
  const std::string bin = std::string(EGM_BINARY_DIR) + "/egmopt";
  const std::string study = small_study(dir, "out");
  ASSERT_EQ(sh(bin + " optimize " + study + " --quiet > /dev/null 2>&1"), 0);
  ASSERT_EQ(sh(bin + " optimize " + study + " --restart --quiet > /dev/null 2>&1"), 0);
  const auto rj = read_json(dir / "out" / "run.json");
  EXPECT_EQ(rj.at("evaluations_run").get<int>(), 3);
  EXPECT_EQ(rj.at("evaluations_reused_from_log").get<int>(), 0);
  int old = 0;
  for (const auto& e : fs::directory_iterator(dir / "out"))
    if (e.path().filename().string().rfind("evaluations.jsonl.", 0) == 0 && e.path().extension() == ".old") {
      ++old;
      EXPECT_EQ(log_lines(e.path()), 3u);
    }
  EXPECT_EQ(old, 1);
  EXPECT_EQ(sh(bin + " optimize " + study + " --restart --resume --quiet > /dev/null 2>&1"), 2);
}

// The same study with 1 and 2 threads on the real solver: the same
// evaluations (the log's records, in any order) and the same front.
TEST(OptimizeCli, ThreadCountDoesNotChangeTheStudy) {
  const fs::path dir = fresh_dir("optimize_threads");
  const std::string bin = std::string(EGM_BINARY_DIR) + "/egmopt";
  std::map<std::string, std::string> logs[2];
  nlohmann::json fronts[2];
  for (int t = 0; t < 2; ++t) {
    const std::string out = "t" + std::to_string(t + 1);
    const std::string study = two_condition_study(dir, out, "dms", 5);
    ASSERT_EQ(sh(bin + " optimize " + study + " --threads " + std::to_string(t + 1) + " --quiet > /dev/null 2>&1"), 0);
    std::ifstream in(dir / out / "evaluations.jsonl");
    for (std::string line; std::getline(in, line);) {
      auto j = nlohmann::json::parse(line);
      const std::string key = j.at("key");
      j.erase("wall_time_s");  // (wall time: the one field that may differ)
      logs[t][key] = j.dump();
    }
    fronts[t] = read_json(dir / out / "pareto.json").at("front");
  }
  EXPECT_EQ(logs[0].size(), 10u);
  EXPECT_EQ(logs[0], logs[1]);
  ASSERT_EQ(fronts[0].size(), fronts[1].size());
  for (std::size_t i = 0; i < fronts[0].size(); ++i) EXPECT_EQ(fronts[0][i]["objectives"], fronts[1][i]["objectives"]);
}

// Resuming after an edit: a changed design file changes every result, so
// nothing is served from the log; a changed objective changes no
// evaluation, so everything is.
TEST(OptimizeCli, ResumeAfterAnEditReusesOnlyWhatStillHolds) {
  const fs::path dir = fresh_dir("optimize_edit");
  const std::string bin = std::string(EGM_BINARY_DIR) + "/egmopt";
  const fs::path design = dir / "design.toml";
  fs::copy_file(kSrc + "/designs/case1b.toml", design);
  const std::string study = two_condition_study(dir, "out", "dms", 3, design.string());
  ASSERT_EQ(sh(bin + " optimize " + study + " --quiet > /dev/null 2>&1"), 0);
  {  // the objective changes: the same evaluations answer it
    std::string text = egm_test::read_text(study);
    text.replace(text.find("metric = \"gni\""), 14, "metric = \"gni_max\"");
    std::ofstream(study) << text;
  }
  ASSERT_EQ(sh(bin + " optimize " + study + " --resume --quiet > /dev/null 2>&1"), 0);
  auto rj = read_json(dir / "out" / "run.json");
  EXPECT_EQ(rj.at("evaluations_run").get<int>(), 0);
  EXPECT_EQ(rj.at("evaluations_reused_from_log").get<int>(), 6);
  EXPECT_TRUE(read_json(dir / "out" / "pareto.json")["front"][0]["objectives"].contains("gni_max[p100]"));
  {  // the design changes (its LP area): every evaluation is run again
    std::string text = egm_test::read_text(design.string());
    text.replace(text.find("lp_area_mm2 = 300.0"), 19, "lp_area_mm2 = 310.0");
    std::ofstream(design) << text;
  }
  ASSERT_EQ(sh(bin + " optimize " + study + " --resume --quiet > /dev/null 2>&1"), 0);
  rj = read_json(dir / "out" / "run.json");
  EXPECT_EQ(rj.at("evaluations_run").get<int>(), 6);
  EXPECT_EQ(rj.at("evaluations_reused_from_log").get<int>(), 0);
}

// The asymmetric machine in a study: a front point's design file evaluates
// to the front's machine power (gap A + gap B).
TEST(OptimizeCli, AsymmetricMachineStudy) {
  const fs::path dir = fresh_dir("optimize_asymmetric");
  const std::string bin = std::string(EGM_BINARY_DIR) + "/egmopt";
  const std::string body =
      "[study]\nname = \"asym\"\ndesign = \"" + kSrc + "/designs/case2_asymmetric.toml\"\noutput = \"out\"\nseed = 2\n"
      "[[operating_conditions]]\nname = \"c\"\npressure_bar = 62.1\ninlet_bar = 10.35\nspeed_rpm = 7800.0\n"
      "[[variables]]\nname = \"hp_area_ratio\"\nlower = 0.99\nupper = 1.03\n"
      "[[objectives]]\nmetric = \"machine_total_power_w\"\n[[objectives]]\nmetric = \"gni\"\n"
      "[algorithm]\nname = \"dms\"\nmax_evaluations = 3\n"
      "[model]\ncavitation = \"none\"\nsteps_per_period = 8\nmax_periods = 6\n";
  std::ofstream(dir / "asym.toml") << body;
  ASSERT_EQ(sh(bin + " optimize " + (dir / "asym.toml").string() + " --quiet > /dev/null 2>&1"), 0);
  const auto pj = read_json(dir / "out" / "pareto.json");
  ASSERT_GE(pj.at("front").size(), 1u);
  const std::string point = pj["front"][0]["design_file"];
  ASSERT_EQ(sh(bin + " evaluate " + point + " --op pressure_bar=62.1,inlet_bar=10.35,speed_rpm=7800 --isothermal "
               "--cavitation none --steps-per-period 8 --max-periods 6 --quiet --out " + (dir / "eval").string() +
               " > /dev/null 2>&1"), 0);
  const auto sj = read_json(dir / "eval" / "summary.json");
  const double front = pj["front"][0]["objectives"]["machine_total_power_w[sum]"];
  const double a = sj["gap_a"]["total_power_w"], b = sj["gap_b"]["total_power_w"];
  EXPECT_NEAR(sj["machine"]["total_power_w"].get<double>(), front, 1e-9 * front);
  EXPECT_NEAR(a + b, front, 1e-9 * front);
}
