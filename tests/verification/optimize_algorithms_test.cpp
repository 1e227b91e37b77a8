// The NLopt-scalarization and Ipopt-epsilon-constraint algorithms on a
// closed-form bi-objective problem (optimizer/src/nlopt_scalarization.cpp,
// optimizer/src/ipopt_epsilon.cpp): accuracy of the front against the
// analytic one, hypervolume against the exact one, budget, settings
// validation, determinism, constraints and failed evaluations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "egmopt/algorithm.hpp"

namespace {

using egmopt::AlgorithmSettings;
using egmopt::Fitness;
using egmopt::Session;

// Lower bound on x2 in the constrained variant: g = (kX2Min - x2) / kX2Min <= 0.
constexpr double kX2Min = 0.3;

// f1 = x1^2 + x2^2, f2 = (x1 - 1)^2 + x2^2 (+ f3 = x1^2 + (x2 - 1)^2 with three
// objectives), x1 = -0.5 + 2 u1, x2 = -1 + 2 u2 on u in [0, 1]^2 (the box
// x1 in [-0.5, 1.5], x2 in [-1, 1]). Pareto set of (f1, f2): x2 = 0,
// x1 = t in [0, 1], front (t^2, (1 - t)^2), i.e. f2 = (1 - sqrt f1)^2.
// Constrained (x2 >= kX2Min): x2 = kX2Min, front (t^2 + c, (1 - t)^2 + c),
// c = kX2Min^2. With `failures`, a pseudo-random tenth of the box fails
// (Fitness.ok = false), as a non-converged simulation would.
class Quadratics : public egmopt::Problem {
 public:
  Quadratics(std::size_t objectives, bool constrained, bool failures = false)
      : m_(objectives), constrained_(constrained), failures_(failures) {}
  std::size_t dimension() const override { return 2; }
  std::size_t objective_count() const override { return m_; }
  std::size_t constraint_count() const override { return constrained_ ? 1 : 0; }
  std::vector<std::string> objective_names() const override {
    return std::vector<std::string>(names_.begin(), names_.begin() + static_cast<std::ptrdiff_t>(m_));
  }
  std::vector<double> start() const override { return {0.9, 0.9}; }  // x = (1.3, 0.8)
  std::size_t points_evaluated() const { return points_; }

 protected:
  std::vector<Fitness> fitness_impl(const std::vector<std::vector<double>>& u) override {
    std::vector<Fitness> out;
    for (const auto& v : u) {
      ++points_;
      Fitness f;
      const double x1 = -0.5 + 2 * v[0], x2 = -1 + 2 * v[1];
      const double hash = 997 * v[0] + 991 * v[1];
      if (failures_ && hash - std::floor(hash) >= 0.5 && hash - std::floor(hash) < 0.6) {
        f.ok = false;
        f.message = "not converged";
        out.push_back(f);
        continue;
      }
      f.ok = true;
      f.objectives = {x1 * x1 + x2 * x2, (x1 - 1) * (x1 - 1) + x2 * x2};
      if (m_ == 1) f.objectives.resize(1);
      if (m_ == 3) f.objectives.push_back(x1 * x1 + (x2 - 1) * (x2 - 1));
      if (constrained_) f.constraints = {(kX2Min - x2) / kX2Min};
      out.push_back(f);
    }
    return out;
  }

 private:
  std::size_t m_;
  bool constrained_, failures_;
  std::vector<std::string> names_{"f1", "f2", "f3"};
  std::size_t points_ = 0;
};

// Offset c of the analytic front's coordinates.
double front_offset(bool constrained) { return constrained ? kX2Min * kX2Min : 0.0; }

// Euclidean distance of (a, b) to the analytic front {(t^2 + c, (1 - t)^2 + c),
// t in [0, 1]}, whose extent is 1 in both objectives (so it is also relative).
double front_distance(double a, double b, double c) {
  auto d2 = [&](double t) { return std::pow(a - t * t - c, 2) + std::pow(b - (1 - t) * (1 - t) - c, 2); };
  constexpr int kSamples = 2000;
  int best = 0;
  for (int k = 1; k <= kSamples; ++k)
    if (d2(static_cast<double>(k) / kSamples) < d2(static_cast<double>(best) / kSamples)) best = k;
  double lo = std::max(0.0, (best - 1.0) / kSamples), hi = std::min(1.0, (best + 1.0) / kSamples);
  for (int it = 0; it < 100; ++it) {  // golden-section refinement
    const double m1 = lo + 0.382 * (hi - lo), m2 = lo + 0.618 * (hi - lo);
    (d2(m1) < d2(m2) ? hi : lo) = d2(m1) < d2(m2) ? m2 : m1;
  }
  return std::sqrt(d2(0.5 * (lo + hi)));
}

// Exact hypervolume of the analytic front for the reference point (1 + c, 1 + c)
// by composite Simpson quadrature of (r2 - f2(f1)) over f1 in [c, 1 + c].
// Closed form: int_0^1 1 - (1 - sqrt s)^2 ds = 4/3 - 1/2 = 5/6 for either c.
double exact_hypervolume(double c) {
  const double r = 1 + c;
  auto height = [&](double f1) { return r - (std::pow(1 - std::sqrt(std::max(f1 - c, 0.0)), 2) + c); };
  constexpr int kIntervals = 20000;  // even
  const double h = 1.0 / kIntervals;
  double sum = height(c) + height(c + 1);
  for (int k = 1; k < kIntervals; ++k) sum += (k % 2 ? 4 : 2) * height(c + k * h);
  return sum * h / 3;
}

struct Outcome {
  std::unique_ptr<Quadratics> problem;
  std::unique_ptr<Session> session;
};

Outcome run(const AlgorithmSettings& s, std::size_t budget, std::size_t objectives = 2, bool constrained = false,
            bool failures = false) {
  Outcome o;
  o.problem = std::make_unique<Quadratics>(objectives, constrained, failures);
  const double c = front_offset(constrained);
  o.session = std::make_unique<Session>(*o.problem, budget, std::vector<double>(objectives, 1 + c));
  egmopt::make_algorithm(s)->run(*o.session);
  return o;
}

AlgorithmSettings nlopt(std::string method, std::string scalarization) {
  AlgorithmSettings s;
  s.name = "nlopt";
  s.nlopt.local_method = std::move(method);
  s.nlopt.scalarization = std::move(scalarization);
  s.nlopt.weights = 5;
  s.nlopt.max_iterations = 30;
  return s;
}

AlgorithmSettings ipopt() {
  AlgorithmSettings s;
  s.name = "ipopt";
  s.ipopt.epsilon_levels = 5;
  s.ipopt.fd_step = 0.02;
  s.ipopt.max_iterations = 30;
  return s;
}

// ------------------------------------------------------------------ accuracy
struct Case {
  std::string label;
  AlgorithmSettings settings;
  double front_tol;       // distance to the analytic front counted as "on it" (front extent 1)
  double hv_free;         // fraction of the exact hypervolume reached on the free problem
  double hv_constrained;  // ... on the constrained problem, and on the free one with failures
};

// What each method reaches with budget kBudget. Five points evenly spaced
// along the front give 0.87 of the exact hypervolume for the reference
// (1 + c, 1 + c), three give 0.675: the fractions asked need a spread front,
// not only close points. The methods that see the constraint only through the
// L1 penalty (BOBYQA, Nelder-Mead, DIRECT) converge worse at its kink, as they
// do where failed points are penalised: lower fractions there.
constexpr std::size_t kBudget = 400;
std::vector<Case> cases() {
  return {
      {"bobyqa_chebyshev", nlopt("bobyqa", "chebyshev"), 1e-2, 0.9, 0.75},
      {"bobyqa_weighted_sum", nlopt("bobyqa", "weighted_sum"), 1e-2, 0.9, 0.75},
      {"neldermead_chebyshev", nlopt("neldermead", "chebyshev"), 1e-2, 0.9, 0.75},
      {"cobyla_chebyshev", nlopt("cobyla", "chebyshev"), 1e-2, 0.9, 0.85},
      // DIRECT-L: 30 evaluations per weight sample the box on a trisection
      // grid of spacing ~1/27, whose nearest feasible points miss x2 = kX2Min.
      {"direct_weighted_sum", nlopt("direct", "weighted_sum"), 1e-1, 0.9, 0.75},
      {"ipopt_epsilon", ipopt(), 1e-2, 0.9, 0.85},
  };
}

class AlgorithmAccuracy : public ::testing::TestWithParam<Case> {};

void PrintTo(const Case& k, std::ostream* os) { *os << k.label; }

// The archive's front holds every non-dominated point met on the way, so a
// region the runs only passed through keeps transient points; what is checked
// is that the points within k.front_tol of the analytic front are many
// (kMinOnFront) and spread (their hypervolume reaches the fraction of the
// exact one), and that no front point is infeasible.
constexpr std::size_t kMinOnFront = 5;

void expect_front(const Outcome& o, bool constrained, double hv_fraction, const Case& k, const char* tag) {
  const double c = front_offset(constrained);
  const auto& front = o.session->archive().front();
  std::vector<double> dist;
  std::vector<std::vector<double>> close;
  for (const auto& p : front) {
    EXPECT_TRUE(p.fitness.feasible()) << k.label;
    dist.push_back(front_distance(p.fitness.objectives[0], p.fitness.objectives[1], c));
    if (dist.back() <= k.front_tol) close.push_back(p.fitness.objectives);
  }
  ASSERT_FALSE(dist.empty()) << k.label << ": empty front";
  std::sort(dist.begin(), dist.end());
  const double exact = exact_hypervolume(c);
  const double hv_close = egmopt::hypervolume(close, o.session->reference());
  const double hv_all = o.session->archive().hypervolume(o.session->reference());
  EXPECT_GE(close.size(), kMinOnFront) << k.label;
  EXPECT_GE(hv_close, hv_fraction * exact) << k.label;
  EXPECT_LE(o.session->used(), kBudget) << k.label;
  std::printf("[ %-20s %-11s ] front %2zu points, %2zu within %.0e (median distance %.1e, max %.1e), "
              "HV %.3f of exact (%.3f with all points), %3zu evaluations\n",
              k.label.c_str(), tag, front.size(), close.size(), k.front_tol,
              dist[dist.size() / 2], dist.back(), hv_close / exact, hv_all / exact, o.session->used());
}

TEST_P(AlgorithmAccuracy, FrontIsCloseToAnalyticAndHypervolumeReachesFraction) {
  const Case& k = GetParam();
  expect_front(run(k.settings, kBudget), false, k.hv_free, k, "free");
}

// The unconstrained front (x2 = 0) is infeasible; the constrained one is
// x2 = kX2Min: a method that ignored the constraint would have no front near it.
TEST_P(AlgorithmAccuracy, ConstrainedFrontIsCloseToAnalyticAndFeasible) {
  const Case& k = GetParam();
  const Outcome o = run(k.settings, kBudget, 2, true);
  expect_front(o, true, k.hv_constrained, k, "constrained");
  for (const auto& p : o.session->archive().front())
    EXPECT_LE(p.fitness.constraints[0], 0.0) << k.label;
}

// With a tenth of the box failing, every method still finds the front
// (failed points are penalised / backtracked from, never on the front).
TEST_P(AlgorithmAccuracy, FailedEvaluationsAreTolerated) {
  const Case& k = GetParam();
  Outcome o;
  ASSERT_NO_THROW(o = run(k.settings, kBudget, 2, false, true)) << k.label;
  std::size_t failed = 0;
  for (const auto& p : o.session->all()) failed += p.fitness.ok ? 0 : 1;
  EXPECT_GT(failed, 0u) << k.label << ": the failing region was never met, the test checks nothing";
  std::printf("[ %-20s failures    ] %zu of %zu evaluations failed\n", k.label.c_str(), failed, o.session->used());
  expect_front(o, false, k.hv_constrained, k, "failures");
}

// The same settings and values give the same sequence of evaluated points.
TEST_P(AlgorithmAccuracy, IsDeterministic) {
  const Case& k = GetParam();
  const Outcome a = run(k.settings, kBudget, 2, true, true), b = run(k.settings, kBudget, 2, true, true);
  ASSERT_EQ(a.session->all().size(), b.session->all().size()) << k.label;
  for (std::size_t i = 0; i < a.session->all().size(); ++i)
    ASSERT_EQ(a.session->all()[i].u, b.session->all()[i].u) << k.label << ", point " << i;
}

// The budget holds however many evaluations the sub-problems would want, and
// the problem is asked for exactly the points the Session counts.
TEST_P(AlgorithmAccuracy, BudgetIsRespected) {
  const Case& k = GetParam();
  constexpr std::size_t kSmallBudget = 20;
  const Outcome o = run(k.settings, kSmallBudget);
  EXPECT_EQ(o.session->used(), kSmallBudget) << k.label;
  EXPECT_EQ(o.problem->points_evaluated(), kSmallBudget) << k.label;
  EXPECT_FALSE(o.session->history().empty()) << k.label;
}

INSTANTIATE_TEST_SUITE_P(Methods, AlgorithmAccuracy, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return i.param.label; });

TEST(ExactHypervolume, QuadratureMatchesClosedForm) {
  constexpr double kQuadTol = 1e-6;  // absolute, of 5/6
  EXPECT_NEAR(exact_hypervolume(0.0), 5.0 / 6, kQuadTol);
  EXPECT_NEAR(exact_hypervolume(front_offset(true)), 5.0 / 6, kQuadTol);
}

// ------------------------------------------------------------- structure
// One end_iteration per NLopt run (= weight vector), each run at most
// max_iterations evaluations after the start point.
TEST(NloptScalarization, OneRunPerWeightWithinMaxIterations) {
  AlgorithmSettings s = nlopt("bobyqa", "chebyshev");
  s.nlopt.weights = 4;
  s.nlopt.max_iterations = 12;
  const Outcome o = run(s, 10000);
  EXPECT_EQ(o.session->history().size(), 4u);
  EXPECT_LE(o.session->used(), 1u + 4u * 12u);
}

// Anchors (m) then epsilon_levels^(m-1) sub-problems, one end_iteration each.
TEST(IpoptEpsilon, AnchorsThenLevels) {
  AlgorithmSettings s = ipopt();
  s.ipopt.epsilon_levels = 3;
  EXPECT_EQ(run(s, 10000).session->history().size(), 2u + 3u);
  s.ipopt.epsilon_levels = 2;
  EXPECT_EQ(run(s, 10000, 3).session->history().size(), 3u + 2u * 2u);
}

// Three objectives (simplex-lattice weights) and one objective (a single run).
TEST(Algorithms, OtherObjectiveCounts) {
  constexpr double kMinTol = 1e-3;  // of f1 = |x|^2, whose minimum is 0 at x = 0
  for (const AlgorithmSettings& s : {nlopt("bobyqa", "chebyshev"), ipopt()}) {
    const Outcome one = run(s, 400, 1);
    EXPECT_EQ(one.session->history().size(), 1u) << s.name;
    ASSERT_EQ(one.session->archive().size(), 1u) << s.name;
    EXPECT_LE(one.session->archive().front()[0].fitness.objectives[0], kMinTol) << s.name;

    const Outcome three = run(s, 400, 3);
    EXPECT_GE(three.session->archive().size(), 3u) << s.name;
  }
}

// ------------------------------------------------------------- validation
void expect_invalid(const AlgorithmSettings& s, const std::string& setting) {
  try {
    egmopt::make_algorithm(s);
    ADD_FAILURE() << "no error for a bad " << setting;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(setting), std::string::npos) << e.what();
  }
}

TEST(NloptScalarization, RejectsBadSettings) {
  AlgorithmSettings s = nlopt("bobyqa", "chebyshev");
  EXPECT_EQ(egmopt::make_algorithm(s)->name(), "nlopt");
  s.nlopt.scalarization = "pareto";
  expect_invalid(s, "scalarization");
  s = nlopt("lbfgs", "chebyshev");
  expect_invalid(s, "local_method");
  s = nlopt("bobyqa", "chebyshev");
  s.nlopt.weights = 0;
  expect_invalid(s, "weights");
  s = nlopt("bobyqa", "chebyshev");
  s.nlopt.max_iterations = 0;
  expect_invalid(s, "max_iterations");
}

TEST(IpoptEpsilon, RejectsBadSettings) {
  AlgorithmSettings s = ipopt();
  EXPECT_EQ(egmopt::make_algorithm(s)->name(), "ipopt");
  s.ipopt.epsilon_levels = 0;
  expect_invalid(s, "epsilon_levels");
  for (double step : {0.0, -0.01, 0.6, std::nan("")}) {
    s = ipopt();
    s.ipopt.fd_step = step;
    expect_invalid(s, "fd_step");
  }
  s = ipopt();
  s.ipopt.max_iterations = 0;
  expect_invalid(s, "max_iterations");
}

}  // namespace
