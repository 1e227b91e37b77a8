// The optimizer's layers: design space, Pareto archive and hypervolume, the
// evaluator (cache, log, resume, failures, threads), Direct MultiSearch on a
// problem with a known front, the study reader's errors, and the `optimize`
// command end to end with the real solver.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <sys/wait.h>

#include "egm/design_io.hpp"
#include "test_support.hpp"
#include "egm/input_error.hpp"
#include "egm/toml_reader.hpp"
#include "egmopt/algorithm.hpp"
#include "egmopt/design_space.hpp"
#include "egmopt/pareto.hpp"
#include "egmopt/problem.hpp"
#include "egmopt/study.hpp"

namespace fs = std::filesystem;
using namespace egmopt;

namespace {

using egm_test::fresh_dir;
using egm_test::kSrc;

DesignSpace balance_space() {
  return DesignSpace(egm::load_design(kSrc + "/designs/case1b.toml"),
                     {{"hp_area_ratio", "", 0.9, 1.1}, {"hp_force_y_ratio", "", 0.8, 1.2}});
}

// Bi-objective test problem on the normalised box: f1 = u1^2 + u2^2,
// f2 = (u1 - 1)^2 + u2^2. Pareto set u2 = 0, u1 in [0, 1]; front
// f2 = (1 - sqrt f1)^2, whose hypervolume to the reference (1, 1) is
// int_0^1 (2 sqrt f - f) df = 4/3 - 1/2 = 5/6.
EvalRecord analytic(const DesignSpace& space, const std::vector<double>& x) {
  const std::vector<double> u = space.to_normalized(x);
  EvalRecord r;
  r.ok = true;
  r.status = "converged";
  r.metrics["total_power_w"] = u[0] * u[0] + u[1] * u[1];
  r.metrics["gni"] = (u[0] - 1) * (u[0] - 1) + u[1] * u[1];
  r.metrics["h_min_um"] = 1.0 + u[0];  // for the constrained variant
  return r;
}

std::vector<ObjectiveSpec> two_objectives() {
  ObjectiveSpec a{"total_power_w", {Aggregate::Kind::Sum, 0, "sum"}};
  ObjectiveSpec b{"gni", {Aggregate::Kind::Mean, 0, "mean"}};
  return {a, b};
}

struct DmsRun {
  std::vector<ArchivePoint> all, front;
  double hv = 0;
  std::size_t calls = 0, runs = 0;
};

DmsRun run_dms(std::size_t budget, int threads, const std::string& log, std::function<void(const std::vector<double>&)> hook = {},
            std::vector<ConstraintSpec> cons = {}) {
  const DesignSpace space = balance_space();
  auto calls = std::make_shared<std::atomic<std::size_t>>(0);
  EvalFunction f = [space, calls, hook](const std::vector<double>& x, std::size_t) {
    ++*calls;
    if (hook) hook(space.to_normalized(x));
    return analytic(space, x);
  };
  auto ev = std::make_shared<Evaluator>(f, std::vector<std::string>{"c1"}, "analytic", log, threads);
  StudyProblem p(space, two_objectives(), cons, ev);
  Session s(p, budget, {1.0, 1.0});
  AlgorithmSettings as;
  as.seed = 7;
  make_dms(as)->run(s);
  return {s.all(), s.archive().front(), s.archive().hypervolume({1.0, 1.0}), calls->load(), ev->runs()};
}

}  // namespace

// ------------------------------------------------------------ design space
TEST(DesignSpace, MapsVariablesOntoTheBaseDesign) {
  const egm::Design base = egm::load_design(kSrc + "/designs/case1b.toml");
  const DesignSpace s(base, {{"hp_area_ratio", "", 0.9, 1.1}, {"hp_force_y_mm", "", -8, -5},
                             {"step_fraction", "", 0, 0.6}, {"wedge_depth_um", "", 0, 10}});
  const egm::Design d = s.apply({1.05, -6.0, 0.5, 4.0});
  constexpr double kTol = 1e-12;  // relative, exact arithmetic
  EXPECT_NEAR(d.bushing.balance.hp_area_m2, 1.05 * base.bushing.balance.hp_area_m2, kTol * base.bushing.balance.hp_area_m2);
  EXPECT_NEAR(d.bushing.balance.hp_point_m.y, -6e-3, kTol);
  EXPECT_EQ(d.bushing.balance.hp_point_m.x, base.bushing.balance.hp_point_m.x);
  EXPECT_DOUBLE_EQ(d.shaping.step_fraction, 0.5);
  EXPECT_NEAR(d.shaping.wedge_depth_m, 4e-6, 1e-18);
  const std::vector<double> u = s.to_normalized({1.05, -6.0, 0.5, 4.0});
  EXPECT_NEAR(u[0], 0.75, 1e-12);
  EXPECT_NEAR(s.to_physical(u)[1], -6.0, 1e-12);
  const std::vector<double> x0 = s.nominal();
  EXPECT_DOUBLE_EQ(x0[0], 1.0);
  EXPECT_NEAR(x0[1], base.bushing.balance.hp_point_m.y * 1e3, 1e-12);
}

TEST(DesignSpace, RejectsUnknownRepeatedAndOutOfRangeVariables) {
  const egm::Design base = egm::load_design(kSrc + "/designs/case1b.toml");
  EXPECT_THROW(DesignSpace(base, {{"balance_area", "", 0, 1}}), std::invalid_argument);
  EXPECT_THROW(DesignSpace(base, {{"step_fraction", "", 0, 0.5}, {"step_fraction", "", 0, 0.5}}), std::invalid_argument);
  EXPECT_THROW(DesignSpace(base, {{"wedge_depth_um", "", 0, 40}}), std::invalid_argument);
  EXPECT_THROW(DesignSpace(base, {{"hp_area_ratio", "", 1.1, 0.9}}), std::invalid_argument);
  EXPECT_THROW(DesignSpace(base, {{"hp_area_ratio", "", 0.9, 1.1}, {"hp_area_mm2", "", 500, 700}}), std::invalid_argument);
  // A balance area larger than the back face is not a machine: InputError from validate_design.
  const DesignSpace s(base, {{"hp_area_ratio", "", 0.5, 10}});
  EXPECT_THROW(s.apply({10.0}), egm::InputError);
}

// A base design that draws its HP balance as a seal region: the balance
// variables (an area about a point) do not apply and say so; the shaping
// variables do.
TEST(DesignSpace, BalanceVariablesOnADrawnRegionAreRefused) {
  egm::Design base = egm::load_design(kSrc + "/designs/case1b.toml");
  base.bushing.balance.hp_region_m = {{{9e-3, -2e-3}, {21e-3, -2e-3}, {21e-3, -10e-3}, {9e-3, -10e-3}}};
  for (const char* v : {"hp_area_ratio", "hp_force_y_ratio", "hp_force_x_mm"}) {
    try {
      DesignSpace(base, {{v, "", 0.9, 1.1}});
      ADD_FAILURE() << v << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("seal region (hp_region_mm)"), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(DesignSpace(base, {{"step_fraction", "", 0, 0.5}}));
}

TEST(DesignSpace, WrittenDesignFileLoadsToTheSameDesign) {
  const DesignSpace s(egm::load_design(kSrc + "/designs/case1b.toml"),
                      {{"hp_area_ratio", "", 0.9, 1.1}, {"hp_force_y_ratio", "", 0.8, 1.2}, {"wedge_depth_um", "", 0, 10}});
  const std::vector<double> x{1.02, 0.95, 3.0};
  const toml::table t = s.apply_toml(egm::parse_toml_file(kSrc + "/designs/case1b.toml"), x);
  const fs::path dir = fresh_dir("design_space_roundtrip");
  {
    std::ofstream f(dir / "p.toml");
    f << t << '\n';
  }
  const egm::Design a = egm::load_design((dir / "p.toml").string()), b = s.apply(x);
  constexpr double kTol = 1e-9;  // relative: the TOML writer prints doubles to full precision
  EXPECT_NEAR(a.bushing.balance.hp_area_m2, b.bushing.balance.hp_area_m2, kTol * b.bushing.balance.hp_area_m2);
  EXPECT_NEAR(a.bushing.balance.hp_point_m.y, b.bushing.balance.hp_point_m.y, kTol * 1e-2);
  EXPECT_NEAR(a.shaping.wedge_depth_m, b.shaping.wedge_depth_m, kTol * 1e-5);
  EXPECT_EQ(a.gears.teeth, b.gears.teeth);
}

// ------------------------------------------------------------ Pareto, HV
TEST(Pareto, DominanceAndArchive) {
  EXPECT_TRUE(dominates({1, 2}, {1, 3}));
  EXPECT_FALSE(dominates({1, 3}, {1, 3}));
  EXPECT_FALSE(dominates({0, 4}, {1, 3}));
  ParetoArchive a;
  Fitness f{true, "", {1, 3}, {}};
  EXPECT_TRUE(a.insert({0.1}, f));
  EXPECT_FALSE(a.insert({0.2}, f));                          // equal objectives
  EXPECT_TRUE(a.insert({0.3}, Fitness{true, "", {2, 1}, {}}));
  EXPECT_FALSE(a.insert({0.4}, Fitness{true, "", {2, 4}, {}}));  // dominated
  EXPECT_FALSE(a.insert({0.5}, Fitness{true, "", {0, 0}, {0.1}}));  // infeasible
  EXPECT_FALSE(a.insert({0.6}, Fitness{false, "failed", {}, {}}));
  EXPECT_TRUE(a.insert({0.7}, Fitness{true, "", {0.5, 0.5}, {-1}}));  // dominates both
  EXPECT_EQ(a.size(), 1u);
}

TEST(Pareto, HypervolumeIsExactOnBoxes) {
  constexpr double kTol = 1e-14;  // absolute, sums of products of exact binary fractions
  // Two points, reference (4, 4): union of [1,4]x[3,4] (3) and [2,4]x[1,4] (6),
  // which overlap in [2,4]x[3,4] (2): 7.
  EXPECT_NEAR(hypervolume({{1, 3}, {2, 1}}, {4, 4}), 7.0, kTol);
  EXPECT_NEAR(hypervolume({{1, 3}, {2, 1}, {3, 3}, {5, 0}}, {4, 4}), 7.0, kTol);  // a dominated and an outside point  // dominated and outside points
  // Three objectives: boxes [1,2]^3 and [0,2]x[1.5,2]x[0,2] to ref (2,2,2):
  // 1 + 2*0.5*2 - overlap (1*0.5*1) = 1 + 2 - 0.5 = 2.5.
  EXPECT_NEAR(hypervolume({{1, 1, 1}, {0, 1.5, 0}}, {2, 2, 2}), 2.5, kTol);
  EXPECT_THROW(hypervolume({{1, 2, 3}}, {4, 4}), std::invalid_argument);
}

// ------------------------------------------------------------ evaluator
TEST(Evaluator, CachesLogsAndResumesWithoutRerunning) {
  const fs::path dir = fresh_dir("evaluator_log");
  const std::string log = (dir / "evaluations.jsonl").string();
  std::atomic<int> calls{0};
  EvalFunction f = [&](const std::vector<double>& x, std::size_t c) {
    ++calls;
    EvalRecord r;
    if (x[0] > 2.5) throw std::runtime_error("diverged at x = " + std::to_string(x[0]));
    r.ok = true;
    r.status = "converged";
    r.metrics["total_power_w"] = x[0] * 10 + static_cast<double>(c);
    return r;
  };
  {
    Evaluator e(f, {"a", "b"}, "m", log, 2);
    auto r = e.evaluate({{1.0}, {2.0}, {1.0}, {3.0}});
    EXPECT_EQ(calls.load(), 6);  // 3 distinct x times 2 conditions
    EXPECT_DOUBLE_EQ(r[1][1].metrics.at("total_power_w"), 21.0);
    EXPECT_FALSE(r[3][0].ok);
    EXPECT_EQ(r[3][0].status, "failed");
    EXPECT_NE(r[3][0].message.find("diverged"), std::string::npos);
    e.evaluate({{2.0}});
    EXPECT_EQ(calls.load(), 6);  // memory cache
  }
  // A kill in the middle of a write leaves a cut line: it is skipped, the next
  // record starts on its own line.
  { std::ofstream(log, std::ios::app) << "{\"key\": \"cut"; }
  {
    Evaluator e(f, {"a", "b"}, "m", log, 1);
    EXPECT_EQ(e.loaded(), 6u);
    auto r = e.evaluate({{1.0}, {3.0}, {4.0}});
    EXPECT_EQ(calls.load(), 8);  // only x = 4 is new; the failed x = 3 is not retried
    EXPECT_EQ(e.reused(), 4u);
    EXPECT_FALSE(r[1][1].ok);
  }
  {
    Evaluator e(f, {"a", "b"}, "m", log, 1);
    EXPECT_EQ(e.loaded(), 8u);
    Evaluator other_model(f, {"a", "b"}, "another model", log, 1);
    other_model.evaluate({{1.0}});
    EXPECT_EQ(calls.load(), 10);  // records of another model are not reused
  }
}

// ------------------------------------------------------------ DMS
TEST(Dms, ApproachesTheKnownFrontOfABiObjectiveProblem) {
  const DmsRun r = run_dms(150, 2, "");
  ASSERT_GE(r.front.size(), 10u);
  constexpr double kFrontTol = 2e-3;  // |f2 - (1 - sqrt f1)^2|, objectives of order 1
  for (const auto& p : r.front) {
    const double f1 = p.fitness.objectives[0], f2 = p.fitness.objectives[1];
    EXPECT_NEAR(f2, (1 - std::sqrt(f1)) * (1 - std::sqrt(f1)), kFrontTol) << "f1 = " << f1;
  }
  constexpr double kExactHv = 5.0 / 6.0;  // see analytic()
  // A front of N points spaced along the curve misses O(1/N) of the area;
  // 95 % at 150 evaluations (DMS reaches 0.97 here) is the pass mark.
  EXPECT_GT(r.hv, 0.95 * kExactHv);
  EXPECT_LE(r.hv, kExactHv);
  EXPECT_EQ(r.all.size(), 150u);  // the budget is used and respected
}

TEST(Dms, SameSeedSameFrontWhateverTheThreadCount) {
  const DmsRun a = run_dms(60, 1, ""), b = run_dms(60, 2, "");
  ASSERT_EQ(a.all.size(), b.all.size());
  for (std::size_t i = 0; i < a.all.size(); ++i) EXPECT_EQ(a.all[i].u, b.all[i].u) << "evaluation " << i;
  ASSERT_EQ(a.front.size(), b.front.size());
  for (std::size_t i = 0; i < a.front.size(); ++i) EXPECT_EQ(a.front[i].fitness.objectives, b.front[i].fitness.objectives);
}

TEST(Dms, ResumedStudyRetracesItsPathWithoutRepeatingEvaluations) {
  const fs::path dir = fresh_dir("dms_resume");
  const std::string log = (dir / "evaluations.jsonl").string();
  const DmsRun whole = run_dms(50, 2, "");
  const DmsRun first = run_dms(20, 2, log);  // "stopped" after 20 designs
  const DmsRun resumed = run_dms(50, 2, log);
  EXPECT_EQ(first.calls, 20u);
  EXPECT_EQ(resumed.calls, 30u);  // only the designs not yet in the log
  ASSERT_EQ(resumed.all.size(), whole.all.size());
  for (std::size_t i = 0; i < whole.all.size(); ++i) EXPECT_EQ(resumed.all[i].u, whole.all[i].u);
  EXPECT_DOUBLE_EQ(resumed.hv, whole.hv);
}

TEST(Dms, FailedEvaluationsAreRecordedAndTheStudyGoesOn) {
  const fs::path dir = fresh_dir("dms_failures");
  const std::string log = (dir / "evaluations.jsonl").string();
  auto hook = [](const std::vector<double>& u) {
    if (u[0] > 0.6 && u[1] < 0.3) throw std::runtime_error("march did not converge (test)");
  };
  const DmsRun r = run_dms(80, 2, log, hook);
  std::size_t failed = 0;
  for (const auto& p : r.all) {
    if (p.u[0] > 0.6 && p.u[1] < 0.3) {
      EXPECT_FALSE(p.fitness.ok);
      EXPECT_NE(p.fitness.message.find("did not converge"), std::string::npos);
      ++failed;
    }
  }
  EXPECT_GT(failed, 0u);
  for (const auto& p : r.front) EXPECT_FALSE(p.u[0] > 0.6 && p.u[1] < 0.3);
  EXPECT_GE(r.front.size(), 5u);
  std::ifstream in(log);
  std::size_t failed_lines = 0;
  for (std::string line; std::getline(in, line);)
    failed_lines += nlohmann::json::parse(line).at("status") == "failed" ? 1 : 0;
  EXPECT_EQ(failed_lines, failed);
}

TEST(Dms, ConstraintKeepsInfeasibleDesignsOffTheFront) {
  ConstraintSpec c{"h_min_um", {Aggregate::Kind::Min, 0, "min"}, false, true, 0, 1.5};  // u1 <= 0.5
  const DmsRun r = run_dms(80, 2, "", {}, {c});
  ASSERT_GE(r.front.size(), 5u);
  for (const auto& p : r.front) EXPECT_LE(p.u[0], 0.5 + 1e-12);
}

TEST(Dms, InvalidSettingsAreRejected) {
  AlgorithmSettings s;
  s.dms.min_step = 0.5;
  s.dms.initial_step = 0.25;
  EXPECT_THROW(make_dms(s), std::invalid_argument);
  s = {};
  s.dms.poll_centres = 0;
  EXPECT_THROW(make_dms(s), std::invalid_argument);
  s = {};
  s.name = "genetic";
  EXPECT_THROW(make_algorithm(s), std::invalid_argument);
}

TEST(Problem, ChecksSizesInAndOut) {
  const DesignSpace space = balance_space();
  EvalFunction f = [space](const std::vector<double>& x, std::size_t) { return analytic(space, x); };
  StudyProblem p(space, two_objectives(), {}, std::make_shared<Evaluator>(f, std::vector<std::string>{"c"}, "m", "", 1));
  try {
    p.fitness({{0.5}});
    FAIL() << "expected a size error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("has 1 entries, the problem has 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(p.fitness({{0.5, 1.5}}), std::invalid_argument);
  EXPECT_EQ(p.fitness({{0.5, 0.5}})[0].objectives.size(), 2u);
}

// Objectives and constraints over several operating conditions
// (StudyProblem::combine): each aggregate against the per-condition values
// worked out here, constraints with a lower bound, an upper bound and both
// (g = (min - v)/|min|, (v - max)/|max|, feasible when <= 0), and a failed
// condition making the design failed with that condition named.
TEST(StudyProblem, AggregatesOverConditionsAndBoundsConstraints) {
  const DesignSpace space = balance_space();
  const double power[3] = {10.0, 40.0, 25.0}, hmin[3] = {0.8, 0.3, 0.5};
  EvalFunction f = [&](const std::vector<double>&, std::size_t c) {
    EvalRecord r;
    r.ok = true;
    r.status = "converged";
    r.metrics["total_power_w"] = power[c];
    r.metrics["h_min_um"] = hmin[c];
    return r;
  };
  const std::vector<ObjectiveSpec> objectives = {
      {"total_power_w", {Aggregate::Kind::Sum, 0, "sum"}},   {"total_power_w", {Aggregate::Kind::Mean, 0, "mean"}},
      {"total_power_w", {Aggregate::Kind::Max, 0, "max"}},   {"total_power_w", {Aggregate::Kind::Min, 0, "min"}},
      {"total_power_w", {Aggregate::Kind::Condition, 2, "high"}}};
  const std::vector<ConstraintSpec> constraints = {
      {"h_min_um", {Aggregate::Kind::Min, 0, "min"}, true, false, 0.4, 0},    // min h_min >= 0.4: violated (0.3)
      {"h_min_um", {Aggregate::Kind::Max, 0, "max"}, false, true, 0, 1.0},    // max h_min <= 1.0: holds (0.8)
      {"total_power_w", {Aggregate::Kind::Mean, 0, "mean"}, true, true, 20.0, 30.0}};  // 20 <= 25 <= 30
  auto ev = std::make_shared<Evaluator>(f, std::vector<std::string>{"a", "b", "c"}, "m", "", 1);
  StudyProblem p(space, objectives, constraints, ev);
  EXPECT_EQ(p.constraint_count(), 4u);
  const Fitness fit = p.fitness({{0.5, 0.5}})[0];
  ASSERT_TRUE(fit.ok) << fit.message;
  ASSERT_EQ(fit.objectives.size(), 5u);
  EXPECT_DOUBLE_EQ(fit.objectives[0], 75.0);
  EXPECT_DOUBLE_EQ(fit.objectives[1], 25.0);
  EXPECT_DOUBLE_EQ(fit.objectives[2], 40.0);
  EXPECT_DOUBLE_EQ(fit.objectives[3], 10.0);
  EXPECT_DOUBLE_EQ(fit.objectives[4], 25.0);
  ASSERT_EQ(fit.constraints.size(), 4u);
  EXPECT_DOUBLE_EQ(fit.constraints[0], (0.4 - 0.3) / 0.4);   // > 0: violated
  EXPECT_DOUBLE_EQ(fit.constraints[1], (0.8 - 1.0) / 1.0);   // < 0
  EXPECT_DOUBLE_EQ(fit.constraints[2], (20.0 - 25.0) / 20.0);
  EXPECT_DOUBLE_EQ(fit.constraints[3], (25.0 - 30.0) / 30.0);
  EXPECT_FALSE(fit.feasible());
  EXPECT_DOUBLE_EQ(fit.violation(), 0.25);
  // a failed condition: the design fails, naming the condition
  EvalFunction g = [&](const std::vector<double>& x, std::size_t c) {
    EvalRecord r = f(x, c);
    if (c == 1) { r.ok = false; r.status = "not_periodic"; r.message = "drifts"; }
    return r;
  };
  StudyProblem q(space, objectives, constraints, std::make_shared<Evaluator>(g, std::vector<std::string>{"a", "b", "c"}, "m", "", 1));
  const Fitness bad = q.fitness({{0.5, 0.5}})[0];
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.message.find("condition 2: not_periodic: drifts"), std::string::npos) << bad.message;
}

// ------------------------------------------------------------ study files
namespace {
std::string write_study(const std::string& name, const std::string& body) {
  const fs::path dir = fs::path(EGM_BINARY_DIR) / "test_out" / "studies";
  fs::create_directories(dir);
  const fs::path p = dir / (name + ".toml");
  std::ofstream(p) << body;
  return p.string();
}
const std::string kHead = "[study]\nname = \"t\"\ndesign = \"" + kSrc + "/designs/case1b.toml\"\n";
const std::string kOps = "[[operating_conditions]]\nname = \"low\"\npressure_bar = 40.0\nspeed_rpm = 1000.0\n";
const std::string kVars = "[[variables]]\nname = \"hp_area_ratio\"\nlower = 0.95\nupper = 1.05\n";
const std::string kObj = "[[objectives]]\nmetric = \"total_power_w\"\n";
const std::string kAlg = "[algorithm]\nname = \"dms\"\nmax_evaluations = 10\n";

void expect_error(const std::string& name, const std::string& body, const std::string& fragment) {
  const std::string p = write_study(name, body);
  try {
    read_optimization_study(p);
    ADD_FAILURE() << name << ": no error";
  } catch (const egm::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(p), std::string::npos) << m;  // names the file
    EXPECT_NE(m.find(fragment), std::string::npos) << "expected '" << fragment << "' in: " << m;
  }
}
}  // namespace

// Several conditions, every aggregate, a named condition and bounded
// constraints read as written.
TEST(StudyFile, AggregatesAndConstraintBoundsRead) {
  const std::string ops = kOps + "[[operating_conditions]]\nname = \"high\"\npressure_bar = 160.0\nspeed_rpm = 2000.0\n";
  const std::string objs = "[[objectives]]\nmetric = \"total_power_w\"\naggregate = \"mean\"\n"
                           "[[objectives]]\nmetric = \"gni\"\naggregate = \"high\"\n"
                           "[[objectives]]\nmetric = \"leakage_power_w\"\naggregate = \"max\"\n";
  const std::string cons = "[[constraints]]\nmetric = \"h_min_um\"\nmin = 0.3\n"
                           "[[constraints]]\nmetric = \"contact_area_percent\"\naggregate = \"low\"\nmin = 1.0\nmax = 20.0\n";
  const OptimizationStudy s = read_optimization_study(write_study("aggregates", kHead + ops + kVars + objs + cons + kAlg));
  ASSERT_EQ(s.conditions.size(), 2u);
  EXPECT_EQ(s.objectives[0].aggregate.kind, Aggregate::Kind::Mean);
  EXPECT_EQ(s.objectives[1].aggregate.kind, Aggregate::Kind::Condition);
  EXPECT_EQ(s.objectives[1].aggregate.condition, 1u);
  EXPECT_EQ(s.objectives[2].aggregate.kind, Aggregate::Kind::Max);
  ASSERT_EQ(s.constraints.size(), 2u);
  EXPECT_EQ(s.constraints[0].aggregate.kind, Aggregate::Kind::Min);  // the default for constraints
  EXPECT_TRUE(s.constraints[0].has_min);
  EXPECT_FALSE(s.constraints[0].has_max);
  EXPECT_EQ(s.constraints[1].aggregate.condition, 0u);
  EXPECT_EQ(s.constraints[1].count(), 2u);
  EXPECT_DOUBLE_EQ(s.constraints[1].min, 1.0);
  EXPECT_DOUBLE_EQ(s.constraints[1].max, 20.0);
  expect_error("reserved_name", kHead + "[[operating_conditions]]\nname = \"mean\"\npressure_bar = 40.0\nspeed_rpm = 1000.0\n" +
                                    kVars + kObj + kAlg, "reserved");
  expect_error("unknown_condition", kHead + kOps + kVars + "[[objectives]]\nmetric = \"gni\"\naggregate = \"nowhere\"\n" + kAlg,
               "aggregate");
}

TEST(StudyFile, ValidStudyReads) {
  const OptimizationStudy s = read_optimization_study(write_study("ok", kHead + kOps + kVars + kObj + kAlg));
  EXPECT_EQ(s.conditions.size(), 1u);
  EXPECT_EQ(s.variables[0].name, "hp_area_ratio");
  EXPECT_EQ(s.max_evaluations, 10u);
  EXPECT_EQ(s.objectives[0].aggregate.kind, Aggregate::Kind::Sum);
  // The real studies shipped with egmopt read.
  for (const char* f : {"case3_water_balance.toml", "case1b_shaping.toml"})
    EXPECT_NO_THROW(read_optimization_study(kSrc + "/studies/" + f)) << f;
}

// A metric renamed for its unit (torque_lateral_nm read as nanometres) is
// still accepted under its old name in a user's study file: read as the new
// one, with a notice that names the file, the line and both names.
TEST(StudyFile, RenamedMetricIsReadUnderItsOldNameWithANotice) {
  const std::string objs = "[[objectives]]\nmetric = \"torque_lateral_nm\"\n";
  const std::string cons = "[[constraints]]\nmetric = \"torque_lateral_nm\"\nmax = 5.0\n";
  const OptimizationStudy s = read_optimization_study(write_study("renamed", kHead + kOps + kVars + objs + cons + kAlg));
  EXPECT_EQ(s.objectives[0].metric, "torque_lateral_n_m");
  EXPECT_EQ(s.constraints[0].metric, "torque_lateral_n_m");
  ASSERT_EQ(s.notices.size(), 2u);
  EXPECT_NE(s.notices[0].find("renamed.toml:"), std::string::npos) << s.notices[0];
  EXPECT_NE(s.notices[0].find("\"torque_lateral_nm\" is now \"torque_lateral_n_m\""), std::string::npos) << s.notices[0];
  const OptimizationStudy plain = read_optimization_study(write_study("plain", kHead + kOps + kVars + kObj + kAlg));
  EXPECT_TRUE(plain.notices.empty());
}

// An evaluation log written before the renaming resumes with the metric
// under its new name (a resumed study scores the same designs the same).
TEST(Evaluator, OldLogsMetricsAreReadUnderTheirNewNames) {
  const fs::path dir = fresh_dir("evaluator_renamed");
  const std::string log = (dir / "evaluations.jsonl").string();
  std::atomic<int> calls{0};
  EvalFunction f = [&](const std::vector<double>& x, std::size_t) {
    ++calls;
    EvalRecord r;
    r.ok = true;
    r.status = "converged";
    r.metrics["torque_lateral_nm"] = 2 * x[0];  // as an older egmopt named it in its log
    return r;
  };
  { Evaluator(f, {"a"}, "m", log, 1).evaluate({{1.5}}); }
  Evaluator e(f, {"a"}, "m", log, 1);
  const auto r = e.evaluate({{1.5}});
  EXPECT_EQ(calls.load(), 1);  // reused from the log
  EXPECT_EQ(r[0][0].metrics.count("torque_lateral_nm"), 0u);
  EXPECT_DOUBLE_EQ(r[0][0].metrics.at("torque_lateral_n_m"), 3.0);
}

TEST(StudyFile, EachMalformedKeyNamesItself) {
  expect_error("unknown_key", kHead + "colour = 1\n" + kOps + kVars + kObj + kAlg, "study.colour");
  expect_error("no_conditions", kHead + kVars + kObj + kAlg, "operating_conditions");
  expect_error("bad_variable", kHead + kOps + "[[variables]]\nname = \"teeth\"\nlower = 1\nupper = 2\n" + kObj + kAlg,
               "variables");
  expect_error("reversed_bounds", kHead + kOps + "[[variables]]\nname = \"step_fraction\"\nlower = 0.5\nupper = 0.2\n" + kObj + kAlg,
               "upper");
  expect_error("wedge_range", kHead + kOps + "[[variables]]\nname = \"wedge_depth_um\"\nlower = 0\nupper = 50\n" + kObj + kAlg,
               "upper");
  expect_error("bad_metric", kHead + kOps + kVars + "[[objectives]]\nmetric = \"efficiency\"\n" + kAlg, "metric");
  expect_error("bad_aggregate", kHead + kOps + kVars + "[[objectives]]\nmetric = \"gni\"\naggregate = \"median\"\n" + kAlg,
               "aggregate");
  expect_error("constraint_without_limit", kHead + kOps + kVars + kObj + "[[constraints]]\nmetric = \"h_min_um\"\n" + kAlg,
               "constraints");
  expect_error("bad_algorithm", kHead + kOps + kVars + kObj + "[algorithm]\nname = \"genetic\"\nmax_evaluations = 5\n",
               "algorithm.name");
  expect_error("hv_size", kHead + kOps + kVars + kObj + kAlg + "hypervolume_reference = [1.0, 2.0]\n",
               "hypervolume_reference");
  expect_error("steps", kHead + kOps + kVars + kObj + kAlg + "[model]\nsteps_per_period = 7\n", "steps_per_period");
  expect_error("pressure", kHead + "[[operating_conditions]]\npressure_bar = -5.0\nspeed_rpm = 1000.0\n" + kVars + kObj + kAlg,
               "pressure_bar");
  expect_error("missing_design", "[study]\nname = \"t\"\ndesign = \"nowhere.toml\"\n" + kOps + kVars + kObj + kAlg,
               "nowhere.toml");
}

