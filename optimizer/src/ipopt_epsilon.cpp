// Ipopt on epsilon-constraint sub-problems (AlgorithmSettings "ipopt").
//
// Sub-problem (k; eps):  minimise   f_k(u) / scale_k
//                        subject to f_j(u) / scale_j <= eps_j   (j in the eps set)
//                                   g(u) <= 0                   (the problem's constraints)
//                                   u in [0, 1]^n
// with scale_i = |f_i(start)|, or 1 if that is 0, not finite or start failed.
//
// Sequence (Haimes et al. 1971; Miettinen 1999, §4.1): first the m anchor runs
// (minimise f_k alone, k = 1..m), each followed by Session::end_iteration();
// then, with [lo_j, hi_j] the range of f_j / scale_j over the Pareto archive
// (for two objectives: from the f_2-anchor to the f_1-anchor), the grid of
// eps_j = lo_j + l / (L + 1) (hi_j - lo_j), l = 1..L, L = epsilon_levels
// (strictly between the anchors, which cover the ends), for j = 2..m —
// L^(m-1) sub-problems of f_1, loosest first. One objective: a single run.
// If the archive is empty after the anchors (no feasible point found) or a
// range is empty (a one-point front), the grid is skipped.
// Each sub-problem starts from the evaluated point best for it: among the
// points satisfying its constraints the lowest f_k, else the least violation
// (earliest on ties) — deterministic, and the loosest-first order makes each
// start from the solution of the previous level.
//
// Derivatives: forward differences with step h = fd_step in normalised
// coordinates (a backward difference for a coordinate where u_i + h > 1, and
// the other side if a neighbour fails). The objectives are numerical
// simulations with noise ~1e-3 relative, so the difference quotient carries an
// error ~ noise / h: h = 0.02 keeps it at ~5 % of O(1) scaled gradients, while
// the truncation error h f'' / 2 moves the minimiser by ~h / 2 (small against
// the box). Each new x is evaluated together with its n neighbours in one
// Session::evaluate batch (the Evaluator runs them in parallel); the last
// batch is cached, so eval_f, eval_grad_f, eval_g and eval_jac_g at the same x
// evaluate nothing more. (A line-search trial point that is rejected costs its
// neighbours too: the price of one parallel round per point instead of two.)
// Hessian: limited-memory BFGS (hessian_approximation = limited-memory).
//
// Failures: a failed evaluation at x (Fitness.ok false or a non-finite value)
// makes eval_f / eval_g return false, on which Ipopt cuts its step back (at
// the starting point it ends the sub-problem); a gradient that cannot be
// formed returns false from eval_grad_f / eval_jac_g. failed_evaluations()
// counts them. A sub-problem ends after kBatchesPerIteration * max_iterations
// batches (eval_* return false, intermediate_callback stops Ipopt), since
// line-search trials do not count as iterations. When the budget is spent, the eval_* return false and
// intermediate_callback stops Ipopt (User_Requested_Stop); no further
// sub-problem is started. An exception of the problem stops Ipopt the same way
// and is rethrown from run().
//
// Ipopt prints nothing (print_level 0, "sb" yes, no ipopt.opt read).
// Deterministic: Ipopt (with MUMPS, sequential) is deterministic in the values
// it is given, and every start point is chosen from evaluated values.
#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include "egmopt/algorithm.hpp"

namespace egmopt {
namespace {

using Ipopt::Index;
using Ipopt::Number;

// Ipopt's convergence tolerance on its scaled NLP error (the objectives are
// scaled to O(1) at the start point; FD gradients will not resolve finer).
constexpr double kTol = 1e-4;
// Accept a point after kAcceptableIter consecutive iterates at this level
// (noise keeps Ipopt from reaching kTol on a simulation).
constexpr double kAcceptableTol = 1e-2;
constexpr int kAcceptableIter = 3;
// Below Ipopt's nlp_lower_bound_inf (-1e19): "no lower bound".
constexpr double kNoLowerBound = -2e19;
// At most this many batches (a point and its neighbours) per Ipopt iteration
// allowed in a sub-problem, i.e. kBatchesPerIteration * max_iterations in all:
// line-search trials and the restoration phase are not counted by max_iter,
// and with gradients that jump (a failed neighbour turns a forward difference
// into a backward one) Ipopt can take many tiny trial steps.
constexpr int kBatchesPerIteration = 3;

bool is_budget_exhausted(const Fitness& f) { return f.not_evaluated; }

bool usable(const Fitness& f) {
  if (!f.ok) return false;
  for (double v : f.objectives)
    if (!std::isfinite(v)) return false;
  for (double g : f.constraints)
    if (std::isnan(g)) return false;
  return true;
}

// One sub-problem: objective k, bounds eps on objectives (all scaled).
struct SubProblem {
  std::size_t objective = 0;
  std::vector<std::pair<std::size_t, double>> eps;  // (objective j, eps_j)
};

// What the sub-problems share.
struct Context {
  Session* session = nullptr;
  std::size_t n = 0, nc = 0;
  std::vector<double> scale;
  double fd_step = 0.02;
  std::size_t max_batches = 0;          // per sub-problem
  std::size_t failed_evaluations = 0;
};

// Function values of a sub-problem at a usable fitness: [objective, eps
// constraints..., problem constraints...].
std::vector<double> sub_values(const SubProblem& sp, const Context& c, const Fitness& f) {
  std::vector<double> v;
  v.reserve(1 + sp.eps.size() + c.nc);
  v.push_back(f.objectives[sp.objective] / c.scale[sp.objective]);
  for (const auto& [j, e] : sp.eps) v.push_back(f.objectives[j] / c.scale[j] - e);
  for (double g : f.constraints) v.push_back(g);
  return v;
}

// Evaluated point best suited to start sub-problem sp (see the file comment).
std::vector<double> best_start(const SubProblem& sp, const Context& c, const std::vector<double>& fallback) {
  std::vector<double> best = fallback;
  bool best_feasible = false;
  double best_value = std::numeric_limits<double>::infinity();
  for (const ArchivePoint& a : c.session->all()) {
    if (!usable(a.fitness)) continue;
    const std::vector<double> v = sub_values(sp, c, a.fitness);
    double viol = 0;
    for (std::size_t r = 1; r < v.size(); ++r) viol += std::max(v[r], 0.0);
    const bool feasible = viol == 0;
    const double key = feasible ? v[0] : viol;
    if ((feasible && !best_feasible) || (feasible == best_feasible && key < best_value)) {
      best = a.u;
      best_feasible = feasible;
      best_value = key;
    }
  }
  return best;
}

class EpsilonTnlp : public Ipopt::TNLP {
 public:
  EpsilonTnlp(Context& c, SubProblem sp, std::vector<double> x0) : c_(c), sp_(std::move(sp)), x0_(std::move(x0)) {}

  // The budget was spent or the problem threw: no further sub-problem.
  bool stopped() const { return stop_; }
  std::exception_ptr error() const { return error_; }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& index_style) override {
    n = static_cast<Index>(c_.n);
    m = static_cast<Index>(rows());
    nnz_jac_g = n * m;
    nnz_h_lag = 0;  // limited-memory Hessian
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = 0.0;
      x_u[i] = 1.0;
    }
    for (Index r = 0; r < m; ++r) {
      g_l[r] = kNoLowerBound;
      g_u[r] = 0.0;
    }
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index, bool init_lambda,
                          Number*) override {
    if (!init_x || init_z || init_lambda) return false;
    for (Index i = 0; i < n; ++i) x[i] = x0_[static_cast<std::size_t>(i)];
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& obj_value) override {
    if (!ensure(x)) return false;
    obj_value = values_[0];
    return true;
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad_f) override {
    if (!ensure(x) || !has_jac_) return false;
    for (Index i = 0; i < n; ++i) grad_f[i] = jac_[0][static_cast<std::size_t>(i)];
    return true;
  }

  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    if (!ensure(x)) return false;
    for (Index r = 0; r < m; ++r) g[r] = values_[static_cast<std::size_t>(r) + 1];
    return true;
  }

  bool eval_jac_g(Index n, const Number* x, bool, Index m, Index, Index* iRow, Index* jCol, Number* values) override {
    if (values == nullptr) {  // structure: dense, row-major
      for (Index r = 0, k = 0; r < m; ++r)
        for (Index i = 0; i < n; ++i, ++k) {
          iRow[k] = r;
          jCol[k] = i;
        }
      return true;
    }
    if (!ensure(x) || !has_jac_) return false;
    for (Index r = 0, k = 0; r < m; ++r)
      for (Index i = 0; i < n; ++i, ++k) values[k] = jac_[static_cast<std::size_t>(r) + 1][static_cast<std::size_t>(i)];
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index, const Number*, const Number*, const Number*, Index,
                         const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {}

  bool intermediate_callback(Ipopt::AlgorithmMode, Index, Number, Number, Number, Number, Number, Number, Number,
                             Number, Index, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    return !stop_ && !capped_;
  }

 private:
  Context& c_;
  SubProblem sp_;
  std::vector<double> x0_;
  bool stop_ = false;                     // budget spent or the problem threw
  bool capped_ = false;                   // this sub-problem used its max_batches
  std::size_t batches_ = 0;
  std::exception_ptr error_;
  // The last batch: x, whether its value is usable, values, FD Jacobian
  // (row 0 the objective, then the constraints).
  std::vector<double> u_;
  bool have_u_ = false, ok_ = false, has_jac_ = false;
  std::vector<double> values_;
  std::vector<std::vector<double>> jac_;

  std::size_t rows() const { return sp_.eps.size() + c_.nc; }

  // Evaluates x and its neighbours (once per x); true if the value at x is usable.
  bool ensure(const Number* x) {
    std::vector<double> u(x, x + c_.n);
    for (double& v : u) v = std::clamp(v, 0.0, 1.0);
    if (have_u_ && u == u_) return ok_;
    if (stop_ || capped_) return false;
    if (++batches_ > c_.max_batches) {
      capped_ = true;
      return false;
    }
    u_ = u;
    have_u_ = true;
    ok_ = has_jac_ = false;
    try {
      evaluate_batch();
    } catch (...) {
      error_ = std::current_exception();
      stop_ = true;
      ok_ = false;
    }
    return ok_;
  }

  void evaluate_batch() {
    const std::size_t n = c_.n;
    const double h = c_.fd_step;
    std::vector<double> step(n);
    std::vector<std::vector<double>> batch{u_};
    for (std::size_t i = 0; i < n; ++i) {
      step[i] = u_[i] + h <= 1.0 ? h : -h;
      batch.push_back(u_);
      batch.back()[i] += step[i];
    }
    const std::vector<Fitness> f = c_.session->evaluate(batch);
    if (is_budget_exhausted(f[0])) {
      stop_ = true;
      return;
    }
    if (!usable(f[0])) {
      ++c_.failed_evaluations;
      return;
    }
    ok_ = true;
    values_ = sub_values(sp_, c_, f[0]);

    // Neighbours: retry a failed one on the other side (if inside the box).
    std::vector<Fitness> nb(f.begin() + 1, f.end());
    std::vector<std::size_t> retry;
    std::vector<std::vector<double>> batch2;
    for (std::size_t i = 0; i < n; ++i) {
      if (is_budget_exhausted(nb[i])) {
        stop_ = true;
        return;
      }
      if (usable(nb[i])) continue;
      ++c_.failed_evaluations;
      const double other = u_[i] - step[i];
      if (other < 0.0 || other > 1.0) return;
      step[i] = -step[i];
      retry.push_back(i);
      batch2.push_back(u_);
      batch2.back()[i] = other;
    }
    if (!batch2.empty()) {
      const std::vector<Fitness> f2 = c_.session->evaluate(batch2);
      for (std::size_t k = 0; k < retry.size(); ++k) {
        if (is_budget_exhausted(f2[k])) {
          stop_ = true;
          return;
        }
        if (!usable(f2[k])) {
          ++c_.failed_evaluations;
          return;
        }
        nb[retry[k]] = f2[k];
      }
    }
    jac_.assign(1 + rows(), std::vector<double>(n, 0.0));
    for (std::size_t i = 0; i < n; ++i) {
      const std::vector<double> vi = sub_values(sp_, c_, nb[i]);
      for (std::size_t r = 0; r < vi.size(); ++r) jac_[r][i] = (vi[r] - values_[r]) / step[i];
    }
    has_jac_ = true;
  }
};

class IpoptEpsilon : public Algorithm {
 public:
  explicit IpoptEpsilon(const AlgorithmSettings& s) : s_(s.ipopt) {
    std::string error;
    if (!s_.IsValid(&error)) throw std::invalid_argument("ipopt: " + error);
  }

  std::string name() const override { return "ipopt"; }

  // Evaluations that failed at an iterate or a finite-difference neighbour in the last run().
  std::size_t failed_evaluations() const { return failed_; }

  void run(Session& s) override {
    Problem& p = s.problem();
    const std::size_t n = p.dimension(), m = p.objective_count();
    failed_ = 0;
    if (n == 0 || m == 0 || s.exhausted()) return;

    Context c;
    c.session = &s;
    c.n = n;
    c.nc = p.constraint_count();
    c.fd_step = s_.fd_step;
    c.max_batches = static_cast<std::size_t>(kBatchesPerIteration) * static_cast<std::size_t>(s_.max_iterations);
    std::vector<double> u0 = p.start();
    for (double& v : u0) v = std::clamp(v, 0.0, 1.0);
    const Fitness f0 = s.evaluate(u0);
    c.scale.assign(m, 1.0);
    if (usable(f0))
      for (std::size_t i = 0; i < m; ++i)
        if (f0.objectives[i] != 0) c.scale[i] = std::abs(f0.objectives[i]);

    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
    app->Options()->SetIntegerValue("print_level", 0);
    app->Options()->SetStringValue("sb", "yes");
    app->Options()->SetStringValue("hessian_approximation", "limited-memory");
    app->Options()->SetIntegerValue("max_iter", s_.max_iterations);
    app->Options()->SetNumericValue("tol", kTol);
    app->Options()->SetNumericValue("acceptable_tol", kAcceptableTol);
    app->Options()->SetIntegerValue("acceptable_iter", kAcceptableIter);
    if (app->Initialize("") != Ipopt::Solve_Succeeded) throw std::runtime_error("ipopt: initialisation failed");

    // false when the run must end (budget spent); rethrows the problem's exceptions.
    auto solve = [&](const SubProblem& sp) {
      Ipopt::SmartPtr<EpsilonTnlp> nlp = new EpsilonTnlp(c, sp, best_start(sp, c, u0));
      app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(Ipopt::GetRawPtr(nlp)));
      failed_ = c.failed_evaluations;
      if (nlp->error()) std::rethrow_exception(nlp->error());
      s.end_iteration();
      return !nlp->stopped() && !s.exhausted();
    };

    // Anchors.
    for (std::size_t k = 0; k < m; ++k)
      if (!solve({k, {}})) return;
    if (m == 1) return;

    // Ranges of the scaled objectives 2..m over the archive.
    const auto& front = s.archive().front();
    if (front.empty()) return;
    std::vector<double> lo(m, std::numeric_limits<double>::infinity()), hi(m, -std::numeric_limits<double>::infinity());
    for (const ArchivePoint& a : front)
      for (std::size_t j = 1; j < m; ++j) {
        lo[j] = std::min(lo[j], a.fitness.objectives[j] / c.scale[j]);
        hi[j] = std::max(hi[j], a.fitness.objectives[j] / c.scale[j]);
      }
    for (std::size_t j = 1; j < m; ++j)
      if (!(hi[j] > lo[j])) return;

    // Grid, loosest first: level index l_j = L..1 for each j (odometer).
    const int L = s_.epsilon_levels;
    std::vector<int> level(m, L);
    while (true) {
      SubProblem sp{0, {}};
      for (std::size_t j = 1; j < m; ++j)
        sp.eps.emplace_back(j, lo[j] + static_cast<double>(level[j]) / (L + 1) * (hi[j] - lo[j]));
      if (!solve(sp)) return;
      std::size_t j = m - 1;
      while (j >= 1 && --level[j] == 0) level[j--] = L;
      if (j == 0) break;
    }
  }

 private:
  IpoptSettings s_;
  std::size_t failed_ = 0;
};

}  // namespace

std::unique_ptr<Algorithm> make_ipopt_epsilon(const AlgorithmSettings& s) { return std::make_unique<IpoptEpsilon>(s); }

}  // namespace egmopt
