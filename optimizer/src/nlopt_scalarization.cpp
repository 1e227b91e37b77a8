// NLopt on scalarizations of the objectives (AlgorithmSettings "nlopt").
//
// One NLopt run per weight vector w, in a fixed order, each on
//
//   weighted_sum:  s(u) = sum_i w_i f_i(u) / scale_i
//   chebyshev:     s(u) = max_{i: w_i > 0} w_i (f_i(u) - z_i) / scale_i
//                         + rho * sum_i (f_i(u) - z_i) / scale_i
//
// (the augmented Chebyshev scalarization, Steuer & Choo 1983: the small
// rho-term keeps the minimisers Pareto-optimal rather than only weakly so;
// objectives with w_i = 0 are left out of the max, else the max would be flat
// as soon as the weighted objectives fall below their ideal estimate z_i).
//
//   scale_i = |f_i(start)|, or 1 if that is 0, not finite or start failed;
//   z_i     = componentwise minimum of the feasible objectives seen so far,
//             fixed at the start of each run (the ideal-point estimate).
//
// Weight vectors (weight_vectors below): one objective -> a single run with
// w = (1); two -> w = (t, 1 - t), t = k / (W - 1), k = 0..W-1 (t = 1/2 for
// W = 1); more -> points of the simplex lattice {k / H} with the smallest H
// that gives at least W of them, W of them taken evenly in lexicographic
// order (the centroid for W = 1). The runs of the simplex's vertices (one
// objective alone) come first, the others after them in that order: the
// interior weights then see z at the ideal point rather than at the start
// point (with z far off, the Chebyshev minimisers crowd towards the anchors).
//
// Each run starts from the evaluated point that is best for its weight (lowest
// penalised value, earliest on ties: the start() point for the first run), so
// later runs build on earlier ones; the choice depends only on evaluated
// values, so the sequence of points is deterministic.
//
// Constraints and failures. COBYLA takes the problem's constraints natively
// (g_j(u) <= 0 as NLopt inequality constraints). The other methods minimise
// the exact L1 penalty
//
//   p(u) = s(u) + kPenaltyWeight * sum_j max(g_j(u), 0)
//
// (g's are normalised by their bounds in StudyProblem, s is O(1) by the
// scaling). A failed evaluation (Fitness.ok false, or a non-finite objective)
// returns worst + max(1, |worst|), worst being the highest value returned so
// far in the run: always worse than every point seen, without the huge
// constant that would wreck BOBYQA's quadratic model. For COBYLA a failed
// point also reports each constraint as kFailedConstraint (violated).
//
// Stopping: each run stops after max_iterations objective calls (NLopt's
// maxeval; repeats served by the Session count here but not against the
// budget), when the step falls below kXtolAbs, or when the Session's budget is
// exhausted (the callback throws nlopt::forced_stop, caught here). After each
// run Session::end_iteration() records the hypervolume.
//
// Determinism: BOBYQA, COBYLA, Nelder-Mead and DIRECT-L are deterministic;
// nlopt::srand(seed) is still called at the start of run() so that any
// randomised part of NLopt is reproducible. nlopt::srand is process-global:
// two NLopt runs in different threads would share its generator.
#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlopt.hpp>

#include "egmopt/algorithm.hpp"

namespace egmopt {
namespace {

// Initial step of the local methods (BOBYQA's rhobeg, COBYLA's and
// Nelder-Mead's initial simplex size), normalised coordinates: a tenth of the
// box, large against the simulation's noise, small enough to stay local.
constexpr double kInitialStep = 0.1;
// Stop a run when NLopt's step in every normalised coordinate is below this
// (BOBYQA's final trust-region radius rhoend). Small, so that the runs are
// ended by maxeval rather than by a trust region collapsing early at the kink
// of the penalty or of the Chebyshev max.
constexpr double kXtolAbs = 1e-4;
// Weight of the L1 constraint penalty, per unit of normalised violation, in
// units of the scaled objectives (which are O(1) at the start point). The
// penalty is exact when it exceeds the constraint's Lagrange multiplier (O(1)
// for these scalings); larger weights distort BOBYQA's quadratic model
// without need (on the constrained test problem 1e2 did worse than 1e1).
constexpr double kPenaltyWeight = 1e1;
// Augmentation rho of the Chebyshev scalarization (dimensionless).
constexpr double kChebyshevRho = 1e-3;
// Constraint value COBYLA sees at a failed point (a violation of one unit).
constexpr double kFailedConstraint = 1.0;

nlopt::algorithm nlopt_algorithm(LocalMethod m) {
  switch (m) {
    case LocalMethod::Bobyqa: return nlopt::LN_BOBYQA;
    case LocalMethod::Cobyla: return nlopt::LN_COBYLA;
    case LocalMethod::NelderMead: return nlopt::LN_NELDERMEAD;
    case LocalMethod::Direct: return nlopt::GN_DIRECT_L;
  }
  return nlopt::LN_BOBYQA;  // (unreachable: every method has its case)
}

bool is_budget_exhausted(const Fitness& f) { return f.not_evaluated; }

bool usable(const Fitness& f) {
  if (!f.ok) return false;
  for (double v : f.objectives)
    if (!std::isfinite(v)) return false;
  return true;
}

std::vector<double> clamp01(const double* x, std::size_t n) {
  std::vector<double> u(x, x + n);
  for (double& v : u) v = std::clamp(v, 0.0, 1.0);
  return u;
}

// Weight vectors for m objectives, not yet in run order (see the file comment).
std::vector<std::vector<double>> weight_lattice(std::size_t m, int count) {
  const std::size_t W = static_cast<std::size_t>(count);
  if (m == 1) return {{1.0}};
  if (m == 2) {
    std::vector<std::vector<double>> w;
    for (std::size_t k = 0; k < W; ++k) {
      const double t = W == 1 ? 0.5 : static_cast<double>(k) / static_cast<double>(W - 1);
      w.push_back({t, 1.0 - t});
    }
    return w;
  }
  if (W == 1) return {std::vector<double>(m, 1.0 / static_cast<double>(m))};
  // Simplex lattice: all (k_1..k_m) >= 0 with sum H, lexicographically descending.
  auto lattice = [m](std::size_t H) {
    std::vector<std::vector<double>> pts;
    std::vector<std::size_t> k(m, 0);
    auto rec = [&](auto&& self, std::size_t i, std::size_t left) -> void {
      if (i + 1 == m) {
        k[i] = left;
        std::vector<double> w(m);
        for (std::size_t j = 0; j < m; ++j) w[j] = static_cast<double>(k[j]) / static_cast<double>(H);
        pts.push_back(std::move(w));
        return;
      }
      for (std::size_t v = left + 1; v-- > 0;) {
        k[i] = v;
        self(self, i + 1, left - v);
      }
    };
    rec(rec, 0, H);
    return pts;
  };
  std::size_t H = 1;
  std::vector<std::vector<double>> pts = lattice(H);
  while (pts.size() < W) pts = lattice(++H);
  if (pts.size() == W) return pts;
  std::vector<std::vector<double>> w;
  for (std::size_t k = 0; k < W; ++k) {
    const double pos = static_cast<double>(k) * static_cast<double>(pts.size() - 1) / static_cast<double>(W - 1);
    w.push_back(pts[static_cast<std::size_t>(std::lround(pos))]);
  }
  return w;
}

// Weight vectors in run order: vertices (one non-zero weight) first.
std::vector<std::vector<double>> weight_vectors(std::size_t m, int count) {
  std::vector<std::vector<double>> w = weight_lattice(m, count);
  std::stable_partition(w.begin(), w.end(), [](const std::vector<double>& v) {
    return std::count_if(v.begin(), v.end(), [](double x) { return x > 0; }) == 1;
  });
  return w;
}

class NloptScalarization : public Algorithm {
 public:
  explicit NloptScalarization(const AlgorithmSettings& s) : s_(s.nlopt), seed_(s.seed) {
    std::string error;
    if (!s_.IsValid(&error)) throw std::invalid_argument("nlopt: " + error);
    scalarization_ = *egm::from_name(kScalarizations, s_.scalarization);
    method_ = nlopt_algorithm(*egm::from_name(kLocalMethods, s_.local_method));
  }

  std::string name() const override { return "nlopt"; }

  void run(Session& s) override {
    Problem& p = s.problem();
    const std::size_t n = p.dimension(), m = p.objective_count(), nc = p.constraint_count();
    if (n == 0 || m == 0) return;
    nlopt::srand(seed_);

    std::vector<double> u0 = p.start();
    for (double& v : u0) v = std::clamp(v, 0.0, 1.0);
    if (s.exhausted()) return;
    const Fitness f0 = s.evaluate(u0);
    scale_.assign(m, 1.0);
    if (usable(f0))
      for (std::size_t i = 0; i < m; ++i)
        if (std::isfinite(f0.objectives[i]) && f0.objectives[i] != 0) scale_[i] = std::abs(f0.objectives[i]);

    const bool cobyla = method_ == nlopt::LN_COBYLA;
    for (const std::vector<double>& w : weight_vectors(m, s_.weights)) {
      if (s.exhausted()) break;
      w_ = w;
      z_ = ideal_estimate(s, m);

      // Starting point: best evaluated point for this weight.
      std::vector<double> x = u0;
      double best = std::numeric_limits<double>::infinity();
      for (const ArchivePoint& a : s.all()) {
        if (!usable(a.fitness)) continue;
        const double v = penalised(a.fitness);
        if (v < best) {
          best = v;
          x = a.u;
        }
      }

      RunState st{this, &s, n, nc, {}, {}, false,
                  std::isfinite(best) ? best : -std::numeric_limits<double>::infinity(), nullptr};
      nlopt::opt opt(method_, static_cast<unsigned>(n));
      opt.set_lower_bounds(std::vector<double>(n, 0.0));
      opt.set_upper_bounds(std::vector<double>(n, 1.0));
      opt.set_maxeval(s_.max_iterations);
      opt.set_xtol_abs(kXtolAbs);
      if (method_ != nlopt::GN_DIRECT_L) opt.set_initial_step(kInitialStep);
      opt.set_min_objective(&objective, &st);
      if (cobyla && nc > 0)
        opt.add_inequality_mconstraint(&constraints, &st, std::vector<double>(nc, 0.0));
      double fx = 0;
      try {
        opt.optimize(x, fx);
      } catch (const nlopt::forced_stop&) {
        // budget exhausted, or an exception from the problem (rethrown below)
      } catch (const nlopt::roundoff_limited&) {
        // the run ended on round-off: its points are in the archive already
      } catch (const std::runtime_error&) {
        // NLOPT_FAILURE of the method itself: end this run, keep its points
        // (exceptions of the problem are in st.error, rethrown below)
      }
      if (st.error) std::rethrow_exception(st.error);
      s.end_iteration();
    }
  }

 private:
  NloptSettings s_;
  std::uint64_t seed_;
  Scalarization scalarization_ = Scalarization::Chebyshev;
  nlopt::algorithm method_ = nlopt::LN_BOBYQA;
  std::vector<double> scale_, w_, z_;

  // What the callbacks of one run share.
  struct RunState {
    NloptScalarization* self;
    Session* session;
    std::size_t n, nc;
    std::vector<double> last_u;     // last point evaluated (objective and constraints come at the same x)
    Fitness last_f;
    bool has_last;
    double worst;                   // highest value returned so far in this run (from the start's)
    std::exception_ptr error;       // an exception of the problem, rethrown after optimize()
  };

  static std::vector<double> ideal_estimate(const Session& s, std::size_t m) {
    std::vector<double> z(m, std::numeric_limits<double>::infinity());
    bool any = false;
    for (const ArchivePoint& a : s.all()) {
      if (!a.fitness.feasible() || !usable(a.fitness)) continue;
      any = true;
      for (std::size_t i = 0; i < m; ++i) z[i] = std::min(z[i], a.fitness.objectives[i]);
    }
    if (!any) {  // no feasible point yet: minimum over the successful ones, else 0
      for (const ArchivePoint& a : s.all()) {
        if (!usable(a.fitness)) continue;
        any = true;
        for (std::size_t i = 0; i < m; ++i) z[i] = std::min(z[i], a.fitness.objectives[i]);
      }
    }
    if (!any) z.assign(m, 0.0);
    return z;
  }

  // s(u) of the file comment, for a usable fitness.
  double scalarized(const Fitness& f) const {
    const std::size_t m = w_.size();
    if (scalarization_ == Scalarization::WeightedSum) {
      double v = 0;
      for (std::size_t i = 0; i < m; ++i) v += w_[i] * f.objectives[i] / scale_[i];
      return v;
    }
    double mx = -std::numeric_limits<double>::infinity(), sum = 0;
    for (std::size_t i = 0; i < m; ++i) {
      const double d = (f.objectives[i] - z_[i]) / scale_[i];
      if (w_[i] > 0) mx = std::max(mx, w_[i] * d);
      sum += d;
    }
    return mx + kChebyshevRho * sum;
  }

  // p(u) of the file comment, for a usable fitness.
  double penalised(const Fitness& f) const {
    const double v = f.violation();
    return std::isfinite(v) ? scalarized(f) + kPenaltyWeight * v : std::numeric_limits<double>::infinity();
  }

  // Evaluates u (or returns the last point); throws nlopt::forced_stop when
  // the budget is spent or the problem threw.
  static const Fitness& evaluate_at(RunState& st, const double* x) {
    std::vector<double> u = clamp01(x, st.n);
    if (st.has_last && u == st.last_u) return st.last_f;
    if (st.session->exhausted()) throw nlopt::forced_stop();
    try {
      st.last_f = st.session->evaluate(u);
    } catch (...) {
      st.error = std::current_exception();
      throw nlopt::forced_stop();
    }
    if (is_budget_exhausted(st.last_f)) throw nlopt::forced_stop();
    st.last_u = std::move(u);
    st.has_last = true;
    return st.last_f;
  }

  double failed_value(const RunState& st) const {
    const double worst = std::isfinite(st.worst) ? st.worst : 1.0;
    return worst + std::max(1.0, std::abs(worst));
  }

  static double objective(unsigned n, const double* x, double* grad, void* data) {
    (void)n;
    (void)grad;  // derivative-free methods only: grad is null
    RunState& st = *static_cast<RunState*>(data);
    const Fitness& f = evaluate_at(st, x);
    const NloptScalarization& a = *st.self;
    double v;
    if (!usable(f) || !std::isfinite(f.violation()))
      v = a.failed_value(st);
    else if (a.method_ == nlopt::LN_COBYLA)
      v = a.scalarized(f);
    else
      v = a.penalised(f);
    st.worst = std::max(st.worst, v);
    return v;
  }

  static void constraints(unsigned nc, double* result, unsigned n, const double* x, double* grad, void* data) {
    (void)n;
    (void)grad;
    RunState& st = *static_cast<RunState*>(data);
    const Fitness& f = evaluate_at(st, x);
    for (unsigned j = 0; j < nc; ++j) {
      const bool have = f.ok && j < f.constraints.size() && !std::isnan(f.constraints[j]);
      result[j] = have ? f.constraints[j] : kFailedConstraint;
    }
  }
};

}  // namespace

std::unique_ptr<Algorithm> make_nlopt_scalarization(const AlgorithmSettings& s) {
  return std::make_unique<NloptScalarization>(s);
}

}  // namespace egmopt
