// Average-flow Reynolds solver: see egm/film.hpp for the equation and method
// (docs/model.md §4), cavitation/ for the cavitation models (§5). Its parts:
// discretization (finite volumes on the gap grid), kirchhoff_table (Psi(p)),
// poiseuille_matrix and linear_solvers (the factorised system),
// density_newton (where Picard on the density stalls), linear_responses (to
// the squeeze and gap modes), film_outputs (fluxes, properties, gradients);
// cavitation/jfo (JFO) and cavitation/swift_stieber.
#include <Eigen/Dense>
#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <string>

#include "cavitation/jfo.hpp"
#include "cavitation/swift_stieber.hpp"
#include "egm/film.hpp"
#include "film/density_newton.hpp"
#include "film/discretization.hpp"
#include "film/film_outputs.hpp"
#include "film/kirchhoff_table.hpp"
#include "film/linear_responses.hpp"
#include "film/poiseuille_matrix.hpp"
#include "film/stopwatch.hpp"

namespace egm {
namespace {

using cavitation::JfoResult;
using cavitation::JfoSolver;
using film::BoundaryFace;
using film::Clock;
using film::Discretization;
using film::FilmState;
using film::InteriorFace;
using film::PsiTable;
using film::ResponseModes;
using film::seconds_since;

// The Newton and Schur work arrays of the cavitation solver are tens of MB,
// allocated and freed at every iteration; with glibc's defaults each one is a
// fresh mmap whose pages the kernel zeroes (a third of a JFO evaluation's
// time went to the kernel). Keep such blocks in the heap for reuse.
const bool kMallocTuned = [] {
  mallopt(M_MMAP_THRESHOLD, 512 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024);
  return true;
}();

// Beyond this the film solution is not physical (the gap has closed): 10 kbar.
constexpr double kMaxFilmPressure_Pa = 1e9;

FilmSolution solve_film_impl(const FilmProblem& pr, const FilmOptions& o, const ResponseModes& modes);

// One solve of the film without Swift-Stieber (docs/model.md §4, §5): the
// discretisation, the density iteration on the full film (Picard, Newton
// where it stalls), the JFO cavitation from its solution, the linear
// responses to the squeeze and gap modes, then the fluxes and outputs.
// Non-convergence and bad input end it early with the summary saying why.
class ReynoldsSolve {
 public:
  ReynoldsSolve(const FilmProblem& pr, const FilmOptions& o, const ResponseModes& modes)
      : t0_(Clock::now()), pr_(pr), o_(o), modes_(modes), poiseuille_(D_, o) {}

  FilmSolution run() {
    if (!set_up()) return std::move(S_);  // checks, discretisation, boundary pressures
    initial_state();                      // the Kirchhoff table, the density at the start
    const auto ts = Clock::now();
    warm_ = warm_start();                 // JFO from a previous solution, else the full film:
    if (!warm_ && !density_iteration()) return std::move(S_);
    theta_.assign(cells(), 1.0);
    if (converged_ && o_.cavitation == CavitationModel::MassConserving) {
      FilmSolution restarted;             // (a solve begun again: cold, or with a wider table)
      if (solve_cavitation(restarted)) return restarted;
    }
    if (wants_responses() && converged_ && !responses_done_) full_film_responses();
    if (responses_failed_) return std::move(S_);
    sum().solve_time_s = seconds_since(ts);
    outputs();                            // cavitation index, fluxes, properties, status
    return std::move(S_);
  }

 private:
  FilmSummary& sum() { return S_.summary; }
  int cells() const { return pr_.grid->cells(); }
  bool wants_responses() const { return modes_.squeeze || modes_.gap; }
  // The solve ends here: status and message, and its wall time.
  bool fail(SolveStatus status, const std::string& message) {
    sum().status = status;
    sum().message = message;
    sum().wall_time_s = seconds_since(t0_);
    return false;
  }

  bool set_up();
  void initial_state();
  bool warm_start();
  bool density_iteration();
  bool picard_iteration();
  void couette_squeeze_rhs();
  double update_pressure_and_density(double relax);
  double pressure_and_density_from_x();
  bool newton_fallback();
  bool solve_cavitation(FilmSolution& restarted);
  FilmSolution restarted_from(const FilmProblem& again) const;
  template <class Solve>
  void linear_responses(Solve&& solve);
  void full_film_responses();
  void outputs();

  const Clock::time_point t0_;
  const FilmProblem& pr_;
  const FilmOptions& o_;
  const ResponseModes modes_;
  FilmSolution S_;
  std::string err_;
  Discretization D_;
  int nu_ = 0;
  double p_max_ = 0, p_min_ = 0;    // the boundary pressures' range
  double p_scale_ = 0;              // of the Picard tolerance
  bool constant_ = false;           // constant density: one Picard iteration
  film::PoiseuilleMatrix poiseuille_;
  PsiTable table_;
  std::vector<double> rho_;         // per cell
  std::vector<double> theta_;       // per cell
  Eigen::VectorXd b_, x_, x_first_; // the Picard right-hand side, the Kirchhoff variable, its first iterate
  double change_ = 0;               // the last Picard iteration's largest pressure change (Pa)
  bool converged_ = false, warm_ = false;
  bool responses_done_ = false, responses_failed_ = false;
};

// The checks, the discretisation and the boundary pressures (Dirichlet cells
// carry their patch value); false: nothing to solve, or it cannot be.
bool ReynoldsSolve::set_up() {
  FilmSummary& sum = S_.summary;
  std::string err;
  if (!o_.IsValid(&err)) { sum.message = "options: " + err; return false; }
  err = pr_.check();
  if (!err.empty()) { sum.message = "problem: " + err; return false; }
  D_ = film::discretize(pr_, o_, &err);
  if (!err.empty()) { sum.message = err; return false; }
  nu_ = static_cast<int>(D_.cell_of.size());
  sum.unknowns = nu_;
  // Pressures everywhere: Dirichlet cells carry their patch value.
  S_.p_pa.assign(cells(), 0.0);
  double p_max = 0, p_min = std::numeric_limits<double>::infinity();
  for (double p : pr_.patch_pressure_pa) { p_max = std::max(p_max, p); p_min = std::min(p_min, p); }
  for (double p : pr_.edge_xi_hi_pressure_pa) if (std::isfinite(p)) { p_max = std::max(p_max, p); p_min = std::min(p_min, p); }
  if (!std::isfinite(p_min)) p_min = 0;
  p_max_ = p_max;
  p_min_ = p_min;
  for (int c = 0; c < cells(); ++c)
    S_.p_pa[c] = pr_.cell_patch[c] >= 0 ? pr_.patch_pressure_pa[pr_.cell_patch[c]] : p_min;
  if (nu_ == 0) { sum.status = SolveStatus::Converged; sum.message = "no film cells"; return false; }
  if (D_.bnd.empty()) {
    sum.message = "no Dirichlet boundary: pressure level undetermined";
    return false;
  }
  return true;
}

// The Kirchhoff table over the boundary pressures' range (with room for the
// hydrodynamic peaks) and the density at the start.
void ReynoldsSolve::initial_state() {
  const double p_max = p_max_, p_min = p_min_;
  table_ = film::cached_table(pr_.fluid, pr_.temperature_k, std::max(2 * p_max, p_max + 2e7));
  rho_.resize(cells());
  for (int c = 0; c < cells(); ++c) rho_[c] = pr_.fluid.density_kg_per_m3(std::max(S_.p_pa[c], 0.0), pr_.cell_temperature_k(c));
  p_scale_ = std::max(p_max - std::min(p_min, p_max), 1e5);
  constant_ = pr_.fluid.kind == FluidKind::Constant && !std::isfinite(pr_.fluid.constant_bulk_modulus_pa);
  b_.resize(nu_);
}

// JFO warm start from a previous solution's pressure and film fraction: the
// Newton iteration starts there, without the full-film solve.
bool ReynoldsSolve::warm_start() {
  const Discretization& D = D_;
  const bool warm = o_.cavitation == CavitationModel::MassConserving &&
                    pr_.initial_pressure_pa.size() == static_cast<std::size_t>(cells()) &&
                    pr_.initial_theta.size() == static_cast<std::size_t>(cells()) &&
                    std::all_of(D.cell_of.begin(), D.cell_of.end(), [&](int c) { return std::isfinite(pr_.initial_pressure_pa[c]); });
  if (!warm) return false;
  double p_top = 0;
  for (int c : D.cell_of) p_top = std::max(p_top, pr_.initial_pressure_pa[c]);
  if (p_top > table_.p_hi()) table_.build(pr_.fluid, pr_.temperature_k, 2 * p_top);
  x_.resize(nu_);
  for (int u = 0; u < nu_; ++u) {
    const int c = D.cell_of[u];
    S_.p_pa[c] = pr_.initial_pressure_pa[c];
    x_[u] = table_.psi(S_.p_pa[c]);
    rho_[c] = pr_.fluid.density_kg_per_m3(std::max(S_.p_pa[c], 0.0), pr_.cell_temperature_k(c));
  }
  converged_ = true;
  return true;
}

// The full film's density: Picard, then Newton where it stalls; false: the
// solve ends here (the summary says why).
bool ReynoldsSolve::density_iteration() {
  if (!picard_iteration()) return false;
  if (!converged_ && !constant_ && std::isfinite(change_)) return newton_fallback();
  return true;
}

// Solve with the density of the last iterate in the Couette and squeeze
// terms, update the density, until the pressures settle.
bool ReynoldsSolve::picard_iteration() {
  FilmSummary& sum = S_.summary;
  double prev_change = 0, relax = 1.0;
  auto change_grew = [](double now, double before) { return before > 0 && now > 0.7 * before; };
  for (int it = 0; it < o_.max_picard_iterations; ++it) {
    sum.picard_iterations = it + 1;
    couette_squeeze_rhs();
    if (!poiseuille_.factor(sum, &err_) || !poiseuille_.solve(b_, x_, &sum.linear_iterations, &err_))
      return fail(SolveStatus::LinearSolverFailed, err_);
    const double last_change = change_;
    // Under-relax the density when the iteration stops contracting (strong
    // hydrodynamic pressures at small gaps amplify density changes).
    if (it > 1 && change_grew(last_change, prev_change)) relax = std::max(0.05, 0.5 * relax);
    prev_change = last_change;
    const double p_top = update_pressure_and_density(relax);
    if (!std::isfinite(p_top) || p_top > kMaxFilmPressure_Pa) {
      // Picard diverging: restart Newton (below) from the first iterate, or,
      // if the very first solve diverged, from the lowest patch pressure.
      if (x_first_.size() == x_.size()) x_ = x_first_;
      else x_.setConstant(table_.psi(p_min_));
      pressure_and_density_from_x();
      change_ = 0;
      break;
    }
    if (it == 0) x_first_ = x_;
    if (p_top > table_.p_hi()) {  // hydrodynamic peak beyond the table: widen it and go on
      table_.build(pr_.fluid, pr_.temperature_k, 2 * p_top);
      continue;
    }
    if (constant_ || (it > 0 && change_ <= o_.picard_tolerance * p_scale_)) { converged_ = true; break; }
    // (a stalled iteration goes on to the Newton fallback)
  }
  return true;
}

// b: the boundary faces' Poiseuille terms and the Couette and squeeze mass
// rates at the current density, A x = b.
void ReynoldsSolve::couette_squeeze_rhs() {
  const Discretization& D = D_;
  const std::vector<double>& rho = rho_;
  Eigen::VectorXd& b = b_;
  b.setZero();
  for (const InteriorFace& f : D.inner) {
    const double m = 0.5 * (rho[f.P] + rho[f.N]) * f.couette;
    b[D.unknown[f.P]] -= m;
    b[D.unknown[f.N]] += m;
  }
  for (const BoundaryFace& f : D.bnd) {
    const int u = D.unknown[f.P];
    b[u] += f.a * table_.psi(f.p_face) - rho[f.P] * f.couette;
  }
  for (int u = 0; u < nu_; ++u) b[u] -= rho[D.cell_of[u]] * D.squeeze[u];
}

// The pressures from x, and the density moved by `relax` towards its value
// at them; the largest change of pressure to change_. Returns the peak pressure.
double ReynoldsSolve::update_pressure_and_density(double relax) {
  const Discretization& D = D_;
  change_ = 0;
  double p_top = 0;
  for (int u = 0; u < nu_; ++u) {
    const int c = D.cell_of[u];
    const double p = table_.p(x_[u]);
    change_ = std::max(change_, std::abs(p - S_.p_pa[c]));
    S_.p_pa[c] = p;
    p_top = std::max(p_top, p);
    rho_[c] += relax * (pr_.fluid.density_kg_per_m3(std::max(p, 0.0), pr_.cell_temperature_k(c)) - rho_[c]);
  }
  return p_top;
}

// The pressures and densities at x; returns the peak pressure.
double ReynoldsSolve::pressure_and_density_from_x() {
  const Discretization& D = D_;
  double p_top = 0;
  for (int u = 0; u < nu_; ++u) {
    const int c = D.cell_of[u];
    S_.p_pa[c] = table_.p(x_[u]);
    p_top = std::max(p_top, S_.p_pa[c]);
    rho_[c] = pr_.fluid.density_kg_per_m3(std::max(S_.p_pa[c], 0.0), pr_.cell_temperature_k(c));
  }
  return p_top;
}

// Newton on the coupled system where Picard stalled (film/density_newton.hpp).
bool ReynoldsSolve::newton_fallback() {
  FilmSummary& sum = S_.summary;
  converged_ = film::density_newton(pr_, D_, table_, o_, rho_, x_, &sum.picard_iterations);
  if (!converged_) {
    char m[160];
    std::snprintf(m, sizeof m, "density iteration (Picard, then Newton) stopped after %d iterations", sum.picard_iterations);
    sum.message = m;
  }
  const double p_top = pressure_and_density_from_x();
  if (!std::isfinite(p_top) || p_top > kMaxFilmPressure_Pa) {
    char m[200];
    std::snprintf(m, sizeof m, "film pressure %.3g Pa exceeds %.0e Pa: the gap closes (asperity contact must carry the load)", p_top, kMaxFilmPressure_Pa);
    return fail(SolveStatus::NotConverged, m);
  }
  return true;
}

// JFO from the full-film solution (or the warm start), with the exact linear
// responses if wanted. True with `restarted` the solution of a solve started
// again: from the full film if the warm start failed, or with the Kirchhoff
// table widened to a peak beyond it.
bool ReynoldsSolve::solve_cavitation(FilmSolution& restarted) {
  FilmSummary& sum = S_.summary;
  const bool exact = wants_responses() && o_.jfo_exact_responses;
  JfoResult jr;
  {
    JfoSolver jfo(pr_, D_, table_, o_, rho_, x_, theta_);
    jr = jfo.solve(exact);
    if (jr.converged && exact)
      linear_responses([&](const Eigen::MatrixXd& B, Eigen::MatrixXd& X, std::string* e) { return jfo.solve_linearised(B, X, e); });
  }
  if (!jr.converged && warm_) {  // retry from the full-film solution
    FilmProblem cold = pr_;
    cold.initial_pressure_pa.clear();
    restarted = restarted_from(cold);
    return true;
  }
  if (jr.converged) {
    // A peak beyond the Kirchhoff table (linear beyond its end, where
    // Psi is not) is solved again from this solution with the table
    // widened to it (as the full-film iteration does).
    double p_top = 0;
    for (int u = 0; u < nu_; ++u) p_top = std::max(p_top, table_.p(x_[u]));
    if (p_top > table_.p_hi() && p_top <= kMaxFilmPressure_Pa) {
      FilmProblem again = pr_;
      again.initial_theta = theta_;
      again.initial_pressure_pa.assign(cells(), 0.0);
      for (int u = 0; u < nu_; ++u) again.initial_pressure_pa[D_.cell_of[u]] = table_.p(x_[u]);
      restarted = restarted_from(again);
      return true;
    }
  }
  sum.newton_iterations = jr.iterations;
  sum.jfo_row_updates = jr.row_updates;
  if (!jr.converged) { converged_ = false; sum.message = jr.message; }
  for (int u = 0; u < nu_; ++u) S_.p_pa[D_.cell_of[u]] = table_.p(x_[u]);
  return false;
}

// The solution of `again`, timed from this solve's start.
FilmSolution ReynoldsSolve::restarted_from(const FilmProblem& again) const {
  FilmSolution S = solve_film_impl(again, o_, modes_);
  S.summary.wall_time_s = seconds_since(t0_);
  return S;
}

// The linear responses of the converged film to the squeeze and gap modes
// (film/linear_responses.hpp) by `solve` (B -> X = J^-1 B, false on failure
// with the reason) with the Jacobian of the solution's equations.
template <class Solve>
void ReynoldsSolve::linear_responses(Solve&& solve) {
  FilmSummary& sum = S_.summary;
  responses_done_ = true;
  S_.squeeze_response_pa.clear();
  S_.gap_response_pa.clear();
  if (const char* wrong = film::mode_size_error(modes_, cells())) {
    sum.status = SolveStatus::InvalidInput;
    responses_failed_ = true;
    sum.message = wrong;
    return;
  }
  if (modes_.n_squeeze() + modes_.n_gap() == 0) return;
  const FilmState s{x_, rho_, theta_};
  Eigen::MatrixXd B, X;
  film::response_rhs(pr_, D_, table_, s, modes_, B);
  if (!solve(B, X, &err_)) {
    sum.status = SolveStatus::LinearSolverFailed;
    responses_failed_ = true;
    sum.message = err_;
    return;
  }
  film::response_pressures(D_, table_, s, modes_, X, cells(), S_);
}

// The responses with the full-film system: the Poiseuille matrix, column by column.
void ReynoldsSolve::full_film_responses() {
  FilmSummary& sum = S_.summary;
  linear_responses([&](const Eigen::MatrixXd& B, Eigen::MatrixXd& X, std::string* e) {
    if (!poiseuille_.factor(sum, e)) return false;
    X.resize(B.rows(), B.cols());
    Eigen::VectorXd xc;
    for (Eigen::Index j = 0; j < B.cols(); ++j) {
      xc.resize(0);  // (no initial guess for an iterative solver)
      if (!poiseuille_.solve(B.col(j), xc, &sum.linear_iterations, e)) return false;
      X.col(j) = xc;
    }
    return true;
  });
}

// The cavitation index, the fluxes and mass balance, the properties and
// gradients per cell, the status.
void ReynoldsSolve::outputs() {
  FilmSummary& sum = S_.summary;
  S_.theta = theta_;
  S_.cavitated.assign(cells(), 0);
  for (int c : D_.cell_of)
    if (theta_[c] < 1 - 1e-12) { S_.cavitated[c] = 1; ++sum.cavitated_cells; }
  sum.residual = film::film_mass_balance(pr_, D_, table_, FilmState{x_, rho_, theta_}, S_);
  film::cell_properties(pr_, D_, S_);
  film::pressure_gradients(pr_, D_, S_);
  sum.status = converged_ ? SolveStatus::Converged : SolveStatus::NotConverged;
  if (!converged_ && sum.message.empty()) {
    char m[160];
    std::snprintf(m, sizeof m, "density iteration stopped after %d iterations, last change %.3g Pa", sum.picard_iterations, change_);
    sum.message = m;
  }
  sum.wall_time_s = seconds_since(t0_);
}

FilmSolution solve_film_impl(const FilmProblem& pr, const FilmOptions& o, const ResponseModes& modes) {
  return ReynoldsSolve(pr, o, modes).run();
}

}  // namespace

// Non-convergence and bad states are statuses, not exceptions: anything thrown
// below (a fluid law handed a non-finite pressure, say) becomes a summary.
FilmSolution solve_film(const FilmProblem& pr, const FilmOptions& o, const std::vector<std::vector<double>>* modes,
                        const std::vector<std::vector<double>>* gap_modes) {
  try {
    if (o.cavitation == CavitationModel::SwiftStieber && o.IsValid(nullptr) && pr.check().empty())
      return cavitation::solve_swift_stieber(pr, o, modes, gap_modes);
    return solve_film_impl(pr, o, ResponseModes{modes, gap_modes});
  } catch (const std::exception& e) {
    FilmSolution S;
    S.summary.status = SolveStatus::NotConverged;
    S.summary.message = std::string("film solve aborted: ") + e.what();
    return S;
  }
}

}  // namespace egm
