// Average-flow Reynolds solver: see egm/film.hpp for the equation and method
// (docs/model.md §4), cavitation/ for the cavitation models (§5).
#include <Eigen/Sparse>
#include <Eigen/UmfPackSupport>
#include <malloc.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>

#include "cavitation/jfo.hpp"
#include "cavitation/swift_stieber.hpp"
#include "egm/film.hpp"
#include "film/discretization.hpp"
#include "film/kirchhoff_table.hpp"
#include "film/linear_solvers.hpp"
#include "film/stopwatch.hpp"

namespace egm {

using cavitation::JfoResult;
using cavitation::JfoSolver;
using cavitation::solve_swift_stieber;
using film::BoundaryFace;
using film::CellCoef;
using film::cached_cholmod;
using film::cached_table;
using film::Clock;
using film::discretize;
using film::Discretization;
using film::InteriorFace;
using film::LinearSolver;
using film::make_solver;
using film::pattern_key;
using film::PsiTable;
using film::SpMat;
using film::seconds_since;

namespace {

// B -> X with X = J^-1 B (the columns of B solved together) for a kept
// Jacobian J; false on failure (err says why)
using LinearSolve = std::function<bool(const Eigen::MatrixXd& B, Eigen::MatrixXd& X, std::string* err)>;

// The Newton and Schur work arrays of the cavitation solver are tens of MB,
// allocated and freed at every iteration; with glibc's defaults each one is a
// fresh mmap whose pages the kernel zeroes (measured: a third of a JFO
// evaluation's time in the kernel). Keep such blocks in the heap for reuse.
const bool kMallocTuned = [] {
  mallopt(M_MMAP_THRESHOLD, 512 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 1024 * 1024 * 1024);
  return true;
}();

// Beyond this the film solution is not physical (the gap has closed): 10 kbar.
constexpr double kMaxFilmPressure_Pa = 1e9;

}  // namespace

// (solve_film_impl: the solve itself; solve_film turns exceptions into statuses)
FilmSolution solve_film_impl(const FilmProblem& pr, const FilmOptions& o, const std::vector<std::vector<double>>* modes,
                             const std::vector<std::vector<double>>* gap_modes);

// Non-convergence and bad states are statuses, not exceptions: anything thrown
// below (a fluid law handed a non-finite pressure, say) becomes a summary.
FilmSolution solve_film(const FilmProblem& pr, const FilmOptions& o, const std::vector<std::vector<double>>* modes,
                        const std::vector<std::vector<double>>* gap_modes) {
  try {
    if (o.cavitation == CavitationModel::SwiftStieber && o.IsValid(nullptr) && pr.check().empty())
      return solve_swift_stieber(pr, o, modes, gap_modes);
    return solve_film_impl(pr, o, modes, gap_modes);
  } catch (const std::exception& e) {
    FilmSolution S;
    S.summary.status = SolveStatus::NotConverged;
    S.summary.message = std::string("film solve aborted: ") + e.what();
    return S;
  }
}

FilmSolution solve_film_impl(const FilmProblem& pr, const FilmOptions& o, const std::vector<std::vector<double>>* modes,
                             const std::vector<std::vector<double>>* gap_modes) {
  const auto t0 = Clock::now();
  FilmSolution S;
  FilmSummary& sum = S.summary;
  std::string err;
  if (!o.IsValid(&err)) { sum.message = "options: " + err; return S; }
  err = pr.check();
  if (!err.empty()) { sum.message = "problem: " + err; return S; }
  const StructuredGrid& G = *pr.grid;
  const int nx = G.n_xi();

  Discretization D = discretize(pr, o, &err);
  if (!err.empty()) { sum.message = err; return S; }
  const int nu = static_cast<int>(D.cell_of.size());
  sum.unknowns = nu;
  // Pressures everywhere: Dirichlet cells carry their patch value.
  S.p_pa.assign(G.cells(), 0.0);
  double p_max = 0, p_min = std::numeric_limits<double>::infinity();
  for (double p : pr.patch_pressure_pa) { p_max = std::max(p_max, p); p_min = std::min(p_min, p); }
  for (double p : pr.edge_xi_hi_pressure_pa) if (std::isfinite(p)) { p_max = std::max(p_max, p); p_min = std::min(p_min, p); }
  if (!std::isfinite(p_min)) p_min = 0;
  for (int c = 0; c < G.cells(); ++c)
    S.p_pa[c] = pr.cell_patch[c] >= 0 ? pr.patch_pressure_pa[pr.cell_patch[c]] : p_min;
  if (nu == 0) { sum.status = SolveStatus::Converged; sum.message = "no film cells"; return S; }
  if (D.bnd.empty()) {
    sum.message = "no Dirichlet boundary: pressure level undetermined";
    return S;
  }

  // The Poiseuille matrix (it depends on h only: Kirchhoff transform),
  // assembled and factorised when first needed: a warm-started JFO solve with
  // its exact responses never uses it (a sixth of its time, and the cached
  // factor's memory).
  SpMat A;  // (declared first, so that it outlives the solver: UMFPACK and CG keep a reference to it)
  std::shared_ptr<LinearSolver> solver;
  bool factored = false;
  auto factor = [&](std::string* e) {
    if (factored) return true;
    const auto tf = Clock::now();
    std::vector<Eigen::Triplet<double>> trip;
    trip.reserve(nu + 2 * D.inner.size());
    std::vector<double> diag(nu, 0.0);
    for (const InteriorFace& f : D.inner) {
      const int a = D.unknown[f.P], b = D.unknown[f.N];
      diag[a] += f.a;
      diag[b] += f.a;
      // lower triangle only for CHOLMOD; full for the others
      if (o.linear_solver == LinearSolverKind::Cholmod) trip.emplace_back(std::max(a, b), std::min(a, b), -f.a);
      else { trip.emplace_back(a, b, -f.a); trip.emplace_back(b, a, -f.a); }
    }
    for (const BoundaryFace& f : D.bnd) diag[D.unknown[f.P]] += f.a;
    for (int u = 0; u < nu; ++u) trip.emplace_back(u, u, diag[u]);
    A.resize(nu, nu);
    A.setFromTriplets(trip.begin(), trip.end());
    sum.assembly_time_in_seconds = seconds_since(tf);
    if (o.linear_solver == LinearSolverKind::Cholmod) solver = cached_cholmod(pattern_key(D));
    else solver = make_solver(o);
    const auto tfac = Clock::now();
    if (!solver->factor(A, e)) return false;
    factored = true;
    sum.factorization_time_in_seconds = seconds_since(tfac);
    return true;
  };

  const double T = pr.temperature_k;
  PsiTable table = cached_table(pr.fluid, T, std::max(2 * p_max, p_max + 2e7));
  std::vector<double> rho(G.cells());
  for (int c = 0; c < G.cells(); ++c) rho[c] = pr.fluid.density_kg_per_m3(std::max(S.p_pa[c], 0.0), pr.cell_temperature_k(c));
  const double p_scale = std::max(p_max - std::min(p_min, p_max), 1e5);
  const bool constant = pr.fluid.kind == FluidKind::Constant && !std::isfinite(pr.fluid.constant_bulk_modulus_pa);

  Eigen::VectorXd b(nu), x, x_first;
  double change = 0, prev_change = 0, relax = 1.0;
  auto change_grew = [](double now, double before) { return before > 0 && now > 0.7 * before; };
  bool converged = false;
  const auto ts = Clock::now();
  // JFO warm start from a previous solution's pressure and film fraction:
  // the Newton iteration starts there, without the full-film solve.
  const bool warm = o.cavitation == CavitationModel::MassConserving &&
                    pr.initial_pressure_pa.size() == static_cast<std::size_t>(G.cells()) &&
                    pr.initial_theta.size() == static_cast<std::size_t>(G.cells()) &&
                    std::all_of(D.cell_of.begin(), D.cell_of.end(), [&](int c) { return std::isfinite(pr.initial_pressure_pa[c]); });
  if (warm) {
    double p_top = 0;
    for (int c : D.cell_of) p_top = std::max(p_top, pr.initial_pressure_pa[c]);
    if (p_top > table.p_hi()) table.build(pr.fluid, T, 2 * p_top);
    x.resize(nu);
    for (int u = 0; u < nu; ++u) {
      const int c = D.cell_of[u];
      S.p_pa[c] = pr.initial_pressure_pa[c];
      x[u] = table.psi(S.p_pa[c]);
      rho[c] = pr.fluid.density_kg_per_m3(std::max(S.p_pa[c], 0.0), pr.cell_temperature_k(c));
    }
    converged = true;
  }
  for (int it = 0; !warm && it < o.max_picard_iterations; ++it) {
    sum.picard_iterations = it + 1;
    b.setZero();
    for (const InteriorFace& f : D.inner) {
      const double m = 0.5 * (rho[f.P] + rho[f.N]) * f.couette;
      b[D.unknown[f.P]] -= m;
      b[D.unknown[f.N]] += m;
    }
    for (const BoundaryFace& f : D.bnd) {
      const int u = D.unknown[f.P];
      b[u] += f.a * table.psi(f.p_face) - rho[f.P] * f.couette;
    }
    for (int u = 0; u < nu; ++u) b[u] -= rho[D.cell_of[u]] * D.squeeze[u];
    if (!factor(&err) || !solver->solve(b, x, &sum.linear_iterations, &err)) {
      sum.status = SolveStatus::LinearSolverFailed;
      sum.message = err;
      sum.wall_time_in_seconds = seconds_since(t0);
      return S;
    }
    const double last_change = change;
    change = 0;
    double p_top = 0;
    // Under-relax the density when the iteration stops contracting (strong
    // hydrodynamic pressures at small gaps amplify density changes).
    if (it > 1 && change_grew(last_change, prev_change)) relax = std::max(0.05, 0.5 * relax);
    prev_change = last_change;
    for (int u = 0; u < nu; ++u) {
      const int c = D.cell_of[u];
      const double p = table.p(x[u]);
      change = std::max(change, std::abs(p - S.p_pa[c]));
      S.p_pa[c] = p;
      p_top = std::max(p_top, p);
      rho[c] += relax * (pr.fluid.density_kg_per_m3(std::max(p, 0.0), pr.cell_temperature_k(c)) - rho[c]);
    }
    if (!std::isfinite(p_top) || p_top > kMaxFilmPressure_Pa) {
      // Picard diverging: restart Newton (below) from the first iterate, or,
      // if the very first solve diverged, from the lowest patch pressure.
      if (x_first.size() == x.size()) x = x_first;
      else x.setConstant(table.psi(p_min));
      for (int u = 0; u < nu; ++u) {
        const int c = D.cell_of[u];
        S.p_pa[c] = table.p(x[u]);
        rho[c] = pr.fluid.density_kg_per_m3(std::max(S.p_pa[c], 0.0), pr.cell_temperature_k(c));
      }
      change = 0;
      break;
    }
    if (it == 0) x_first = x;
    if (p_top > table.p_hi()) {  // hydrodynamic peak beyond the table: widen it and go on
      table.build(pr.fluid, T, 2 * p_top);
      continue;
    }
    if (constant || (it > 0 && change <= o.picard_tolerance * p_scale)) { converged = true; break; }
    // (a stalled iteration goes on to the Newton fallback below)
  }
  if (!converged && !constant && std::isfinite(change)) {
    // The density iteration stalls where the Couette flux's density changes
    // dominate the pressure flow (compressible films of a few hundred nm):
    // Newton on the coupled system, d rho/d Psi = kappa mu, with UMFPACK.
    std::vector<double> psi_d(D.bnd.size());
    for (std::size_t k = 0; k < D.bnd.size(); ++k) psi_d[k] = table.psi(D.bnd[k].p_face);
    auto state = [&](const Eigen::VectorXd& v, std::vector<double>& rh, std::vector<double>& drh) {
      for (int u = 0; u < nu; ++u) {
        const int c = D.cell_of[u];
        const double p = std::max(table.p(v[u]), 0.0);
        const double Tc = pr.cell_temperature_k(c);
        rh[c] = pr.fluid.density_kg_per_m3(p, Tc);
        drh[c] = pr.fluid.compressibility_per_pa(p, Tc) * rh[c] / table.slope_at(p);
      }
    };
    std::vector<double> rh(G.cells()), drh(G.cells());
    for (int c = 0; c < G.cells(); ++c) rh[c] = rho[c];
    auto residual = [&](const Eigen::VectorXd& v, const std::vector<double>& r, Eigen::VectorXd& R) {
      R.setZero(nu);
      for (const InteriorFace& f : D.inner) {
        const int a = D.unknown[f.P], b2 = D.unknown[f.N];
        const double m = f.a * (v[a] - v[b2]) + 0.5 * (r[f.P] + r[f.N]) * f.couette;
        R[a] += m;
        R[b2] -= m;
      }
      for (std::size_t k = 0; k < D.bnd.size(); ++k) {
        const BoundaryFace& f = D.bnd[k];
        R[D.unknown[f.P]] += f.a * (v[D.unknown[f.P]] - psi_d[k]) + r[f.P] * f.couette;
      }
      for (int u = 0; u < nu; ++u) R[u] += r[D.cell_of[u]] * D.squeeze[u];
    };
    double flow = 0;
    for (std::size_t k = 0; k < D.bnd.size(); ++k) flow += std::abs(D.bnd[k].a * (x[D.unknown[D.bnd[k].P]] - psi_d[k]));
    flow = std::max(flow, 1e-300);
    Eigen::UmfPackLU<SpMat> lu;
    std::vector<Eigen::Triplet<double>> jt;
    Eigen::VectorXd R(nu), Rt(nu), xt(nu);
    for (int it = 0; it < o.max_newton_iterations; ++it) {
      state(x, rh, drh);
      residual(x, rh, R);
      if (R.lpNorm<Eigen::Infinity>() <= o.newton_tolerance * flow) { converged = true; break; }
      jt.clear();
      for (const InteriorFace& f : D.inner) {
        const int a = D.unknown[f.P], b2 = D.unknown[f.N];
        const double ja = f.a + 0.5 * f.couette * drh[f.P], jb = -f.a + 0.5 * f.couette * drh[f.N];
        jt.emplace_back(a, a, ja); jt.emplace_back(a, b2, jb);
        jt.emplace_back(b2, a, -ja); jt.emplace_back(b2, b2, -jb);
      }
      for (const BoundaryFace& f : D.bnd) {
        const int a = D.unknown[f.P];
        jt.emplace_back(a, a, f.a + f.couette * drh[f.P]);
      }
      for (int u = 0; u < nu; ++u) jt.emplace_back(u, u, D.squeeze[u] * drh[D.cell_of[u]]);
      SpMat J(nu, nu);
      J.setFromTriplets(jt.begin(), jt.end());
      lu.compute(J);
      if (lu.info() != Eigen::Success) break;
      const Eigen::VectorXd mr = -R;
      const Eigen::VectorXd dx = lu.solve(mr);
      double t = 1;
      const double r0 = R.norm();
      for (int ls = 0; ls < 10; ++ls, t *= 0.5) {
        xt = x + t * dx;
        std::vector<double> rt(rh), dt2(drh);
        state(xt, rt, dt2);
        residual(xt, rt, Rt);
        if (Rt.norm() < r0) break;
      }
      x = xt;
      ++sum.picard_iterations;
    }
    if (!converged) {
      char m[160];
      std::snprintf(m, sizeof m, "density iteration (Picard, then Newton) stopped after %d iterations", sum.picard_iterations);
      sum.message = m;
    }
    double p_top = 0;
    for (int u = 0; u < nu; ++u) {
      const int c = D.cell_of[u];
      S.p_pa[c] = table.p(x[u]);
      p_top = std::max(p_top, S.p_pa[c]);
      rho[c] = pr.fluid.density_kg_per_m3(std::max(S.p_pa[c], 0.0), pr.cell_temperature_k(c));
    }
    if (!std::isfinite(p_top) || p_top > kMaxFilmPressure_Pa) {
      char m[200];
      std::snprintf(m, sizeof m, "film pressure %.3g Pa exceeds %.0e Pa: the gap closes (asperity contact must carry the load)", p_top, kMaxFilmPressure_Pa);
      sum.status = SolveStatus::NotConverged;
      sum.message = m;
      sum.wall_time_in_seconds = seconds_since(t0);
      return S;
    }
  }
  std::vector<double> theta(G.cells(), 1.0);
  // The linear responses of the converged film to the squeeze and gap modes
  // (the implicit step's Jacobian), by `solve` with the Jacobian of the
  // solution's equations: the full-film system's, or with JFO the
  // complementarity system's at the solution's cavity set (dp = 0 in the
  // cavity, where theta takes the change; the full-film system instead lets
  // those cells' pressures move, and the stiffness of a cavitating film was
  // then off by enough to cost the period-map Newton a march period).
  bool responses_done = false, responses_failed = false;
  auto responses = [&](const LinearSolve& solve) {
    responses_done = true;
    S.squeeze_response_pa.clear();
    S.gap_response_pa.clear();
    const std::size_t n_sq = modes ? modes->size() : 0, n_gap = gap_modes ? gap_modes->size() : 0;
    for (std::size_t k = 0; k < n_sq + n_gap; ++k)
      if ((k < n_sq ? (*modes)[k] : (*gap_modes)[k - n_sq]).size() != static_cast<std::size_t>(G.cells())) {
        sum.status = SolveStatus::InvalidInput;
        responses_failed = true;
        sum.message = k < n_sq ? "squeeze mode has the wrong size" : "gap mode has the wrong size";
        return;
      }
    if (n_sq + n_gap == 0) return;
    // All right-hand sides first, then one solve of them together (the
    // factors are read once per block of columns, not once per column).
    Eigen::MatrixXd B(nu, static_cast<Eigen::Index>(n_sq + n_gap)), X;
    // squeeze modes: the squeeze term's change
    for (std::size_t k = 0; k < n_sq; ++k) {
      const auto& mode = (*modes)[k];
      for (int u = 0; u < nu; ++u) {
        const int c = D.cell_of[u];
        B(u, k) = -rho[c] * D.coef[c].phic * mode[c] * D.area[u] * theta[c];
      }
    }
    // gap modes: d(residual)/dh . mode, from the face and cell coefficient
    // derivatives; A dPsi = -that
    Eigen::VectorXd r(nu);
    for (std::size_t k = 0; k < n_gap; ++k) {
      const auto& mode = (*gap_modes)[k];
      r.setZero();
      for (const InteriorFace& f : D.inner) {
        const CellCoef &P = D.coef[f.P], &N = D.coef[f.N];
        const double wP = f.dP / P.k, wN = f.dN / N.k, W = wP + wN;
        const double dkP = P.dk * mode[f.P], dkN = N.dk * mode[f.N];
        const double da = f.a * f.a / f.L * (f.dP / (P.k * P.k) * dkP + f.dN / (N.k * N.k) * dkN);
        const double htf = (wP * P.ht + wN * N.ht) / W;
        const double dwP = -f.dP / (P.k * P.k) * dkP, dwN = -f.dN / (N.k * N.k) * dkN;
        const double dht = (wP * P.dht * mode[f.P] + wN * N.dht * mode[f.N] + dwP * (P.ht - htf) + dwN * (N.ht - htf)) / W;
        const int a = D.unknown[f.P], bn = D.unknown[f.N];
        const double th = f.couette >= 0 ? theta[f.P] : theta[f.N];
        const double m = da * (x[a] - x[bn]) + 0.5 * (rho[f.P] + rho[f.N]) * 0.5 * f.un * f.L * dht * th;
        r[a] += m;
        r[bn] -= m;
      }
      for (const BoundaryFace& f : D.bnd) {
        const CellCoef& P = D.coef[f.P];
        const int a = D.unknown[f.P];
        const double da = f.L * P.dk * mode[f.P] / f.dP;
        const double th = f.couette >= 0 ? theta[f.P] : 1.0;
        r[a] += da * (x[a] - table.psi(f.p_face)) + rho[f.P] * 0.5 * f.un * f.L * P.dht * mode[f.P] * th;
      }
      for (int u = 0; u < nu; ++u) {
        const int c = D.cell_of[u];
        const double dh = pr.dhdt_m_per_s.empty() ? 0.0 : pr.dhdt_m_per_s[c];
        r[u] += rho[c] * D.coef[c].dphic * mode[c] * dh * D.area[u] * theta[c];
      }
      B.col(static_cast<Eigen::Index>(n_sq + k)) = -r;
    }
    if (!solve(B, X, &err)) {
      sum.status = SolveStatus::LinearSolverFailed;
      responses_failed = true;
      sum.message = err;
      return;
    }
    std::vector<double> mu_over_rho(nu);  // dp/dPsi per unknown
    for (int u = 0; u < nu; ++u) mu_over_rho[u] = 1.0 / table.slope_at(table.p(x[u]));
    for (std::size_t k = 0; k < n_sq + n_gap; ++k) {
      std::vector<double> dp(G.cells(), 0.0);
      for (int u = 0; u < nu; ++u) {
        const int c = D.cell_of[u];
        if (theta[c] < 1 - 1e-12) continue;  // cavity: p held at p_cav
        dp[c] = X(u, static_cast<Eigen::Index>(k)) * mu_over_rho[u];
      }
      (k < n_sq ? S.squeeze_response_pa : S.gap_response_pa).push_back(std::move(dp));
    }
  };
  if (converged && o.cavitation == CavitationModel::MassConserving) {
    const bool exact = (modes || gap_modes) && o.jfo_exact_responses;
    JfoResult jr;
    {
      JfoSolver jfo(pr, D, table, o, rho, x, theta);
      jr = jfo.solve(exact);
      if (jr.converged && exact)
        responses([&](const Eigen::MatrixXd& B, Eigen::MatrixXd& X, std::string* e) { return jfo.solve_linearised(B, X, e); });
    }
    if (!jr.converged && warm) {  // retry from the full-film solution
      FilmProblem cold = pr;
      cold.initial_pressure_pa.clear();
      FilmSolution retry = solve_film_impl(cold, o, modes, gap_modes);
      retry.summary.wall_time_in_seconds = seconds_since(t0);
      return retry;
    }
    if (jr.converged) {
      // A peak beyond the Kirchhoff table (linear beyond its end, where
      // Psi is not) is solved again from this solution with the table
      // widened to it (as the full-film iteration does).
      double p_top = 0;
      for (int u = 0; u < nu; ++u) p_top = std::max(p_top, table.p(x[u]));
      if (p_top > table.p_hi() && p_top <= kMaxFilmPressure_Pa) {
        FilmProblem again = pr;
        again.initial_theta = theta;
        again.initial_pressure_pa.assign(G.cells(), 0.0);
        for (int u = 0; u < nu; ++u) again.initial_pressure_pa[D.cell_of[u]] = table.p(x[u]);
        FilmSolution widened = solve_film_impl(again, o, modes, gap_modes);
        widened.summary.wall_time_in_seconds = seconds_since(t0);
        return widened;
      }
    }
    sum.newton_iterations = jr.iterations;
    sum.jfo_row_updates = jr.row_updates;
    if (!jr.converged) { converged = false; sum.message = jr.message; }
    for (int u = 0; u < nu; ++u) S.p_pa[D.cell_of[u]] = table.p(x[u]);
  }
  if ((modes || gap_modes) && converged && !responses_done)
    responses([&](const Eigen::MatrixXd& B, Eigen::MatrixXd& X, std::string* e) {
      if (!factor(e)) return false;
      X.resize(B.rows(), B.cols());
      Eigen::VectorXd xc;
      for (Eigen::Index j = 0; j < B.cols(); ++j) {
        xc.resize(0);  // (no initial guess for an iterative solver)
        if (!solver->solve(B.col(j), xc, &sum.linear_iterations, e)) return false;
        X.col(j) = xc;
      }
      return true;
    });
  if (responses_failed) return S;
  sum.solve_time_in_seconds = seconds_since(ts);
  S.theta = theta;
  S.cavitated.assign(G.cells(), 0);
  for (int c : D.cell_of)
    if (theta[c] < 1 - 1e-12) { S.cavitated[c] = 1; ++sum.cavitated_cells; }

  // Fluxes, squeeze and the discrete mass balance with the final density and
  // film fraction (Couette flux carries theta from the upstream cell).
  S.patch_mass_flow_kg_per_s.assign(pr.patch_pressure_pa.size(), 0.0);
  S.patch_volume_flow_m3_per_s.assign(pr.patch_pressure_pa.size(), 0.0);
  S.patch_pressure_flow_w.assign(pr.patch_pressure_pa.size(), 0.0);
  std::vector<double> imbalance(nu, 0.0);
  S.face_mass_flow_kg_per_s.assign(4 * static_cast<std::size_t>(G.cells()), 0.0);
  S.poiseuille_dissipation_w.assign(G.cells(), 0.0);
  S.cell_squeeze_mass_kg_per_s.assign(G.cells(), 0.0);
  double scale = 0;
  for (const InteriorFace& f : D.inner) {
    const int a = D.unknown[f.P], bb = D.unknown[f.N];
    const double th = f.couette >= 0 ? theta[f.P] : theta[f.N];
    const double mp = f.a * (x[a] - x[bb]);
    const double m = mp + 0.5 * (rho[f.P] + rho[f.N]) * f.couette * th;
    imbalance[a] += m;
    imbalance[bb] -= m;
    S.face_mass_flow_kg_per_s[4 * static_cast<std::size_t>(f.P) + f.sP] += m;
    S.face_mass_flow_kg_per_s[4 * static_cast<std::size_t>(f.N) + f.sN] -= m;
    const double w = mp / (0.5 * (rho[f.P] + rho[f.N])) * (S.p_pa[f.P] - S.p_pa[f.N]);  // Q_pressure dp >= 0
    S.poiseuille_dissipation_w[f.P] += 0.5 * w;
    S.poiseuille_dissipation_w[f.N] += 0.5 * w;
  }
  for (const BoundaryFace& f : D.bnd) {
    const int u = D.unknown[f.P];
    const double mp = f.a * (x[u] - table.psi(f.p_face));
    const double m = mp + rho[f.P] * f.couette * (f.couette >= 0 ? theta[f.P] : 1.0);
    S.face_mass_flow_kg_per_s[4 * static_cast<std::size_t>(f.P) + f.sP] += m;
    S.poiseuille_dissipation_w[f.P] += mp / rho[f.P] * (S.p_pa[f.P] - f.p_face);
    imbalance[u] += m;
    S.patch_mass_flow_kg_per_s[f.patch] += m;
    S.patch_volume_flow_m3_per_s[f.patch] += m / rho[f.P];
    S.patch_pressure_flow_w[f.patch] += f.p_face * m / rho[f.P];
    scale += std::abs(m);
  }
  double sq_scale = 0;
  for (int u = 0; u < nu; ++u) {
    const double m = rho[D.cell_of[u]] * D.squeeze[u] * theta[D.cell_of[u]];
    imbalance[u] += m;
    S.cell_squeeze_mass_kg_per_s[D.cell_of[u]] = m;
    S.squeeze_mass_rate_kg_per_s += m;
    sq_scale += std::abs(m);
  }
  double net = S.squeeze_mass_rate_kg_per_s;
  for (double m : S.patch_mass_flow_kg_per_s) net += m;
  S.net_mass_error_kg_per_s = net;
  const double flow_scale = std::max(0.5 * scale + sq_scale, 1e-300);
  double rmax = 0;
  for (double r : imbalance) rmax = std::max(rmax, std::abs(r));
  sum.residual = rmax / flow_scale;

  // Properties and pressure gradient per film cell.
  S.rho_kg_per_m3.assign(G.cells(), 0.0);
  S.mu_pa_s.assign(G.cells(), 0.0);
  {
    // (a patch's cells share its pressure and temperature: the laws are
    // evaluated once per run of cells in the same state)
    // (the viscosity law's temperature part: the discretisation's for the
    // film cells with a temperature field, else once per temperature)
    const std::vector<double>* part = D.temperature ? &D.temperature->viscosity_part : nullptr;
    double last_p = std::numeric_limits<double>::quiet_NaN(), last_T = last_p, rho_c = 0, mu_c = 0;
    double part_T = last_p, part_at_T = 0;
    for (int c = 0; c < G.cells(); ++c) {
      const double p = std::max(S.p_pa[c], 0.0);
      const double Tc = pr.cell_temperature_k(c);
      if (!(p == last_p && Tc == last_T)) {
        rho_c = pr.fluid.density_kg_per_m3(p, Tc);
        double part_c;
        if (part && D.unknown[c] >= 0) {
          part_c = (*part)[D.unknown[c]];
        } else {
          if (!(Tc == part_T)) { part_at_T = pr.fluid.viscosity_temperature_part(Tc); part_T = Tc; }
          part_c = part_at_T;
        }
        mu_c = pr.fluid.viscosity_from_parts(p, rho_c, part_c);
        last_p = p;
        last_T = Tc;
      }
      S.rho_kg_per_m3[c] = rho_c;
      S.mu_pa_s[c] = mu_c;
    }
  }
  S.dpdxi_pa_per_m.assign(G.cells(), 0.0);
  S.dpdeta_pa_per_m.assign(G.cells(), 0.0);
  {
    // face pressure towards neighbour: film -> linear interpolation, Dirichlet -> its value, wall -> own
    auto face_p = [&](int c, int N, int edge_label, double dP, double dN, double p_override) {
      if (N >= 0 && pr.cell_patch[N] == kFilmCell) return S.p_pa[c] + (S.p_pa[N] - S.p_pa[c]) * dP / (dP + dN);
      const int label = N >= 0 ? pr.cell_patch[N] : edge_label;
      if (label == kWallCell) return S.p_pa[c];
      return std::isnan(p_override) ? pr.patch_pressure_pa[label] : p_override;
    };
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (int c : D.cell_of) {
      const int i = c % nx, j = c / nx;
      const double dxi = G.d_xi(i);
      const double plo = i > 0 ? face_p(c, c - 1, 0, 0.5 * dxi, 0.5 * G.d_xi(i - 1), nan)
                               : face_p(c, -1, pr.edge_xi_lo[j], 0, 0, nan);
      const double phi = i < nx - 1 ? face_p(c, c + 1, 0, 0.5 * dxi, 0.5 * G.d_xi(i + 1), nan)
                                    : face_p(c, -1, pr.edge_xi_hi[j], 0, 0,
                                             pr.edge_xi_hi_pressure_pa.empty() ? nan : pr.edge_xi_hi_pressure_pa[j]);
      const int Nlo = G.neighbour(c, 2), Nhi = G.neighbour(c, 3);
      const double qlo = face_p(c, Nlo, Nlo < 0 ? pr.edge_eta_lo[i] : 0, 0.5, 0.5, nan);
      const double qhi = face_p(c, Nhi, Nhi < 0 ? pr.edge_eta_hi[i] : 0, 0.5, 0.5, nan);
      S.dpdxi_pa_per_m[c] = (phi - plo) / dxi;
      S.dpdeta_pa_per_m[c] = (qhi - qlo) / G.eta_spacing(i);
    }
  }
  sum.status = converged ? SolveStatus::Converged : SolveStatus::NotConverged;
  if (!converged && sum.message.empty()) {
    char m[160];
    std::snprintf(m, sizeof m, "density iteration stopped after %d iterations, last change %.3g Pa", sum.picard_iterations, change);
    sum.message = m;
  }
  sum.wall_time_in_seconds = seconds_since(t0);
  return S;
}

}  // namespace egm
