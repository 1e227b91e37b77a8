// Verification of the film solver (egm/film.hpp; docs/model.md §4, §7, §8) on
// canonical lubrication problems with closed-form solutions, a refinement
// study, and consistency checks between solvers and models.
//
// Every problem goes through the public API: FilmProblem::all_film, then
// patches and edges. A 1-D problem is a Cartesian grid with n_eta = 1, width
// 1 m and wall eta edges, so forces are per unit width.
#include "egm/film.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

namespace {

using egm::FilmOptions;
using egm::FilmProblem;
using egm::FilmSolution;
using egm::Fluid;
using egm::FluidKind;
using egm::LinearSolverKind;
using egm::SolveStatus;
using egm::StructuredGrid;

constexpr double kPi = std::numbers::pi;
constexpr double kAmbient_Pa = 1e5;  // absolute pressure of the Dirichlet edges

FilmOptions smooth_options() {
  FilmOptions o;
  o.flow_factors = false;
  return o;
}

// Observed order of convergence between two grids refined by `ratio`.
double observed_order(double e_coarse, double e_fine, double ratio = 2.0) {
  return std::log(e_coarse / e_fine) / std::log(ratio);
}

// Golden-section maximisation of a unimodal f on [a, b] to |b - a| < tol.
double golden_max(const std::function<double(double)>& f, double a, double b, double tol) {
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = f(c), fd = f(d);
  while (b - a > tol) {
    if (fc > fd) { b = d; d = c; fd = fc; c = b - g * (b - a); fc = f(c); }
    else { a = c; c = d; fc = fd; d = a + g * (b - a); fd = f(d); }
  }
  return 0.5 * (a + b);
}

// ============================================================ 1. plane slider
//
// Fixed-incline slider, infinitely wide: h(x) = h_i - (h_i - h_o) x / L,
// surface 1 moving with U in +x (into the converging gap), p = p_a at x = 0, L.
// Closed forms (Hamrock, Schmid & Jacobson, Fundamentals of Fluid Film
// Lubrication, 2nd ed., Ch. 8, fixed-incline-pad slider bearing; also
// Cameron, The Principles of Lubrication, Ch. 5), K = h_i / h_o, s = (h_i - h_o)/L:
//   p(x) - p_a = (6 mu U / s) [ (1/h - 1/h_i) - (h_m/2)(1/h^2 - 1/h_i^2) ],  h_m = 2 h_i h_o / (h_i + h_o)
//   W'  = 6 mu U L^2 / ((K-1)^2 h_o^2) [ ln K - 2 (K-1)/(K+1) ]
//   F'  = mu U L / h_o [ 4 ln K / (K-1) - 6 / (K+1) ]   (shear force on the moving surface)
// The optimum K (maximum W' at fixed h_o) is 2.1889 (Hamrock: "K ~ 2.2").
struct SliderData {
  double mu = 0.05, U = 5.0, L = 0.05, h_o = 20e-6;
};

double slider_load_exact(const SliderData& d, double K) {
  return 6 * d.mu * d.U * d.L * d.L / ((K - 1) * (K - 1) * d.h_o * d.h_o) *
         (std::log(K) - 2 * (K - 1) / (K + 1));
}
double slider_friction_exact(const SliderData& d, double K) {
  return d.mu * d.U * d.L / d.h_o * (4 * std::log(K) / (K - 1) - 6 / (K + 1));
}
double slider_pressure_exact(const SliderData& d, double K, double x) {
  const double h_i = K * d.h_o, s = (h_i - d.h_o) / d.L, h = h_i - s * x;
  const double h_m = 2 * h_i * d.h_o / (h_i + d.h_o);
  return 6 * d.mu * d.U / s * ((1 / h - 1 / h_i) - 0.5 * h_m * (1 / (h * h) - 1 / (h_i * h_i)));
}

struct SliderResult {
  double load = 0, friction = 0, power = 0, p_err_max = 0, p_gauge_max = 0, p_gauge_min = 0;
  SolveStatus status = SolveStatus::InvalidInput;
};

SliderResult solve_slider(const SliderData& d, double K, int n, double U_sign = 1.0,
                          const FilmOptions& o = smooth_options()) {
  const StructuredGrid g = StructuredGrid::cartesian(0, d.L, n, 0, 1, 1);
  FilmProblem pr = FilmProblem::all_film(g, Fluid::constant(850, d.mu), d.h_o);
  pr.patch_pressure_pa = {kAmbient_Pa};
  pr.edge_xi_lo = {0};
  pr.edge_xi_hi = {0};
  const double h_i = K * d.h_o;
  pr.u_xi_m_per_s.assign(n, U_sign * d.U);
  for (int i = 0; i < n; ++i) pr.h_m[i] = h_i - (h_i - d.h_o) * g.xi_c(i) / d.L;
  const FilmSolution s = egm::solve_film(pr, o);
  SliderResult r;
  r.status = s.summary.status;
  r.load = egm::film_force(pr, s, kAmbient_Pa).force_n;
  const egm::ShearField sh = egm::film_shear(pr, s, o);
  for (int i = 0; i < n; ++i) {
    r.friction -= sh.tau_xi_pa[i] * g.area(i);  // force on the moving surface opposes U
    const double pg = s.p_pa[i] - kAmbient_Pa;
    r.p_gauge_max = std::max(r.p_gauge_max, pg);
    r.p_gauge_min = std::min(r.p_gauge_min, pg);
    r.p_err_max = std::max(r.p_err_max, std::abs(pg - U_sign * slider_pressure_exact(d, K, g.xi_c(i))));
  }
  r.power = sh.power_loss_w;
  return r;
}

TEST(FilmVerificationSlider, LoadFrictionAndPressureMatchClosedForm) {
  const SliderData d;
  constexpr int kCells = 400;
  // Second-order scheme; at 400 cells the largest measured error is 1.7e-4
  // (peak pressure, K = 4): tolerance 3e-4 of the closed-form load, friction
  // and peak pressure.
  constexpr double kRelTol = 3e-4;
  for (double K : {1.5, 2.2, 4.0}) {
    const SliderResult r = solve_slider(d, K, kCells);
    ASSERT_EQ(r.status, SolveStatus::Converged);
    const double W = slider_load_exact(d, K), F = slider_friction_exact(d, K);
    double p_peak = 0;  // closed-form peak, sampled finely
    for (int k = 0; k <= 20000; ++k) p_peak = std::max(p_peak, slider_pressure_exact(d, K, d.L * k / 20000.0));
    std::printf("[slider K=%.1f, %d cells] load rel err %.3e, friction rel err %.3e, max |p err|/p_peak %.3e\n", K,
                kCells, r.load / W - 1, r.friction / F - 1, r.p_err_max / p_peak);
    EXPECT_NEAR(r.load / W, 1.0, kRelTol) << "K=" << K;
    EXPECT_NEAR(r.friction / F, 1.0, kRelTol) << "K=" << K;
    EXPECT_LT(r.p_err_max / p_peak, kRelTol) << "K=" << K;
    // Shear power of the moving surface against the closed-form friction x U (docs/model.md §8).
    EXPECT_NEAR(r.power / (F * d.U), 1.0, kRelTol) << "K=" << K;
  }
}

TEST(FilmVerificationSlider, OptimumInclinationFromSweep) {
  const SliderData d;
  // Independent optimum of the closed form (golden section), Hamrock's K ~ 2.2.
  const double K_exact = golden_max([&](double K) { return slider_load_exact(d, K); }, 1.2, 4.0, 1e-9);
  EXPECT_NEAR(K_exact, 2.189, 1e-3);
  constexpr int kCells = 100;
  constexpr double kStep = 0.01;  // sweep resolution in K
  double best_K = 0, best_W = -1;
  for (double K = 1.5; K <= 3.0 + 1e-12; K += kStep) {
    const SliderResult r = solve_slider(d, K, kCells);
    ASSERT_EQ(r.status, SolveStatus::Converged);
    if (r.load > best_W) { best_W = r.load; best_K = K; }
  }
  std::printf("[slider optimum] sweep K* = %.3f (closed form %.4f), W'* rel err %.3e\n", best_K, K_exact,
              best_W / slider_load_exact(d, K_exact) - 1);
  // The discretisation error (-2e-4 at 100 cells) varies slowly with K, so the
  // discrete argmax is the closed-form one to within one sweep step, and the
  // maximum load within 1e-3 (the load changes by < 1e-5 over one step).
  EXPECT_NEAR(best_K, K_exact, kStep);
  EXPECT_NEAR(best_W / slider_load_exact(d, K_exact), 1.0, 1e-3);
}

// Pressure builds only when the moving surface drags fluid into the
// converging gap; reversing U (a diverging gap in the direction of motion)
// gives the mirror image: sub-ambient everywhere, the same magnitude.
TEST(FilmVerificationSlider, PressureSignFollowsWedgeDirection) {
  const SliderData d;
  const SliderResult fwd = solve_slider(d, 2.2, 100, +1.0);
  const SliderResult rev = solve_slider(d, 2.2, 100, -1.0);
  ASSERT_EQ(fwd.status, SolveStatus::Converged);
  ASSERT_EQ(rev.status, SolveStatus::Converged);
  EXPECT_GT(fwd.load, 0);
  EXPECT_GE(fwd.p_gauge_min, 0);           // no cell below ambient
  EXPECT_LT(rev.load, 0);
  EXPECT_LE(rev.p_gauge_max, 0);           // no cell above ambient
  // linear problem: exact antisymmetry, 1e-10 of the load (round-off of Psi = rho p / mu at 1 bar)
  EXPECT_NEAR(rev.load / fwd.load, -1.0, 1e-10);
  // no motion: no pressure
  SliderData still = d;
  still.U = 0;
  const SliderResult zero = solve_slider(still, 2.2, 100);
  EXPECT_LT(std::abs(zero.load), 1e-9 * fwd.load);
}

// =========================================================== 2. Rayleigh step
//
// Infinitely wide parallel-step (Rayleigh) bearing: inlet land B1 with gap h1,
// outlet land B2 = L - B1 with gap h2 < h1, U into the step. Pressure is
// linear on each land with the step pressure (flow continuity at the step;
// Hamrock, Fundamentals of Fluid Film Lubrication, Ch. 8, parallel-step slider
// bearing; Rayleigh 1918):
//   p_s - p_a = 6 mu U (h1 - h2) / (h1^3 / B1 + h2^3 / B2),   W' = (p_s - p_a) L / 2.
// Optimum at fixed h2, L (maximise over H = h1/h2 and b = B1/L): b = H^1.5/(1 + H^1.5),
// 2 H^1.5 - 3 H^0.5 - 1 = 0 -> H = 1 + sqrt(3)/2 = 1.866, b = 0.718, W' h2^2/(mu U L^2) = 0.2063.
struct StepData {
  double mu = 0.05, U = 5.0, L = 0.02, h2 = 20e-6;
};
double step_load_exact(const StepData& d, double H, double b) {
  const double h1 = H * d.h2, B1 = b * d.L, B2 = d.L - B1;
  return 0.5 * d.L * 6 * d.mu * d.U * (h1 - d.h2) / (h1 * h1 * h1 / B1 + d.h2 * d.h2 * d.h2 / B2);
}
// Step at face k of an n-cell grid (cells 0..k-1 have h1).
double step_load(const StepData& d, double H, int n, int k) {
  const StructuredGrid g = StructuredGrid::cartesian(0, d.L, n, 0, 1, 1);
  FilmProblem pr = FilmProblem::all_film(g, Fluid::constant(850, d.mu), d.h2);
  pr.patch_pressure_pa = {kAmbient_Pa};
  pr.edge_xi_lo = {0};
  pr.edge_xi_hi = {0};
  pr.u_xi_m_per_s.assign(n, d.U);
  for (int i = 0; i < k; ++i) pr.h_m[i] = H * d.h2;
  const FilmSolution s = egm::solve_film(pr, smooth_options());
  EXPECT_EQ(s.summary.status, SolveStatus::Converged);
  return egm::film_force(pr, s, kAmbient_Pa).force_n;
}

// With the step on a cell face the discrete solution is exact: p is linear on
// each land (two-point fluxes are exact for linear p), and the step face's
// Couette height is weighted like its Poiseuille resistance (half-cell
// integrals), so the flux across the step is the exact one.
TEST(FilmVerificationRayleighStep, LoadMatchesClosedForm) {
  const StepData d;
  constexpr double kRelTol = 1e-10;  // of the closed-form load (round-off; measured <= 4e-12)
  for (int n : {10, 50, 400}) {
    for (double b : {0.5, 0.7, 0.9}) {
      const int k = static_cast<int>(std::lround(b * n));
      for (double H : {1.5, 1.866, 3.0}) {
        const double W = step_load(d, H, n, k), We = step_load_exact(d, H, static_cast<double>(k) / n);
        EXPECT_NEAR(W / We, 1.0, kRelTol) << "n=" << n << " b=" << b << " H=" << H;
      }
    }
  }
  std::printf("[rayleigh] n=400, b=0.7, H=1.866: load rel err %.2e\n",
              step_load(d, 1.866, 400, 280) / step_load_exact(d, 1.866, 0.7) - 1);
}

TEST(FilmVerificationRayleighStep, OptimumFromSearch) {
  const StepData d;
  constexpr int kCells = 500;  // step positions b = k / 500
  auto best_H_at = [&](int k, double* W) {
    const double H = golden_max([&](double x) { return step_load(d, x, kCells, k); }, 1.3, 2.6, 1e-5);
    *W = step_load(d, H, kCells, k);
    return H;
  };
  // ternary search over the step face (the H-optimised load is unimodal in k), then a scan of the last few
  int lo = kCells / 2, hi = 9 * kCells / 10;
  while (hi - lo > 2) {
    const int m1 = lo + (hi - lo) / 3, m2 = hi - (hi - lo) / 3;
    double W1, W2;
    best_H_at(m1, &W1);
    best_H_at(m2, &W2);
    if (W1 < W2) lo = m1; else hi = m2;
  }
  int best_k = lo;
  double best_W = -1, best_H = 0;
  for (int k = lo; k <= hi; ++k) {
    double W;
    const double H = best_H_at(k, &W);
    if (W > best_W) { best_W = W; best_H = H; best_k = k; }
  }
  const double b = static_cast<double>(best_k) / kCells;
  const double W_dimless = best_W * d.h2 * d.h2 / (d.mu * d.U * d.L * d.L);
  const double H_exact = 1 + std::sqrt(3.0) / 2;
  const double b_exact = std::pow(H_exact, 1.5) / (1 + std::pow(H_exact, 1.5));
  const double W_exact = 3 * (H_exact - 1) / std::pow(1 + std::pow(H_exact, 1.5), 2);
  std::printf("[rayleigh optimum] H* = %.4f (exact %.4f), b* = %.4f (exact %.4f), W* = %.5f (exact %.5f)\n", best_H,
              H_exact, b, b_exact, W_dimless, W_exact);
  EXPECT_NEAR(H_exact, 1.866, 1e-3);  // literature values (Hamrock Ch. 8)
  EXPECT_NEAR(b_exact, 0.718, 1e-3);
  EXPECT_NEAR(W_exact, 0.2063, 1e-4);
  // b is searched on faces 1/500 apart; at b = 0.718 (2e-4 off) the best H moves by ~1e-3.
  EXPECT_NEAR(b, b_exact, 1.0 / kCells);
  EXPECT_NEAR(best_H, H_exact, 3e-3);
  EXPECT_NEAR(W_dimless / W_exact, 1.0, 1e-5);  // the maximum is flat
}

// ======================================================= 3. squeeze, disks
//
// Two parallel circular disks of radius R approaching at V (dh/dt = -V),
// ambient pressure at the rim. Axisymmetric Reynolds equation
// (1/r) d/dr(r h^3/(12 mu) dp/dr) = dh/dt gives (Hamrock, Fundamentals of
// Fluid Film Lubrication, Ch. 14, parallel circular plates; Szeri, Fluid Film
// Lubrication, Ch. 2):
//   p(r) - p_a = 3 mu V (R^2 - r^2) / h^3,   W = 3 pi mu V R^4 / (2 h^3).
// Polar grid, periodic theta, a wall edge at a tiny inner radius (1e-6 R:
// changes p by O((r0/R)^2), 1e-12 relative).
struct SqueezeData {
  double mu = 0.05, V = 1e-4, R = 0.02, h = 20e-6;
};
struct SqueezeResult {
  double load_rel_err = 0, p_rel_err = 0, outflow_rel_err = 0;
  SolveStatus status = SolveStatus::InvalidInput;
};
SqueezeResult solve_squeeze(const SqueezeData& d, int nr, int nt = 4) {
  const StructuredGrid g = StructuredGrid::polar(1e-6 * d.R, d.R, nr, 0, 2 * kPi, nt, true);
  FilmProblem pr = FilmProblem::all_film(g, Fluid::constant(850, d.mu), d.h);
  pr.patch_pressure_pa = {kAmbient_Pa};
  pr.edge_xi_hi.assign(nt, 0);  // rim; the inner edge stays a wall
  pr.dhdt_m_per_s.assign(g.cells(), -d.V);
  const FilmSolution s = egm::solve_film(pr, smooth_options());
  SqueezeResult r;
  r.status = s.summary.status;
  const double h3 = d.h * d.h * d.h;
  const double W = 3 * kPi * d.mu * d.V * std::pow(d.R, 4) / (2 * h3);
  const double p0 = 3 * d.mu * d.V * d.R * d.R / h3;
  r.load_rel_err = egm::film_force(pr, s, kAmbient_Pa).force_n / W - 1;
  for (int c = 0; c < g.cells(); ++c) {
    const double rc = g.xi_c(c % nr);
    const double pe = 3 * d.mu * d.V * (d.R * d.R - rc * rc) / h3;
    r.p_rel_err = std::max(r.p_rel_err, std::abs(s.p_pa[c] - kAmbient_Pa - pe) / p0);
  }
  // volume squeezed out through the rim: V pi (R^2 - r0^2) (exact conservation)
  r.outflow_rel_err = s.patch_volume_flow_m3_per_s[0] / (d.V * kPi * (d.R * d.R - 1e-12 * d.R * d.R)) - 1;
  return r;
}

TEST(FilmVerificationSqueeze, ParallelDisksMatchClosedForm) {
  const SqueezeData d;
  const SqueezeResult r = solve_squeeze(d, 100, 8);
  ASSERT_EQ(r.status, SolveStatus::Converged);
  std::printf("[squeeze 100 radial cells] load rel err %.3e, max |p err|/p(0) %.3e, rim outflow rel err %.3e\n",
              r.load_rel_err, r.p_rel_err, r.outflow_rel_err);
  // O(dr^2) scheme: measured 1.0e-4 = (dr/R)^2 (load) and 2.5e-5 (pressure):
  // tolerance 2e-4 of W, 1e-4 of p(0).
  EXPECT_LT(std::abs(r.load_rel_err), 2e-4);
  EXPECT_LT(r.p_rel_err, 1e-4);
  // Finite volumes conserve mass exactly: the rim outflow is the squeezed volume to round-off.
  EXPECT_LT(std::abs(r.outflow_rel_err), 1e-11);
}

// ================================================== 4. radial annular leakage
//
// Parallel annular plates r1 < r < r2, gap h, pressure p1 at r1, p2 at r2, no
// motion. Mass flux per unit circumference -(h^3/12)(rho/mu) dp/dr =
// -(h^3/12) dPsi/dr with Psi(p) = int rho/mu dp (Kirchhoff transform), so Psi
// is linear in ln r and the mass flow is exact for any rho(p), mu(p):
//   m = (2 pi h^3 / 12) (Psi(p1) - Psi(p2)) / ln(r2/r1);
// for a constant fluid Q = pi h^3 (p1 - p2) / (6 mu ln(r2/r1)) (Hamrock,
// Fundamentals of Fluid Film Lubrication, Ch. 8/10, radial flow between
// parallel disks; Szeri, Ch. 2).
struct AnnulusData {
  double r1 = 0.01, r2 = 0.03, h = 20e-6;
  double T = 323.15;
};
struct AnnulusSolve {
  StructuredGrid grid;
  FilmProblem problem;
  FilmSolution solution;
};
AnnulusSolve solve_annulus(const AnnulusData& d, const Fluid& f, double p1, double p2, int nr, int nt = 4) {
  AnnulusSolve a{StructuredGrid::polar(d.r1, d.r2, nr, 0, 2 * kPi, nt, true), {}, {}};
  a.problem = FilmProblem::all_film(a.grid, f, d.h);
  a.problem.temperature_k = d.T;
  a.problem.patch_pressure_pa = {p1, p2};
  a.problem.edge_xi_lo.assign(nt, 0);
  a.problem.edge_xi_hi.assign(nt, 1);
  a.solution = egm::solve_film(a.problem, smooth_options());
  return a;
}

// Psi(p_b) - Psi(p_a) = int_{p_a}^{p_b} rho/mu dp by composite 5-point Gauss-Legendre
// (400 panels: the integrand varies as exp(-alpha p); converged to round-off).
double psi_difference(const Fluid& f, double T, double p_a, double p_b) {
  static constexpr double x[5] = {0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640,
                                  0.9061798459386640};
  static constexpr double w[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
                                  0.2369268850561891, 0.2369268850561891};
  constexpr int kPanels = 400;
  const double hp = (p_b - p_a) / kPanels;
  double s = 0;
  for (int k = 0; k < kPanels; ++k) {
    const double mid = p_a + (k + 0.5) * hp;
    for (int q = 0; q < 5; ++q) {
      const double p = mid + 0.5 * hp * x[q];
      s += w[q] * 0.5 * hp * f.density_kg_per_m3(p, T) / f.viscosity_pa_s(p, T);
    }
  }
  return s;
}

TEST(FilmVerificationRadialLeakage, ConstantFluidMatchesClosedForm) {
  const AnnulusData d;
  const double mu = 0.05, rho = 850, p1 = 11e5, p2 = 1e5;
  const AnnulusSolve a = solve_annulus(d, Fluid::constant(rho, mu), p1, p2, 100);
  ASSERT_EQ(a.solution.summary.status, SolveStatus::Converged);
  const double Q = kPi * std::pow(d.h, 3) * (p1 - p2) / (6 * mu * std::log(d.r2 / d.r1));
  const double Qout = a.solution.patch_volume_flow_m3_per_s[1];
  double p_err = 0;  // exact p = p1 + (p2 - p1) ln(r/r1)/ln(r2/r1)
  for (int c = 0; c < a.grid.cells(); ++c) {
    const double r = a.grid.xi_c(c % a.grid.n_xi());
    const double pe = p1 + (p2 - p1) * std::log(r / d.r1) / std::log(d.r2 / d.r1);
    p_err = std::max(p_err, std::abs(a.solution.p_pa[c] - pe) / (p1 - p2));
  }
  std::printf("[radial leakage, constant, 100 cells] Q rel err %.3e, max |p err|/dp %.3e\n", Qout / Q - 1, p_err);
  // O(dr^2): measured 2.7e-5 (Q) and 4.5e-5 (p): tolerance 1e-4 of Q and of p1 - p2.
  EXPECT_NEAR(Qout / Q, 1.0, 1e-4);
  EXPECT_LT(p_err, 1e-4);
  // what leaves at r2 enters at r1 (outflow > 0 convention), and mass = rho Q
  EXPECT_NEAR(a.solution.patch_volume_flow_m3_per_s[0] / Qout, -1.0, 1e-12);
  EXPECT_NEAR(a.solution.patch_mass_flow_kg_per_s[1] / (rho * Qout), 1.0, 1e-12);
}

// ISO VG46 oil (compressible, piezoviscous) from 200 bar to 1 bar: the exact
// mass flow above with Psi by independent quadrature of the Fluid functions.
TEST(FilmVerificationRadialLeakage, CompressibleOilMatchesKirchhoffClosedForm) {
  const AnnulusData d;
  Fluid oil;
  oil.kind = FluidKind::IsoVG46;
  const double p1 = 200e5, p2 = 1e5;
  constexpr int kCells = 100;
  const AnnulusSolve a = solve_annulus(d, oil, p1, p2, kCells);
  ASSERT_EQ(a.solution.summary.status, SolveStatus::Converged) << a.solution.summary.BriefReport();
  const double dpsi = psi_difference(oil, d.T, p2, p1);
  // The transform matters here: piezoviscosity (Barus, alpha dp = 0.49) makes
  // Psi(p1) - Psi(p2) about 0.8 of (rho/mu)(p2) (p1 - p2).
  const double naive = oil.density_kg_per_m3(p2, d.T) / oil.viscosity_pa_s(p2, d.T) * (p1 - p2);
  std::printf("[radial leakage, ISO VG46] (Psi(p1) - Psi(p2)) / ((rho/mu)(p2) dp) = %.4f\n", dpsi / naive);
  EXPECT_LT(dpsi / naive, 0.9);
  const double m_exact = 2 * kPi * std::pow(d.h, 3) / 12 * dpsi / std::log(d.r2 / d.r1);
  const double m = a.solution.patch_mass_flow_kg_per_s[1];
  // The discrete equation in Psi is the constant-fluid one, so its
  // discretisation error is the same: compare with a constant fluid on the
  // same grid; what is left is the transform (table) error.
  const AnnulusSolve ref = solve_annulus(d, Fluid::constant(1.0, 1.0), 2.0, 1.0, kCells);
  const double Q_ref_exact = 2 * kPi * std::pow(d.h, 3) / 12 * 1.0 / std::log(d.r2 / d.r1);
  const double discretisation = ref.solution.patch_volume_flow_m3_per_s[1] / Q_ref_exact;
  double psi_err = 0;  // Psi(p(r)) is linear in ln r
  for (int c = 0; c < a.grid.cells(); ++c) {
    const double r = a.grid.xi_c(c % a.grid.n_xi());
    const double frac = std::log(r / d.r1) / std::log(d.r2 / d.r1);  // Psi(p1) - Psi(p(r)) = frac dpsi
    psi_err = std::max(psi_err, std::abs(psi_difference(oil, d.T, a.solution.p_pa[c], p1) - frac * dpsi) / dpsi);
  }
  std::printf("[radial leakage, ISO VG46 200->1 bar] m rel err %.3e (constant-fluid discretisation %.3e, "
              "difference %.3e), max |Psi err|/dPsi %.3e, %d Picard iterations\n",
              m / m_exact - 1, discretisation - 1, m / m_exact - discretisation, psi_err,
              a.solution.summary.picard_iterations);
  EXPECT_NEAR(m / m_exact, 1.0, 1e-4);              // discretisation, as for the constant fluid
  EXPECT_NEAR(m / m_exact, discretisation, 1e-8);   // transform: relative to the exact mass flow
  EXPECT_LT(psi_err, 1e-4);                         // of Psi(p1) - Psi(p2)
  EXPECT_NEAR(a.solution.patch_mass_flow_kg_per_s[0] / m, -1.0, 1e-10);
}

// ============================================================ 5. Couette torque
//
// Annulus r1..r2, uniform h, surface 1 rotating (u_eta = omega r), equal
// pressures on both edges: p uniform, tau_eta = -mu omega r / h (docs/model.md §8,
// full film), torque T = -int r tau_eta dA = pi mu omega (r2^4 - r1^4) / (2 h)
// (Petroff; Hamrock Ch. 8), shear power P = T omega (seed 2.34-2.35).
TEST(FilmVerificationCouette, AnnulusTorqueAndPower) {
  const double r1 = 0.01, r2 = 0.03, h = 20e-6, mu = 0.05, omega = 300;
  constexpr int kNr = 100, kNt = 16;
  const StructuredGrid g = StructuredGrid::polar(r1, r2, kNr, 0, 2 * kPi, kNt, true);
  FilmProblem pr = FilmProblem::all_film(g, Fluid::constant(850, mu), h);
  pr.patch_pressure_pa = {kAmbient_Pa};
  pr.edge_xi_lo.assign(kNt, 0);
  pr.edge_xi_hi.assign(kNt, 0);
  pr.u_eta_m_per_s.resize(g.cells());
  for (int c = 0; c < g.cells(); ++c) pr.u_eta_m_per_s[c] = omega * g.xi_c(c % kNr);
  const FilmOptions o = smooth_options();
  const FilmSolution s = egm::solve_film(pr, o);
  ASSERT_EQ(s.summary.status, SolveStatus::Converged);
  const egm::ShearField sh = egm::film_shear(pr, s, o);
  double T = 0, dp = 0;
  for (int c = 0; c < g.cells(); ++c) {
    T -= g.xi_c(c % kNr) * sh.tau_eta_pa[c] * g.area(c % kNr);
    dp = std::max(dp, std::abs(s.p_pa[c] - kAmbient_Pa));
  }
  const double T_exact = kPi * mu * omega * (std::pow(r2, 4) - std::pow(r1, 4)) / (2 * h);
  std::printf("[couette 100 radial cells] torque rel err %.3e, max |p - p_a| %.2e Pa, P/(T omega) - 1 = %.2e\n",
              T / T_exact - 1, dp, sh.power_loss_w / (T * omega) - 1);
  // midpoint rule in r (r^3 sampled at cell centres), measured 2.0e-5: tolerance 1e-4 of T.
  EXPECT_NEAR(T / T_exact, 1.0, 1e-4);
  EXPECT_NEAR(sh.power_loss_w / (T_exact * omega), 1.0, 1e-4);  // against the closed-form torque x omega
  EXPECT_LT(dp, 1e-6 * kAmbient_Pa);                       // a pure Couette flow raises no pressure
}

// ==================================================== 6. refinement study
//
// Observed order p = log2(e_N / e_2N) on successive grids. The scheme
// (two-point fluxes, harmonic face coefficients, exact polar areas) is second
// order for smooth h: the measured orders are 1.96-2.00 (uniform and stretched
// grids, Cartesian and polar).
TEST(FilmVerificationRefinement, SliderSecondOrder) {
  const SliderData d;
  std::vector<double> eW, eP;
  for (int n : {50, 100, 200, 400, 800}) {
    const SliderResult r = solve_slider(d, 2.2, n);
    eW.push_back(std::abs(r.load / slider_load_exact(d, 2.2) - 1));
    eP.push_back(r.p_err_max);
  }
  for (std::size_t k = 1; k < eW.size(); ++k) {
    const double oW = observed_order(eW[k - 1], eW[k]), oP = observed_order(eP[k - 1], eP[k]);
    std::printf("[slider refinement] n=%d: load err %.3e (order %.3f), max p err %.3e Pa (order %.3f)\n",
                50 << k, eW[k], oW, eP[k], oP);
    EXPECT_GT(oW, 1.9);
    EXPECT_LT(oW, 2.1);
    EXPECT_GT(oP, 1.9);
    EXPECT_LT(oP, 2.1);
  }
}

TEST(FilmVerificationRefinement, SqueezeSecondOrder) {
  const SqueezeData d;
  std::vector<double> eW, eP;
  for (int n : {10, 20, 40, 80, 160}) {
    const SqueezeResult r = solve_squeeze(d, n);
    eW.push_back(std::abs(r.load_rel_err));
    eP.push_back(r.p_rel_err);
  }
  for (std::size_t k = 1; k < eW.size(); ++k) {
    const double oW = observed_order(eW[k - 1], eW[k]), oP = observed_order(eP[k - 1], eP[k]);
    std::printf("[squeeze refinement] nr=%d: load err %.3e (order %.3f), max p err %.3e (order %.3f)\n", 10 << k,
                eW[k], oW, eP[k], oP);
    EXPECT_GT(oW, 1.9);
    EXPECT_LT(oW, 2.1);
    EXPECT_GT(oP, 1.9);
    EXPECT_LT(oP, 2.1);
  }
}

TEST(FilmVerificationRefinement, RadialLeakageSecondOrder) {
  const AnnulusData d;
  const double mu = 0.05, p1 = 11e5, p2 = 1e5;
  const double Q = kPi * std::pow(d.h, 3) * (p1 - p2) / (6 * mu * std::log(d.r2 / d.r1));
  std::vector<double> e;
  for (int n : {10, 20, 40, 80, 160}) {
    const AnnulusSolve a = solve_annulus(d, Fluid::constant(850, mu), p1, p2, n);
    e.push_back(std::abs(a.solution.patch_volume_flow_m3_per_s[1] / Q - 1));
  }
  for (std::size_t k = 1; k < e.size(); ++k) {
    const double o = observed_order(e[k - 1], e[k]);
    std::printf("[radial leakage refinement] nr=%d: Q err %.3e (order %.3f)\n", 10 << k, e[k], o);
    EXPECT_GT(o, 1.9);
    EXPECT_LT(o, 2.1);
  }
}

// Slider on a smoothly stretched grid (faces x = L (t + 0.4 t (1 - t)), t
// uniform): the face weights for unequal cells keep second order.
TEST(FilmVerificationRefinement, SliderStretchedGridSecondOrder) {
  const SliderData d;
  const double K = 2.2;
  std::vector<double> e;
  for (int n : {25, 50, 100, 200, 400}) {
    StructuredGrid g = StructuredGrid::cartesian(0, d.L, n, 0, 1, 1);
    for (int f = 0; f <= n; ++f) {
      const double t = static_cast<double>(f) / n;
      g.xi_faces[f] = d.L * (t + 0.4 * t * (1 - t));
    }
    FilmProblem pr = FilmProblem::all_film(g, Fluid::constant(850, d.mu), d.h_o);
    pr.patch_pressure_pa = {kAmbient_Pa};
    pr.edge_xi_lo = {0};
    pr.edge_xi_hi = {0};
    pr.u_xi_m_per_s.assign(n, d.U);
    for (int i = 0; i < n; ++i) pr.h_m[i] = K * d.h_o - (K - 1) * d.h_o * g.xi_c(i) / d.L;
    const FilmSolution s = egm::solve_film(pr, smooth_options());
    ASSERT_EQ(s.summary.status, SolveStatus::Converged);
    // h is piecewise constant per cell and the load the midpoint sum, both second order
    e.push_back(std::abs(egm::film_force(pr, s, kAmbient_Pa).force_n / slider_load_exact(d, K) - 1));
  }
  for (std::size_t k = 1; k < e.size(); ++k) {
    const double o = observed_order(e[k - 1], e[k]);
    std::printf("[slider stretched refinement] n=%d: load err %.3e (order %.3f)\n", 25 << k, e[k], o);
    EXPECT_GT(o, 1.8);
  }
}

// ============================================================ 7. consistency
//
// A 2-D Cartesian pad with everything switched on: wedge plus transverse
// waviness in h, Couette in both directions, non-uniform squeeze, a
// high-pressure pocket of Dirichlet cells, ambient on all four edges.
struct Pad {
  StructuredGrid grid;
  FilmProblem problem;
};
Pad make_pad(const Fluid& f, int nx = 48, int ny = 32) {
  const double L = 0.03, B = 0.02, h0 = 15e-6, U = 4.0, V = 2e-4;
  Pad pad{StructuredGrid::cartesian(0, L, nx, 0, B, ny), {}};
  const StructuredGrid& g = pad.grid;
  FilmProblem& pr = pad.problem;
  pr = FilmProblem::all_film(g, f, h0);
  pr.patch_pressure_pa = {kAmbient_Pa, 50e5};
  pr.edge_xi_lo.assign(ny, 0);
  pr.edge_xi_hi.assign(ny, 0);
  pr.edge_eta_lo.assign(nx, 0);
  pr.edge_eta_hi.assign(nx, 0);
  pr.u_xi_m_per_s.resize(g.cells());
  pr.u_eta_m_per_s.resize(g.cells());
  pr.dhdt_m_per_s.resize(g.cells());
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int c = g.index(i, j);
      const double x = g.xi_c(i) / L, y = g.eta_c(j) / B;
      pr.h_m[c] = h0 * (1.8 - 0.8 * x) * (1 + 0.1 * std::cos(2 * kPi * y));
      pr.u_xi_m_per_s[c] = U;
      pr.u_eta_m_per_s[c] = 0.3 * U * std::sin(kPi * x);
      pr.dhdt_m_per_s[c] = -V * (1 + 0.5 * x);
      if (i >= nx / 6 && i < nx / 4 && j >= 3 * ny / 8 && j < 5 * ny / 8) pr.cell_patch[c] = 1;  // pocket
    }
  return pad;
}
Fluid iso_vg46() {
  Fluid f;
  f.kind = FluidKind::IsoVG46;
  return f;
}
double max_gauge(const FilmSolution& s) {
  double m = 0;
  for (double p : s.p_pa) m = std::max(m, std::abs(p - kAmbient_Pa));
  return m;
}
double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0;
  for (std::size_t k = 0; k < a.size(); ++k) m = std::max(m, std::abs(a[k] - b[k]));
  return m;
}

TEST(FilmVerificationConsistency, LinearSolversAgree) {
  const Pad pad = make_pad(iso_vg46());
  FilmOptions o = smooth_options();
  o.linear_solver = LinearSolverKind::Cholmod;
  const FilmSolution chol = egm::solve_film(pad.problem, o);
  o.linear_solver = LinearSolverKind::Umfpack;
  const FilmSolution umf = egm::solve_film(pad.problem, o);
  o.linear_solver = LinearSolverKind::ConjugateGradient;
  const FilmSolution cg = egm::solve_film(pad.problem, o);
  for (const FilmSolution* s : {&chol, &umf, &cg}) ASSERT_TRUE(s->summary.ok()) << s->summary.BriefReport();
  EXPECT_GT(cg.summary.linear_iterations, 0);
  const double scale = max_gauge(chol);
  EXPECT_GT(scale, 10e5);  // a real hydrodynamic + pocket pressure field
  const double d_umf = max_abs_diff(umf.p_pa, chol.p_pa) / scale, d_cg = max_abs_diff(cg.p_pa, chol.p_pa) / scale;
  std::printf("[solvers] max |dp| / max gauge p: UMFPACK %.2e, CG %.2e (%d CG iterations)\n", d_umf, d_cg,
              cg.summary.linear_iterations);
  constexpr double kRelTol = 1e-8;  // of the largest gauge pressure
  EXPECT_LT(d_umf, kRelTol);
  EXPECT_LT(d_cg, kRelTol);
}

// docs/model.md §4: as sigma -> 0 the average-flow equation is the full-film one.
TEST(FilmVerificationConsistency, AverageFlowTendsToFullFilm) {
  Pad pad = make_pad(egm::Fluid::constant(850, 0.05));
  double h_min = 1e9;
  for (double h : pad.problem.h_m) h_min = std::min(h_min, h);
  FilmOptions smooth = smooth_options();
  const FilmSolution full = egm::solve_film(pad.problem, smooth);
  const egm::ShearField full_tau = egm::film_shear(pad.problem, full, smooth);
  FilmOptions avg;
  avg.flow_factors = true;
  // moving surface rough only: roughness ratio 1, so the shear flow factor phi_s is active
  pad.problem.sigma1_m = 1e-4 * h_min;
  pad.problem.sigma2_m = 0;
  const FilmSolution af = egm::solve_film(pad.problem, avg);
  ASSERT_TRUE(full.summary.ok());
  ASSERT_TRUE(af.summary.ok());
  const egm::ShearField af_tau = egm::film_shear(pad.problem, af, avg);
  const double scale = max_gauge(full);
  double tau_scale = 0;
  for (double t : full_tau.tau_xi_pa) tau_scale = std::max(tau_scale, std::abs(t));
  const double dp = max_abs_diff(af.p_pa, full.p_pa) / scale;
  const double dtau = max_abs_diff(af_tau.tau_xi_pa, full_tau.tau_xi_pa) / tau_scale;
  std::printf("[sigma -> 0] H_min = 1e4: max |dp|/p %.2e, max |dtau|/tau %.2e, power %.2e rel\n", dp, dtau,
              af_tau.power_loss_w / full_tau.power_loss_w - 1);
  constexpr double kRelTol = 1e-6;  // of the largest gauge pressure / shear stress / the power
  EXPECT_LT(dp, kRelTol);
  EXPECT_LT(dtau, kRelTol);
  EXPECT_NEAR(af_tau.power_loss_w / full_tau.power_loss_w, 1.0, kRelTol);
  // ... and it is a limit: the difference shrinks monotonically as H_min = h_min/sigma grows,
  // from more than 1 % at H_min = 3 (so the roughness is not ignored).
  double previous = 1e300;
  for (double H_min : {3.0, 10.0, 30.0, 100.0}) {
    pad.problem.sigma1_m = h_min / H_min;
    const FilmSolution rough = egm::solve_film(pad.problem, avg);
    ASSERT_TRUE(rough.summary.ok());
    const double diff = max_abs_diff(rough.p_pa, full.p_pa) / scale;
    std::printf("[sigma -> 0] H_min = %g: max |dp|/p %.2e\n", H_min, diff);
    if (H_min == 3.0) { EXPECT_GT(diff, 1e-2); }
    EXPECT_LT(diff, previous);
    previous = diff;
  }
  // flow_factors = false means sigma is ignored
  const FilmSolution off = egm::solve_film(pad.problem, smooth);
  EXPECT_EQ(max_abs_diff(off.p_pa, full.p_pa), 0.0);
}

// Discrete mass balance (docs/model.md §7: Q_net = sum Q_patch + d(mass)/dt):
// the net error against the total of |patch flows|.
TEST(FilmVerificationConsistency, MassBalanceCompressibleCouetteSqueeze) {
  const Pad pad = make_pad(iso_vg46());
  const FilmSolution s = egm::solve_film(pad.problem, smooth_options());
  ASSERT_TRUE(s.summary.ok()) << s.summary.BriefReport();
  EXPECT_GT(s.summary.picard_iterations, 2);  // the density really was iterated
  double total = 0;
  for (double m : s.patch_mass_flow_kg_per_s) total += std::abs(m);
  ASSERT_GT(total, 0);
  EXPECT_GT(std::abs(s.squeeze_mass_rate_kg_per_s), 1e-3 * total);  // squeeze is a real part of the balance
  std::printf("[mass balance] |net| / sum|patch flows| = %.2e, cell residual %.2e, %d Picard iterations\n",
              std::abs(s.net_mass_error_kg_per_s) / total, s.summary.residual, s.summary.picard_iterations);
  constexpr double kRelTol = 1e-10;  // of the sum of |patch mass flows|
  EXPECT_LT(std::abs(s.net_mass_error_kg_per_s), kRelTol * total);
  EXPECT_LT(s.summary.residual, kRelTol);  // largest cell imbalance / mass-flow scale
}

// Failures are statuses in the summary, never exceptions (a status, as Ceres' Solver::Summary).
TEST(FilmVerificationConsistency, FailuresAreStatuses) {
  {
    const Pad pad = make_pad(iso_vg46());
    FilmOptions o = smooth_options();
    o.linear_solver = LinearSolverKind::ConjugateGradient;
    o.cg_max_iterations = 1;
    FilmSolution s;
    EXPECT_NO_THROW(s = egm::solve_film(pad.problem, o));
    EXPECT_EQ(s.summary.status, SolveStatus::LinearSolverFailed) << s.summary.BriefReport();
    EXPECT_FALSE(s.summary.message.empty());
  }
  {  // density iteration stopped before convergence: compressible oil, one
     // Picard iteration and one step of the Newton fallback
    const Pad pad = make_pad(iso_vg46());
    FilmOptions o = smooth_options();
    o.max_picard_iterations = 1;
    o.max_newton_iterations = 1;
    FilmSolution s;
    EXPECT_NO_THROW(s = egm::solve_film(pad.problem, o));
    EXPECT_EQ(s.summary.status, SolveStatus::NotConverged) << s.summary.BriefReport();
    EXPECT_EQ(s.p_pa.size(), pad.grid.cells() + 0u);  // the last iterate is still returned
  }
  {  // inconsistent problems
    Pad pad = make_pad(Fluid::constant(850, 0.05));
    FilmProblem bad = pad.problem;
    bad.h_m.pop_back();
    FilmSolution s;
    EXPECT_NO_THROW(s = egm::solve_film(bad, smooth_options()));
    EXPECT_EQ(s.summary.status, SolveStatus::InvalidInput);
    EXPECT_NE(s.summary.message.find("h_m"), std::string::npos) << s.summary.message;
    bad = pad.problem;
    bad.edge_xi_hi[0] = 7;  // only patches 0 and 1 exist
    EXPECT_NO_THROW(s = egm::solve_film(bad, smooth_options()));
    EXPECT_EQ(s.summary.status, SolveStatus::InvalidInput);
    bad = pad.problem;
    bad.u_xi_m_per_s.resize(3);
    EXPECT_NO_THROW(s = egm::solve_film(bad, smooth_options()));
    EXPECT_EQ(s.summary.status, SolveStatus::InvalidInput);
    FilmOptions o = smooth_options();
    o.picard_tolerance = 0;
    EXPECT_NO_THROW(s = egm::solve_film(pad.problem, o));
    EXPECT_EQ(s.summary.status, SolveStatus::InvalidInput);
  }
  {  // no Dirichlet boundary: the pressure level is undetermined
    const StructuredGrid g = StructuredGrid::cartesian(0, 0.03, 20, 0, 0.02, 10);
    FilmProblem pr = FilmProblem::all_film(g, Fluid::constant(850, 0.05), 20e-6);
    pr.u_xi_m_per_s.assign(g.cells(), 3.0);
    FilmSolution s;
    EXPECT_NO_THROW(s = egm::solve_film(pr, smooth_options()));
    EXPECT_NE(s.summary.status, SolveStatus::Converged);
    EXPECT_FALSE(s.summary.ok());
    EXPECT_NE(s.summary.message.find("Dirichlet"), std::string::npos) << s.summary.message;
  }
}

// film_thickness_range (the metrics' h min and max): on a rectangle of film
// cells (walls all round) and a tilted plane h = h0 + a x + b y, the range is
// the plane's values at the rectangle's corners, exactly (second order in
// general; a plane is reproduced), where the cell centres stop half a cell
// short. A step added to the field and kept out of `smooth` is held at each
// cell's value (not extrapolated across); a cut-cell boundary fraction moves
// the extrapolation to the boundary it gives.
TEST(FilmThicknessRange, ReachesTheBoundaryOfATiltedPlane) {
  const StructuredGrid g = StructuredGrid::cartesian(0, 0.02, 20, 0, 0.01, 10);
  FilmProblem pr = FilmProblem::all_film(g, Fluid::constant(850, 0.03), 1e-6);
  const double h0 = 1e-6, a = 1e-4, b = -2e-4;  // (m/m)
  auto plane = [&](double x, double y) { return h0 + a * x + b * y; };
  for (int j = 0; j < g.n_eta; ++j)
    for (int i = 0; i < g.n_xi(); ++i) pr.h_m[g.index(i, j)] = plane(g.xi_c(i), g.eta_c(j));
  egm::FilmThicknessRange r = egm::film_thickness_range(pr);
  EXPECT_NEAR(r.min_m, plane(0, 0.01), 1e-15);   // a x + b y least at x = 0, y = 0.01
  EXPECT_NEAR(r.max_m, plane(0.02, 0), 1e-15);
  double centre_min = 1;
  for (double h : pr.h_m) centre_min = std::min(centre_min, h);
  EXPECT_NEAR(centre_min - r.min_m, 0.5 * (a * 0.001 - b * 0.001), 1e-15);  // half a cell each way
  // a 0.5 um step up in the last column, given as held: held
  const std::vector<double> plane_h = pr.h_m;
  std::vector<double> step(pr.h_m.size(), 0.0);
  for (int j = 0; j < g.n_eta; ++j) step[g.index(g.n_xi() - 1, j)] = 0.5e-6;
  for (std::size_t c = 0; c < step.size(); ++c) pr.h_m[c] += step[c];
  r = egm::film_thickness_range(pr, step);
  EXPECT_NEAR(r.min_m, plane(0, 0.01), 1e-15);
  EXPECT_NEAR(r.max_m, plane(0.02, 0) + 0.5e-6, 1e-15);
  // extrapolated across the step instead, the maximum would overshoot by half the step
  const egm::FilmThicknessRange across = egm::film_thickness_range(pr);
  EXPECT_NEAR(across.max_m - r.max_m, 0.25e-6, 1e-15);
  // a cut cell: the boundary beyond the last column's face (fraction 0.8 of
  // the spacing to a patch cell there): the maximum moves out to it
  FilmProblem cut = pr;
  cut.h_m = plane_h;
  cut.patch_pressure_pa = {1e5};
  cut.boundary_fraction.assign(4 * static_cast<std::size_t>(g.cells()), std::numeric_limits<double>::quiet_NaN());
  const int last = g.n_xi() - 1;
  for (int j = 0; j < g.n_eta; ++j) {
    cut.cell_patch[g.index(last, j)] = 0;
    cut.boundary_fraction[4 * static_cast<std::size_t>(g.index(last - 1, j)) + 1] = 0.8;
  }
  r = egm::film_thickness_range(cut);
  EXPECT_NEAR(r.max_m, plane(g.xi_c(last - 1) + 0.8 * 0.001, 0), 1e-15);
}

// The same on the gears' kind of grid: polar, periodic in theta, with
// non-uniform radial faces. A plane h = h0 + a x + b y is linear along each
// radial line, so the extrapolation to the inner and outer edges is exact
// there whatever the spacing: the range is the plane's extremes over the edge
// points at the cells' angles (the film has no theta boundary: periodic).
TEST(FilmThicknessRange, PolarPeriodicNonUniformGrid) {
  StructuredGrid g = StructuredGrid::polar(0.01, 0.03, 8, 0, 2 * std::numbers::pi, 48, true);
  for (int k = 0; k <= g.n_xi(); ++k) {  // faces bunched towards the outer edge
    const double t = static_cast<double>(k) / g.n_xi();
    g.xi_faces[k] = 0.01 + 0.02 * std::sqrt(t);
  }
  FilmProblem pr = FilmProblem::all_film(g, Fluid::constant(850, 0.03), 1e-6);
  const double h0 = 10e-6, a = 1e-4, b = 2e-4;
  auto plane = [&](double r, double t) { return h0 + r * (a * std::cos(t) + b * std::sin(t)); };
  for (int j = 0; j < g.n_eta; ++j)
    for (int i = 0; i < g.n_xi(); ++i) pr.h_m[g.index(i, j)] = plane(g.xi_c(i), g.eta_c(j));
  double lo = 1, hi = -1;
  for (int j = 0; j < g.n_eta; ++j)
    for (double r : {0.01, 0.03}) {
      lo = std::min(lo, plane(r, g.eta_c(j)));
      hi = std::max(hi, plane(r, g.eta_c(j)));
    }
  const egm::FilmThicknessRange fr = egm::film_thickness_range(pr);
  EXPECT_NEAR(fr.min_m, lo, 1e-15);
  EXPECT_NEAR(fr.max_m, hi, 1e-15);
}

}  // namespace
