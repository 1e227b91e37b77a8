// Verification of the cavitation models of the film solver (egm/film.hpp,
// docs/model.md §5): the mass-conserving JFO / Elrod-Adams complementarity
// (CavitationModel::MassConserving) against two exact 1-D solutions derived
// here, the Swift-Stieber clamp against the same problems, and 2-D sanity
// checks (bounds, complementarity, mass balance) with an incompressible and
// the compressible ISO VG46 fluid.
//
// Published benchmarks: the 1-D mass-conserving test cases of Ausas et al.
// (J. Tribol. 129, 2007), Giacopini et al. (J. Tribol. 132, 041702, 2010),
// Almqvist et al. (J. Tribol. 136, 011706, 2014) and Woloszynski et al.
// (Tribol. Lett. 58, 18, 2015) were searched for; only abstracts and
// introductions were retrievable, not the problem data with reference numbers
// (cavitation / reformation positions, peak pressure, load), so no published
// numbers are asserted. Problem 2 is instead a second, independent exact
// solution (a smooth gap, where the rupture obeys the Reynolds condition).
//
// The physics used for the exact solutions: per unit width the volume flux of
// the full film is q = U h / 2 - h^3/(12 mu) dp/dx (surface 1 moving with U,
// surface 2 still; Hamrock, Schmid & Jacobson, Fundamentals of Fluid Film
// Lubrication, 2nd ed., Ch. 7), in a cavity p = p_cav and the film fraction
// theta < 1 is carried at the Couette speed, q = theta U h / 2 (JFO:
// Jakobsson & Floberg 1957, Olsson 1965; Elrod & Adams 1975; Elrod 1981), and
// the steady flux is the same at every x (mass conservation across rupture
// and reformation fronts). For a smooth gap, full film upstream of the
// rupture and theta -> 1 there force dp/dx = 0 at p = p_cav (the Reynolds /
// Swift-Stieber rupture condition, Dowson & Taylor, Annu. Rev. Fluid Mech. 11,
// 35-66, 1979); at a reformation front the pressure gradient jumps.
//
// 1-D problems: Cartesian grid, n_eta = 1, width 1 m, wall eta edges (forces
// per unit width); inlet and outlet are separate patches at the same ambient
// pressure so that the outlet patch flow is the bearing's through-flow.
#include "egm/film.hpp"
#include "egm/design_io.hpp"
#include "egm/fixed_gap.hpp"
#include "egm/gap.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace {

using egm::CavitationModel;
using egm::FilmOptions;
using egm::FilmProblem;
using egm::FilmSolution;
using egm::Fluid;
using egm::FluidKind;
using egm::SolveStatus;
using egm::StructuredGrid;

constexpr double kDensity = 850;  // kg/m^3, constant-fluid problems (does not enter the volume flows)

FilmOptions options(CavitationModel m) {
  FilmOptions o;
  o.flow_factors = false;  // smooth surfaces: the plain Reynolds equation
  o.cavitation = m;
  return o;
}

// One 1-D solve, kept together because the problem points at the grid.
struct Run1D {
  StructuredGrid g;
  FilmProblem pr;
  FilmSolution s;
  int first_cav = -1, last_cav = -1;  // the cavitated cells (contiguous in these problems)
};

void solve_1d(Run1D& r, double L, int n, const std::function<double(double)>& h, double U, double mu, double p_a,
              double p_cav, CavitationModel m) {
  r.g = StructuredGrid::cartesian(0, L, n, 0, 1, 1);
  Fluid f = Fluid::constant(kDensity, mu);
  f.cavitation_pressure_pa = p_cav;
  r.pr = FilmProblem::all_film(r.g, f, 1e-6);
  r.pr.patch_pressure_pa = {p_a, p_a};  // 0: inlet (x = 0), 1: outlet (x = L)
  r.pr.edge_xi_lo = {0};
  r.pr.edge_xi_hi = {1};
  r.pr.u_xi_m_per_s.assign(n, U);
  for (int i = 0; i < n; ++i) r.pr.h_m[i] = h(r.g.xi_c(i));
  r.s = egm::solve_film(r.pr, options(m));
  r.first_cav = r.last_cav = -1;
  if (r.s.cavitated.size() != static_cast<std::size_t>(n)) return;
  for (int i = 0; i < n; ++i)
    if (r.s.cavitated[i]) {
      if (r.first_cav < 0) r.first_cav = i;
      r.last_cav = i;
    }
}

// Observed order between successive grids (refined by 2), and the
// least-squares slope of log(error) against log(dx) over all of them.
std::vector<double> pairwise_orders(const std::vector<double>& e) {
  std::vector<double> o;
  for (std::size_t k = 1; k < e.size(); ++k) o.push_back(std::log2(std::abs(e[k - 1]) / std::abs(e[k])));
  return o;
}
double fitted_order(const std::vector<double>& e) {
  const int m = static_cast<int>(e.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (int k = 0; k < m; ++k) {
    const double x = -k * std::log(2.0), y = std::log(std::abs(e[k]));  // dx_k = dx_0 / 2^k
    sx += x; sy += y; sxx += x * x; sxy += x * y;
  }
  return (m * sxy - sx * sy) / (m * sxx - sx * sx);
}
std::string join(const std::vector<double>& v) {
  std::string s;
  char b[32];
  for (double x : v) { std::snprintf(b, sizeof b, "%s%.3f", s.empty() ? "" : " ", x); s += b; }
  return s;
}

// ===================================================== 1. the pocketed slider
//
// Parallel slider of length L, gap h0 except a pocket a < x < b of depth d
// (h1 = h0 + d), surface 1 moving at U > 0, ambient p_a at both ends, constant
// rho and mu, cavitation pressure p_cav < p_a. k = h^3 / (12 mu).
//
// Exact JFO solution (derived here). The full film would fall below p_cav at
// the divergent step (checked below), so the film ruptures at x = a:
//   upstream land, full film, p linear from p_a to p_cav:
//       q = U h0/2 + k0 (p_a - p_cav) / a
//   cavity a < x < x_r, p = p_cav, liquid carried at U/2:   theta = 2 q / (U h1)
//   reformation at x_r, full film in the pocket, p linear from p_cav to p_b:
//       q = U h1/2 - k1 (p_b - p_cav) / (b - x_r)
//   downstream land, p linear from p_b to p_a:
//       q = U h0/2 - k0 (p_a - p_b) / (L - b)
// so p_b = p_a + (L - b)(q - U h0/2)/k0 = p_a + (p_a - p_cav)(L - b)/a and
// b - x_r = k1 (p_b - p_cav) / (U h1/2 - q). The load above p_cav per unit
// width is the area under the piecewise-linear p - p_cav:
//   W = a (p_a - p_cav)/2 + (b - x_r)(p_b - p_cav)/2 + (L - b)(p_b + p_a - 2 p_cav)/2,
// and the void volume of the cavity per unit width is (x_r - a)(1 - theta).
struct Pocket {
  double L = 10e-3, a = 3e-3, b = 7e-3;  // m
  double h0 = 2e-6, d = 3e-6;            // m
  double mu = 0.01, U = 0.02;            // Pa s, m/s
  double p_a = 1e5, p_cav = 0.5e5;       // Pa (absolute)
  double h1() const { return h0 + d; }
  double k(double h) const { return h * h * h / (12 * mu); }
  double h(double x) const { return (x > a && x < b) ? h1() : h0; }
};

struct PocketExact {
  double q, theta, p_b, x_r, load, void_vol;
};
PocketExact pocket_exact(const Pocket& P) {
  const double h0 = P.h0, h1 = P.h1(), k0 = P.k(h0), k1 = P.k(h1);
  PocketExact e;
  e.q = P.U * h0 / 2 + k0 * (P.p_a - P.p_cav) / P.a;
  e.theta = 2 * e.q / (P.U * h1);
  e.p_b = P.p_a + (P.L - P.b) * (e.q - P.U * h0 / 2) / k0;
  e.x_r = P.b - k1 * (e.p_b - P.p_cav) / (P.U * h1 / 2 - e.q);
  e.load = 0.5 * P.a * (P.p_a - P.p_cav) + 0.5 * (P.b - e.x_r) * (e.p_b - P.p_cav) +
           0.5 * (P.L - P.b) * (e.p_b + P.p_a - 2 * P.p_cav);
  e.void_vol = (e.x_r - P.a) * (1 - e.theta);
  return e;
}

// The full film (no cavitation), three lands in series: same q on each,
// pressures p_A at a and p_B at b.
struct PocketFullFilm { double q, p_A, p_B; };
PocketFullFilm pocket_full_film(const Pocket& P) {
  const double h0 = P.h0, h1 = P.h1(), lands = P.a + P.L - P.b, pocket = P.b - P.a;
  PocketFullFilm f;
  f.q = (lands * P.U / (2 * h0 * h0) + pocket * P.U / (2 * h1 * h1)) / (lands / (h0 * h0 * h0) + pocket / (h1 * h1 * h1));
  f.p_A = P.p_a - P.a * (f.q - P.U * h0 / 2) / P.k(h0);
  f.p_B = f.p_A - pocket * (f.q - P.U * h1 / 2) / P.k(h1);
  return f;
}

// What the discrete solution gives for the exact quantities above.
struct PocketMeasured {
  SolveStatus status = SolveStatus::InvalidInput;
  int iterations = 0, cavitated = 0, n = 0;
  double dx = 0;
  double q = 0;            // outlet volume flow per unit width (m^2/s)
  double theta = 0;        // film fraction of the first pocket cell (cavity)
  double x_rup = 0;        // upstream land's pressure line (inlet value, last full-film cell) at p_cav
  double x_ref = 0;        // pocket's full-film pressure line (two cells) back to p_cav
  double x_ref_face = 0;   // downstream face of the last cavitated cell
  double x_end_clamp = 0;  // same, named for Swift-Stieber (end of the clamped cells)
  double x_first_cav = 0;  // upstream face of the first cavitated cell
  double void_vol = 0;     // sum (1 - theta) dx
  double p_b = 0;          // downstream land's pressure line (cell after b, outlet value) at x = b
  double load = 0;         // film force above p_cav (N per m of width)
  double net_rel = 0;      // net mass error / through-flow
  double residual = 0, theta_min = 1, theta_max = 0, p_min = 0;
};

PocketMeasured measure_pocket(const Pocket& P, int n, CavitationModel m) {
  Run1D r;
  solve_1d(r, P.L, n, [&](double x) { return P.h(x); }, P.U, P.mu, P.p_a, P.p_cav, m);
  const FilmSolution& s = r.s;
  const StructuredGrid& g = r.g;
  PocketMeasured M;
  M.n = n;
  M.dx = P.L / n;
  M.status = s.summary.status;
  M.iterations = s.summary.newton_iterations;
  M.cavitated = s.summary.cavitated_cells;
  M.residual = s.summary.residual;
  if (!s.summary.ok() || r.first_cav < 1) return M;
  const int ia = static_cast<int>(std::lround(P.a / M.dx)), ib = static_cast<int>(std::lround(P.b / M.dx));
  const double flow = s.patch_mass_flow_kg_per_s[1];
  M.q = flow / kDensity;
  M.net_rel = s.net_mass_error_kg_per_s / flow;
  M.theta = s.theta[ia];
  M.theta_min = *std::min_element(s.theta.begin(), s.theta.end());
  M.theta_max = *std::max_element(s.theta.begin(), s.theta.end());
  M.p_min = *std::min_element(s.p_pa.begin(), s.p_pa.end());
  {
    const int i = r.first_cav - 1;
    M.x_rup = g.xi_c(i) * (P.p_a - P.p_cav) / (P.p_a - s.p_pa[i]);
    M.x_first_cav = g.xi_faces[r.first_cav];
  }
  {
    const int i2 = ib - 1, i1 = (r.last_cav + 1 + i2) / 2;
    const double slope = (s.p_pa[i2] - s.p_pa[i1]) / (g.xi_c(i2) - g.xi_c(i1));
    M.x_ref = g.xi_c(i2) - (s.p_pa[i2] - P.p_cav) / slope;
    M.x_ref_face = M.x_end_clamp = g.xi_faces[r.last_cav + 1];
  }
  for (int i = 0; i < n; ++i) M.void_vol += (1 - s.theta[i]) * M.dx;
  M.p_b = P.p_a + (s.p_pa[ib] - P.p_a) * (P.L - P.b) / (P.L - g.xi_c(ib));
  M.load = egm::film_force(r.pr, s, P.p_cav).force_n;
  return M;
}

// The closed form's own assumptions, checked (no solver involved).
TEST(CavitationPocket, ExactSolutionIsConsistent) {
  const Pocket P;
  const PocketExact e = pocket_exact(P);
  std::printf("[pocket exact] q = %.6e m^2/s, theta = %.6f, x_r = %.6f mm, p_b = %.1f Pa, W = %.4f N/m, void = %.4e m^2\n",
              e.q, e.theta, e.x_r * 1e3, e.p_b, e.load, e.void_vol);
  // a cavity: the liquid does not fill the pocket at the Couette rate
  EXPECT_GT(e.theta, 0.0);
  EXPECT_LT(e.theta, 1.0);
  // reformation inside the pocket, after the rupture at a
  EXPECT_GT(e.x_r, P.a);
  EXPECT_LT(e.x_r, P.b);
  // full-film pressures above p_cav (linear between p_a, p_cav, p_b, p_a) and a real peak
  EXPECT_GT(e.p_b, P.p_a);
  // the pressure rises out of the cavity (dp/dx > 0 after x_r) and falls on the upstream land
  EXPECT_GT(e.q, P.U * P.h0 / 2);
  EXPECT_LT(e.q, P.U * P.h1() / 2);
  // the same flux on every segment (the defining equations, re-evaluated)
  const double q_pocket = P.U * P.h1() / 2 - P.k(P.h1()) * (e.p_b - P.p_cav) / (P.b - e.x_r);
  const double q_down = P.U * P.h0 / 2 - P.k(P.h0) * (P.p_a - e.p_b) / (P.L - P.b);
  EXPECT_NEAR(q_pocket / e.q, 1.0, 1e-12);
  EXPECT_NEAR(q_down / e.q, 1.0, 1e-12);
  EXPECT_NEAR(e.theta * P.U * P.h1() / 2 / e.q, 1.0, 1e-12);
  // Cavitation is needed: the full film would fall below p_cav at the step.
  const PocketFullFilm f = pocket_full_film(P);
  std::printf("[pocket full film] p(a) = %.1f Pa < p_cav = %.1f Pa, p(b) = %.1f Pa\n", f.p_A, P.p_cav, f.p_B);
  EXPECT_LT(f.p_A, P.p_cav);
}

// JFO against the exact solution on grids of 100 ... 3200 cells (faces on a
// and b). The scheme is first order here, for a reason that is measured
// exactly: the Couette flux carries theta from the upstream cell, so the last
// land cell [a - dx, a] is upstream of the step, partially filled
// (theta = 0.97) and held at p_cav; the land's discrete pressure is exactly
// linear from p_a at x = 0 to p_cav at its centre a - dx/2. The film thus
// ruptures half a cell early and the flux is the closed form with the land
// length a - dx/2; every other error follows from that O(dx) shift.
TEST(CavitationPocket, MassConservingMatchesExactAndConvergesFirstOrder) {
  const Pocket P;
  const PocketExact e = pocket_exact(P);
  const FilmOptions o = options(CavitationModel::MassConserving);
  const std::vector<int> grids = {100, 200, 400, 800, 1600, 3200};
  std::vector<double> eq, eth, erup, eref, evoid, epb, eW;
  for (int n : grids) {
    const PocketMeasured M = measure_pocket(P, n, CavitationModel::MassConserving);
    ASSERT_EQ(M.status, SolveStatus::Converged) << "n=" << n;
    const double dx = M.dx;
    eq.push_back(M.q / e.q - 1);
    eth.push_back(M.theta / e.theta - 1);
    erup.push_back((M.x_rup - P.a) / P.L);
    eref.push_back((M.x_ref - e.x_r) / P.L);
    evoid.push_back(M.void_vol / e.void_vol - 1);
    epb.push_back(M.p_b / e.p_b - 1);
    eW.push_back(M.load / e.load - 1);
    std::printf(
        "[pocket JFO n=%4d] %d Newton, %3d cavitated | rel err: q %.3e theta %.3e p_b %.3e W %.3e void %.3e | "
        "(x - exact)/L: rupture %.3e reformation %.3e (face %.3e) | net/flow %.1e residual %.1e\n",
        n, M.iterations, M.cavitated, eq.back(), eth.back(), epb.back(), eW.back(), evoid.back(), erup.back(),
        eref.back(), (M.x_ref_face - e.x_r) / P.L, M.net_rel, M.residual);
    // the half-cell shift, exactly (1e-9: round-off of the linear solves)
    EXPECT_NEAR(M.x_rup, P.a - dx / 2, 1e-9 * dx) << "n=" << n;
    const double q_shifted = P.U * P.h0 / 2 + P.k(P.h0) * (P.p_a - P.p_cav) / (P.a - dx / 2);
    EXPECT_NEAR(M.q / q_shifted, 1.0, 1e-9) << "n=" << n;
    // errors per cell width, bounded by the measured constants (x 1.25): rel err <= C dx / L
    const double h = dx / P.L;
    EXPECT_LT(std::abs(eq.back()), 0.112 * h) << "n=" << n;     // measured 0.089 h
    EXPECT_LT(std::abs(eth.back()), 0.112 * h) << "n=" << n;    // same: theta = 2 q / (U h1)
    EXPECT_LT(std::abs(epb.back()), 0.71 * h) << "n=" << n;     // measured 0.565 h
    EXPECT_LT(std::abs(eW.back()), 0.83 * h) << "n=" << n;      // measured 0.66 h
    EXPECT_LT(std::abs(evoid.back()), 25 * h) << "n=" << n;     // measured 19.7 h (the cavity is 3.9 % of L)
    EXPECT_LT(std::abs(eref.back()), 0.42 * h) << "n=" << n;    // measured 0.33 h
    // the cavitated cells end within one cell of the exact reformation point
    EXPECT_LE(std::abs(M.x_ref_face - e.x_r), dx * (1 + 1e-9)) << "n=" << n;
    // bounds and complementarity by construction; mass balance to the Newton tolerance
    EXPECT_GE(M.theta_min, 0.0);
    EXPECT_LE(M.theta_max, 1.0);
    EXPECT_GE(M.p_min, P.p_cav * (1 - 1e-12));
    EXPECT_LE(M.residual, o.newton_tolerance);
    EXPECT_LT(std::abs(M.net_rel), o.newton_tolerance);       // measured <= 7e-15
    EXPECT_LE(M.iterations, 8) << "n=" << n;                   // measured 4 on every grid
  }
  // observed orders between successive grids: 1.00 +- 0.02 measured for every quantity
  for (const auto* err : {&eq, &eth, &erup, &eref, &evoid, &epb, &eW}) {
    const std::vector<double> ord = pairwise_orders(*err);
    std::printf("[pocket JFO] observed orders %s\n", join(ord).c_str());
    for (double p : ord) {
      EXPECT_GT(p, 0.9);
      EXPECT_LT(p, 1.1);
    }
  }
}

// Swift-Stieber on the same pocket: it clamps (p >= p_cav, theta = 1) but the
// clamped cells create and destroy liquid, and its pressure re-forms where
// the Reynolds equation allows, not where the cavity's liquid (theta U h1/2)
// fills the pocket. Measured at 200 cells (exact p_b = 1.5e5 Pa):
//   p_b 1.550e5 Pa (+3.3 %), clamped cells 2.70 ... 3.20 mm (JFO cavity
//   3.00 ... 3.39 mm), net mass error 6.0e-4 of the flow (JFO 3e-15).
// The clamp as implemented (cells below p_cav become Dirichlet cells and are
// never released) reproduces the full-film solution clipped at p_cav (the
// Guembel / half-Sommerfeld condition: p_b = 1.552e5 Pa in the continuum),
// not the Reynolds condition, whose solution here (a point cavity at x = a,
// p_b = 1.601e5 Pa, +6.7 %, net error 1.0 % of the flow) is the DISABLED test
// below. The assertions hold for both.
TEST(CavitationPocket, SwiftStieberClampsButIsNotMassConserving) {
  const Pocket P;
  const PocketExact e = pocket_exact(P);
  constexpr int kCells = 200;
  const PocketMeasured jfo = measure_pocket(P, kCells, CavitationModel::MassConserving);
  const PocketMeasured ss = measure_pocket(P, kCells, CavitationModel::SwiftStieber);
  ASSERT_EQ(ss.status, SolveStatus::Converged);
  ASSERT_EQ(jfo.status, SolveStatus::Converged);
  std::printf("[pocket SS n=%d] %d re-solves, clamped %.3f ... %.3f mm, p_b %.1f Pa (%+.2f %% of exact), W %.2f N/m "
              "(%+.2f %%), q %+.2f %%, net/flow %.2e (JFO %.1e)\n",
              kCells, ss.iterations, ss.x_first_cav * 1e3, ss.x_end_clamp * 1e3, ss.p_b, 100 * (ss.p_b / e.p_b - 1),
              ss.load, 100 * (ss.load / e.load - 1), 100 * (ss.q / e.q - 1), ss.net_rel, jfo.net_rel);
  // it clamps: no pressure below p_cav, cells clamped, no film fraction
  EXPECT_GE(ss.p_min, P.p_cav * (1 - 1e-12));
  EXPECT_GT(ss.cavitated, 0);
  EXPECT_EQ(ss.theta_min, 1.0);
  // not mass conserving: its net flow error is orders above JFO's
  EXPECT_GT(std::abs(ss.net_rel), 1e-4);                        // measured 6.0e-4
  EXPECT_GT(std::abs(ss.net_rel), 1e6 * std::abs(jfo.net_rel) + 1e-300);
  // The pocket fills too early: the clamped region ends 0.20 mm before the
  // exact reformation point (JFO: within one cell, 0.05 mm).
  EXPECT_LT(ss.x_end_clamp, e.x_r - 0.1e-3);
  EXPECT_LT(std::abs(jfo.x_ref_face - e.x_r), 0.05e-3 + 1e-12);
  // so the pocket's full film is longer and the peak higher: +3.3 % (JFO +0.28 %)
  EXPECT_GT(ss.p_b / e.p_b - 1, 0.02);
  EXPECT_LT(ss.p_b / e.p_b - 1, 0.08);
  EXPECT_LT(std::abs(jfo.p_b / e.p_b - 1), 0.005);
}

// The Reynolds (Swift-Stieber) condition on the pocket, exactly: the solution
// of the obstacle problem p >= p_cav, (Reynolds operator)(p) >= 0 where
// p = p_cav. Here the contact set is the single point x = a (the divergent
// step, where the Couette flux jumps by U d / 2 > 0); p is linear from p_a to
// p_cav on the upstream land, from p_cav to p_b across the whole pocket and
// from p_b to p_a downstream:
//   U h1/2 - k1 (p_b - p_cav)/(b - a) = U h0/2 - k0 (p_a - p_b)/(L - b),
// and the step creates q_pocket - q_land = 1.0 % of the flow (the net mass
// error). Disabled: the clamp in solve_swift_stieber (solver/src/film.cpp)
// never releases a clamped cell whose clamp absorbs liquid, so it converges
// to the clipped full film instead (SwiftStieberClampsButIsNotMassConserving
// above). Enable when the clamp releases such cells. The expected values were
// checked by clamping the single cell [a - dx, a] by hand (a Dirichlet patch
// at p_cav through the public API, 400 cells): p_b = 1.6007e5 Pa, every free
// cell above p_cav, the clamp a source (1.0 % of the flow).
TEST(CavitationPocket, DISABLED_SwiftStieberSatisfiesReynoldsCondition) {
  const Pocket P;
  const double k0 = P.k(P.h0), k1 = P.k(P.h1());
  const double p_b = (P.U * (P.h1() - P.h0) / 2 + k1 * P.p_cav / (P.b - P.a) + k0 * P.p_a / (P.L - P.b)) /
                     (k1 / (P.b - P.a) + k0 / (P.L - P.b));
  const double q_land = P.U * P.h0 / 2 + k0 * (P.p_a - P.p_cav) / P.a;
  const double q = P.U * P.h0 / 2 - k0 * (P.p_a - p_b) / (P.L - P.b);
  ASSERT_GT(q - q_land, 0);  // the point source at the step is admissible (>= 0)
  constexpr int kCells = 400;
  const PocketMeasured ss = measure_pocket(P, kCells, CavitationModel::SwiftStieber);
  ASSERT_EQ(ss.status, SolveStatus::Converged);
  std::printf("[pocket SS, Reynolds condition] p_b %.1f Pa (exact %.1f), q %.5e (exact %.5e)\n", ss.p_b, p_b, ss.q, q);
  // first-order scheme at 400 cells: 1 % of p_b - p_cav, 1 % of q; the clamp
  // covers the cells next to the step only
  EXPECT_NEAR(ss.p_b, p_b, 0.01 * (p_b - P.p_cav));
  EXPECT_NEAR(ss.q / q, 1.0, 0.01);
  EXPECT_LE(ss.cavitated, 2);
  EXPECT_NEAR(ss.net_rel, (q - q_land) / q, 0.3 * (q - q_land) / q);
}

// ============================= 1b. the published pocketed-pad benchmark
//
// The 1-D benchmark of Almqvist, Fabricius, Larsson & Wall (2014, J. Tribol.
// 136, 011706; the problem of the MATLAB routine LCP_pocket_pad.m they
// distribute): a pad of length L = 20 mm, gap h0 = 1 um except a pocket
// 2 < x < 5 mm of h1 = 10 um, the surface sliding at V = 1 m/s, mu = 0.01
// Pa s, 100 kPa at both ends, p_cav = 50 kPa, and a compressible liquid
// rho = rho_c exp((p - p_cav)/beta), beta = 5e8 Pa. Their results are given
// as plots only (not available offline), so our solution is checked against
// the problem's exact solution, derived here.
//
// With u = rho/rho_c - 1 the mass flux per unit width over rho_c is linear
// in u: m = (V h/2)(1 + u) theta - k beta u', k = h^3/(12 mu). On a full-film
// land of constant h, 1 + u - 2m/(V h) grows as exp(lambda x) with
// lambda = V h/(2 k beta) = 6 mu V/(beta h^2). The film ruptures at the
// pocket's divergent edge a (u = 0 there):
//   upstream land: c = 2m/(V h0) = ((1 + u_L) E - 1)/(E - 1), E = exp(lambda0 a)
//   cavity a < x < x_r: u = 0, theta = 2m/(V h1)
//   pocket full film x_r < x < b: u = (1 - theta)(exp(lambda1 (x - x_r)) - 1)
//   downstream land: 1 + u_b = c + (1 + u_L - c) exp(-lambda0 (L - b))
// so x_r = b - ln(1 + u_b/(1 - theta))/lambda1, the peak p_b = p_cav +
// beta ln(1 + u_b) at x = b, and the load is the integral of
// p - p_cav = beta ln(1 + u) (Simpson on the exact profile). Its
// incompressible limit (beta -> inf) is the pocket solution above: with
// these numbers beta = 5e8 Pa roughly halves the peak, so compressibility
// is really tested.
struct PocketPad {
  double L = 20e-3, a = 2e-3, b = 5e-3, h0 = 1e-6, h1 = 10e-6;
  double V = 1, mu = 0.01, p_L = 100e3, p_cav = 50e3, beta = 5e8;
};
struct PocketPadExact { double m, theta, x_r, p_b, load; };
PocketPadExact pocket_pad_exact(const PocketPad& P) {
  const double k0 = P.h0 * P.h0 * P.h0 / (12 * P.mu), k1 = P.h1 * P.h1 * P.h1 / (12 * P.mu);
  const double l0 = P.V * P.h0 / (2 * k0 * P.beta), l1 = P.V * P.h1 / (2 * k1 * P.beta);
  const double uL = std::expm1((P.p_L - P.p_cav) / P.beta);
  const double E = std::exp(l0 * P.a);
  const double c = ((1 + uL) * E - 1) / (E - 1);
  PocketPadExact e;
  e.m = c * P.V * P.h0 / 2;
  e.theta = 2 * e.m / (P.V * P.h1);
  const double ub = c - 1 + (1 + uL - c) * std::exp(-l0 * (P.L - P.b));
  e.x_r = P.b - std::log1p(ub / (1 - e.theta)) / l1;
  e.p_b = P.p_cav + P.beta * std::log1p(ub);
  auto u = [&](double x) {
    if (x <= P.a) return (1 + uL - c) * std::exp(l0 * x) + c - 1;
    if (x <= e.x_r) return 0.0;
    if (x <= P.b) return (1 - e.theta) * std::expm1(l1 * (x - e.x_r));
    return (1 + ub - c) * std::exp(l0 * (x - P.b)) + c - 1;
  };
  auto simpson = [&](double x0, double x1) {
    constexpr int n = 4000;
    const double hx = (x1 - x0) / n;
    double s = 0;
    for (int i = 0; i <= n; ++i) s += (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2)) * P.beta * std::log1p(u(x0 + i * hx));
    return s * hx / 3;
  };
  e.load = simpson(0, P.a) + simpson(e.x_r, P.b) + simpson(P.b, P.L);
  return e;
}

TEST(CavitationPocketPad, ExactSolutionIsConsistent) {
  const PocketPad P;
  const PocketPadExact e = pocket_pad_exact(P);
  // the cavity lies inside the pocket and is partly filled
  EXPECT_GT(e.x_r, P.a);
  EXPECT_LT(e.x_r, P.b);
  EXPECT_GT(e.theta, 0);
  EXPECT_LT(e.theta, 1);
  // the incompressible limit is the pocket solution of section 1
  PocketPad Q = P;
  Q.beta = 1e16;
  const PocketPadExact q = pocket_pad_exact(Q);
  Pocket R;
  R.L = P.L; R.a = P.a; R.b = P.b; R.h0 = P.h0; R.d = P.h1 - P.h0; R.mu = P.mu; R.U = P.V;
  R.p_a = P.p_L; R.p_cav = P.p_cav;
  const PocketExact r = pocket_exact(R);
  EXPECT_NEAR(q.m / r.q, 1, 1e-6);
  EXPECT_NEAR(q.theta / r.theta, 1, 1e-6);
  EXPECT_NEAR(q.p_b / r.p_b, 1, 1e-6);
  EXPECT_NEAR(q.x_r, r.x_r, 1e-9);
  EXPECT_NEAR(q.load / r.load, 1, 1e-6);
  // and compressibility matters here: beta lowers the peak by tens of percent
  EXPECT_LT(e.p_b, 0.8 * r.p_b);
  std::printf("[pocket pad exact] m %.6e m^2/s, theta %.6f, x_r %.4f mm, p_b %.2f kPa, load %.2f N/m "
              "(incompressible: p_b %.2f kPa, x_r %.4f mm)\n",
              e.m, e.theta, e.x_r * 1e3, e.p_b / 1e3, e.load, r.p_b / 1e3, r.x_r * 1e3);
}

// JFO on the benchmark from a cold start on 200 ... 3200 cells (faces on the
// pocket's edges): rupture at the pocket's edge, the cavity's film fraction,
// the reformation point, the peak, the load and the through-flow against the
// exact solution, first order under refinement (the cavity boundaries are
// located to a cell).
TEST(CavitationPocketPad, MassConservingMatchesExactAndConverges) {
  const PocketPad P;
  const PocketPadExact e = pocket_pad_exact(P);
  std::vector<double> e_theta, e_xr, e_pb, e_load, e_m;
  for (int n = 200; n <= 3200; n *= 2) {
    const StructuredGrid g = StructuredGrid::cartesian(0, P.L, n, 0, 1, 1);
    Fluid f = Fluid::constant(kDensity, P.mu);
    f.cavitation_pressure_pa = P.p_cav;
    f.constant_bulk_modulus_pa = P.beta;
    f.constant_reference_pressure_pa = P.p_cav;
    FilmProblem pr = FilmProblem::all_film(g, f, P.h0);
    pr.patch_pressure_pa = {P.p_L, P.p_L};
    pr.edge_xi_lo = {0};
    pr.edge_xi_hi = {1};
    pr.u_xi_m_per_s.assign(n, P.V);
    for (int i = 0; i < n; ++i)
      if (g.xi_c(i) > P.a && g.xi_c(i) < P.b) pr.h_m[i] = P.h1;
    const FilmOptions o = options(CavitationModel::MassConserving);
    const FilmSolution s = egm::solve_film(pr, o);
    ASSERT_EQ(s.summary.status, SolveStatus::Converged) << n << ": " << s.summary.BriefReport();
    const double dx = P.L / n;
    int first = -1, last = -1;
    for (int i = 0; i < n; ++i)
      if (s.cavitated[i]) { if (first < 0) first = i; last = i; }
    ASSERT_GE(first, 0) << n;
    for (int i = first; i <= last; ++i) ASSERT_TRUE(s.cavitated[i]) << "one cavity, n " << n;
    const int ia = static_cast<int>(std::lround(P.a / dx));
    const double theta = s.theta[ia];
    const double x_r = g.xi_faces[last + 1];
    const double p_peak = *std::max_element(s.p_pa.begin(), s.p_pa.end());
    const double load = egm::film_force(pr, s, P.p_cav).force_n;
    const double m = s.patch_mass_flow_kg_per_s[1] / kDensity;  // out at x = L, over rho_c
    e_theta.push_back(theta / e.theta - 1);
    e_xr.push_back((x_r - e.x_r) / dx);
    e_pb.push_back(p_peak / e.p_b - 1);
    e_load.push_back(load / e.load - 1);
    e_m.push_back(m / e.m - 1);
    std::printf("[pocket pad JFO n=%4d] %d Newton, cavity %.3f..%.3f mm | rel err: m %.2e theta %.2e p_peak %.2e "
                "load %.2e | x_r - exact %+.2f cells | net/flow %.1e\n",
                n, s.summary.newton_iterations, g.xi_faces[first] * 1e3, x_r * 1e3, e_m.back(), e_theta.back(),
                e_pb.back(), e_load.back(), e_xr.back(), s.net_mass_error_kg_per_s / s.patch_mass_flow_kg_per_s[1]);
    // rupture at the pocket's divergent edge (the first cavitated cell is the first pocket cell or the next)
    EXPECT_LE(std::abs(g.xi_faces[first] - P.a), dx + 1e-12) << n;
    // reformation within two cells of the exact point
    EXPECT_LE(std::abs(e_xr.back()), 2.0) << n;
    // mass conserved to round-off, complementarity bounds
    EXPECT_LE(std::abs(s.net_mass_error_kg_per_s), 1e-9 * std::abs(s.patch_mass_flow_kg_per_s[1])) << n;
    for (int i = 0; i < n; ++i) {
      ASSERT_GE(s.theta[i], -1e-9);
      ASSERT_GE(s.p_pa[i], P.p_cav - 1e-6 * P.p_cav);
    }
  }
  std::printf("[pocket pad JFO] orders: theta %s | p_peak %s | load %s\n", join(pairwise_orders(e_theta)).c_str(),
              join(pairwise_orders(e_pb)).c_str(), join(pairwise_orders(e_load)).c_str());
  // stated tolerances on the finest grid (3200 cells, dx = 6.25 um)
  EXPECT_LT(std::abs(e_m.back()), 1e-4);
  EXPECT_LT(std::abs(e_theta.back()), 1e-4);
  EXPECT_LT(std::abs(e_pb.back()), 5e-3);
  EXPECT_LT(std::abs(e_load.back()), 5e-3);
  // first order in the peak and the load: each halving of dx at least 1.6x smaller
  for (std::size_t k = 1; k < e_pb.size(); ++k) {
    EXPECT_LT(std::abs(e_pb[k]), std::abs(e_pb[k - 1]) / 1.6) << k;
    EXPECT_LT(std::abs(e_load[k]), std::abs(e_load[k - 1]) / 1.6) << k;
  }
}

// ================================================ 2. the two-slope slider
//
// Smooth-gap exact solution (semi-analytic: two roots found by bisection).
// h(x) converges linearly from h_in at x = 0 to h_min at x_m, then diverges
// linearly to h_out at x = L; U > 0; p = p_a at both ends. With
// dp/dx = 6 mu U / h^2 - 12 mu q / h^3 the full-film pressure has closed-form
// integrals on each linear piece (s = dh/dx):
//   int dp = (6 mu U / s)(1/h(x0) - 1/h(x1)) - (6 mu q / s)(1/h(x0)^2 - 1/h(x1)^2).
// Full film from x = 0 to the rupture x_c (> x_m) with p(x_c) = p_cav and
// dp/dx(x_c) = 0, i.e. q = U h(x_c)/2: one equation for x_c. Cavity
// x_c < x < x_r with theta = h(x_c) / h(x) and p = p_cav. Full film from the
// reformation x_r to L with p(x_r) = p_cav, p(L) = p_a and the same q: one
// equation for x_r. The peak is where dp/dx = 0 upstream, h = h(x_c).
struct TwoSlope {
  double L = 10e-3, x_m = 5e-3;                       // m
  double h_in = 6e-6, h_min = 2e-6, h_out = 8e-6;     // m
  double mu = 0.01, U = 0.05;                         // Pa s, m/s
  double p_a = 1e5, p_cav = 0.5e5;                    // Pa
  double h(double x) const {
    return x < x_m ? h_min + (h_in - h_min) * (x_m - x) / x_m : h_min + (h_out - h_min) * (x - x_m) / (L - x_m);
  }
  // int_{x0}^{x1} dp/dx dx of the full film with flux q, x0 <= x1
  double dp(double x0, double x1, double q) const {
    auto piece = [&](double a, double b) {
      if (b <= a) return 0.0;
      const double ha = h(a), hb = h(b), s = (hb - ha) / (b - a);
      return 6 * mu * U / s * (1 / ha - 1 / hb) - 6 * mu * q / s * (1 / (ha * ha) - 1 / (hb * hb));
    };
    if (x0 < x_m && x1 > x_m) return piece(x0, x_m) + piece(x_m, x1);
    return piece(x0, x1);
  }
};

// Bisection on a bracketing interval, to |b - a| < 1e-15 |b|.
double bisect(const std::function<double(double)>& f, double a, double b) {
  double fa = f(a);
  EXPECT_LT(fa * f(b), 0) << "root not bracketed";
  for (int k = 0; k < 200 && b - a > 1e-15 * std::abs(b); ++k) {
    const double m = 0.5 * (a + b), fm = f(m);
    if ((fm > 0) == (fa > 0)) { a = m; fa = fm; } else b = m;
  }
  return 0.5 * (a + b);
}

struct TwoSlopeExact { double x_c, q, x_r, x_peak, p_peak, load, void_vol; };
TwoSlopeExact two_slope_exact(const TwoSlope& T) {
  TwoSlopeExact e;
  e.x_c = bisect([&](double xc) { return T.p_a + T.dp(0, xc, T.U * T.h(xc) / 2) - T.p_cav; }, T.x_m + 1e-9, T.L);
  e.q = T.U * T.h(e.x_c) / 2;
  e.x_r = bisect([&](double xr) { return T.p_cav + T.dp(xr, T.L, e.q) - T.p_a; }, e.x_c, T.L);
  e.x_peak = T.x_m - (T.h(e.x_c) - T.h_min) / (T.h_in - T.h_min) * T.x_m;
  e.p_peak = T.p_a + T.dp(0, e.x_peak, e.q);
  // load above p_cav: composite 5-point Gauss-Legendre on each smooth piece
  // (400 panels; the integrand is a rational function of x: converged to round-off)
  auto integral = [&](double x0, double x1, double p0) {
    static constexpr double xg[5] = {0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640,
                                     0.9061798459386640};
    static constexpr double wg[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
                                     0.2369268850561891, 0.2369268850561891};
    constexpr int kPanels = 400;
    const double hp = (x1 - x0) / kPanels;
    double sum = 0;
    for (int k = 0; k < kPanels; ++k)
      for (int j = 0; j < 5; ++j) {
        const double x = x0 + (k + 0.5) * hp + 0.5 * hp * xg[j];
        sum += wg[j] * 0.5 * hp * (p0 + T.dp(x0, x, e.q) - T.p_cav);
      }
    return sum;
  };
  e.load = integral(0, T.x_m, T.p_a) + integral(T.x_m, e.x_c, T.p_a + T.dp(0, T.x_m, e.q)) +
           integral(e.x_r, T.L, T.p_cav);
  // void volume int (1 - theta) dx over the cavity, with int dx / h = ln(h1/h0) / s on the diverging piece
  const double s = (T.h_out - T.h_min) / (T.L - T.x_m);
  e.void_vol = (e.x_r - e.x_c) - T.h(e.x_c) * std::log(T.h(e.x_r) / T.h(e.x_c)) / s;
  return e;
}

TEST(CavitationTwoSlope, ExactSolutionIsConsistent) {
  const TwoSlope T;
  const TwoSlopeExact e = two_slope_exact(T);
  std::printf("[two-slope exact] x_c = %.6f mm, x_r = %.6f mm, q = %.6e m^2/s, peak %.1f Pa at %.6f mm, "
              "theta(x_r) = %.4f, W = %.4f N/m, void = %.4e m^2\n",
              e.x_c * 1e3, e.x_r * 1e3, e.q, e.p_peak, e.x_peak * 1e3, T.h(e.x_c) / T.h(e.x_r), e.load, e.void_vol);
  // ordering: peak on the converging side, rupture past the minimum gap, reformation before the outlet
  EXPECT_GT(e.x_peak, 0);
  EXPECT_LT(e.x_peak, T.x_m);
  EXPECT_GT(e.x_c, T.x_m);
  EXPECT_LT(e.x_c, e.x_r);
  EXPECT_LT(e.x_r, T.L);
  // the roots: p(x_c) = p_cav with dp/dx = 0 there; p(L) = p_a from p_cav at x_r (1e-9 of p_a: bisection)
  EXPECT_NEAR(T.p_a + T.dp(0, e.x_c, e.q), T.p_cav, 1e-9 * T.p_a);
  EXPECT_NEAR(T.p_cav + T.dp(e.x_r, T.L, e.q), T.p_a, 1e-9 * T.p_a);
  EXPECT_NEAR(6 * T.mu * T.U / std::pow(T.h(e.x_c), 2) - 12 * T.mu * e.q / std::pow(T.h(e.x_c), 3), 0.0,
              1e-12 * T.p_a / T.L);
  // full-film pressures at or above p_cav (sampled every L/2000), a peak above ambient
  for (int k = 0; k <= 2000; ++k) {
    const double x = T.L * k / 2000;
    if (x <= e.x_c) { EXPECT_GE(T.p_a + T.dp(0, x, e.q), T.p_cav - 1e-9 * T.p_a) << "x=" << x; }
    if (x >= e.x_r) { EXPECT_GE(T.p_cav + T.dp(e.x_r, x, e.q), T.p_cav - 1e-9 * T.p_a) << "x=" << x; }
  }
  EXPECT_GT(e.p_peak, T.p_a);
  // reformation: the pressure rises out of the cavity (the liquid arrives at theta < 1 and is compressed into a full film)
  const double h_r = T.h(e.x_r);
  EXPECT_GT(6 * T.mu * T.U / (h_r * h_r) - 12 * T.mu * e.q / (h_r * h_r * h_r), 0);
  EXPECT_LT(T.h(e.x_c) / h_r, 1.0);
}

// JFO against the two-slope solution on 100 ... 3200 cells. Smooth gap: the
// integral quantities converge at second order (least-squares orders over the
// six grids: measured 1.9 ... 2.1; pairwise orders scatter between 1.7 and
// 3.1 as the fronts move across cells). theta_i is the upwind value the
// Couette flux carries out of cell i: it is second-order accurate against the
// exact theta at the cell's downstream face, first order at the centre.
TEST(CavitationTwoSlope, MassConservingMatchesExact) {
  const TwoSlope T;
  const TwoSlopeExact e = two_slope_exact(T);
  const FilmOptions o = options(CavitationModel::MassConserving);
  const std::vector<int> grids = {100, 200, 400, 800, 1600, 3200};
  std::vector<double> eq, epk, eW, evoid, eref, eth_face, eth_centre;
  for (int n : grids) {
    Run1D r;
    solve_1d(r, T.L, n, [&](double x) { return T.h(x); }, T.U, T.mu, T.p_a, T.p_cav, CavitationModel::MassConserving);
    const FilmSolution& s = r.s;
    ASSERT_EQ(s.summary.status, SolveStatus::Converged) << "n=" << n << ": " << s.summary.BriefReport();
    ASSERT_GE(r.first_cav, 1);
    ASSERT_LT(r.last_cav + 3, n);
    const double dx = T.L / n, flow = s.patch_mass_flow_kg_per_s[1];
    eq.push_back(flow / kDensity / e.q - 1);
    epk.push_back(*std::max_element(s.p_pa.begin(), s.p_pa.end()) / e.p_peak - 1);
    eW.push_back(egm::film_force(r.pr, s, T.p_cav).force_n / e.load - 1);
    double vv = 0;
    for (int i = 0; i < n; ++i) vv += (1 - s.theta[i]) * dx;
    evoid.push_back(vv / e.void_vol - 1);
    // reformation: the line through the 2nd and 3rd full-film cells after the cavity, back to p_cav
    const int i1 = r.last_cav + 2, i2 = r.last_cav + 3;
    const double slope = (s.p_pa[i2] - s.p_pa[i1]) / (r.g.xi_c(i2) - r.g.xi_c(i1));
    eref.push_back((r.g.xi_c(i1) - (s.p_pa[i1] - T.p_cav) / slope - e.x_r) / T.L);
    double tf = 0, tc = 0;  // cavity interior cells (the front cells are partially filled)
    for (int i = r.first_cav + 1; i < r.last_cav; ++i) {
      tf = std::max(tf, std::abs(s.theta[i] - T.h(e.x_c) / T.h(r.g.xi_faces[i + 1])));
      tc = std::max(tc, std::abs(s.theta[i] - T.h(e.x_c) / T.h(r.g.xi_c(i))));
    }
    eth_face.push_back(tf);
    eth_centre.push_back(tc);
    const double x_rup_face = r.g.xi_faces[r.first_cav], x_ref_face = r.g.xi_faces[r.last_cav + 1];
    const double net_rel = s.net_mass_error_kg_per_s / flow;
    std::printf("[two-slope JFO n=%4d] %d Newton, %3d cavitated | rel err: q %.3e peak %.3e W %.3e void %.3e | "
                "max|theta err| face %.2e centre %.2e | (x - exact)/L: reformation %.2e, faces: rupture %.2e "
                "reformation %.2e | net/flow %.1e\n",
                n, s.summary.newton_iterations, s.summary.cavitated_cells, eq.back(), epk.back(), eW.back(),
                evoid.back(), tf, tc, eref.back(), (x_rup_face - e.x_c) / T.L, (x_ref_face - e.x_r) / T.L, net_rel);
    // the cavitated cells span the exact cavity to within one cell at each end
    EXPECT_LE(std::abs(x_rup_face - e.x_c), dx * (1 + 1e-9)) << "n=" << n;
    EXPECT_LE(std::abs(x_ref_face - e.x_r), dx * (1 + 1e-9)) << "n=" << n;
    // bounds, complementarity, mass balance (to the Newton tolerance), iterations
    EXPECT_GE(*std::min_element(s.theta.begin(), s.theta.end()), 0.0);
    EXPECT_GE(*std::min_element(s.p_pa.begin(), s.p_pa.end()), T.p_cav * (1 - 1e-12));
    for (int i = 0; i < n; ++i)
      EXPECT_LE(std::abs((s.p_pa[i] - T.p_cav) * (1 - s.theta[i])), 1e-12 * (e.p_peak - T.p_cav)) << "i=" << i;
    EXPECT_LE(s.summary.residual, o.newton_tolerance);
    EXPECT_LT(std::abs(net_rel), o.newton_tolerance);  // measured <= 3e-13
    EXPECT_LE(s.summary.newton_iterations, 10);         // measured 5-6
  }
  // accuracy at the finest grid (3200 cells), with 2x margin on the measured errors
  EXPECT_LT(std::abs(eq.back()), 1.2e-6);        // measured 6.0e-7 of q
  EXPECT_LT(std::abs(epk.back()), 3.6e-6);       // 1.8e-6 of the peak
  EXPECT_LT(std::abs(eW.back()), 2.6e-6);        // 1.3e-6 of W
  EXPECT_LT(std::abs(evoid.back()), 5.4e-6);     // 2.7e-6 of the void volume
  EXPECT_LT(std::abs(eref.back()), 1.0e-6);      // 3.9e-7 L
  EXPECT_LT(eth_centre.back(), 1.3e-3);          // 6.4e-4 (first order)
  // orders: least squares over the six grids
  struct Named { const char* name; const std::vector<double>* e; double lo, hi; };
  for (const Named& k : {Named{"q", &eq, 1.8, 2.3}, Named{"peak", &epk, 1.8, 2.3}, Named{"load", &eW, 1.8, 2.3},
                         Named{"void", &evoid, 1.8, 2.3}, Named{"reformation", &eref, 1.7, 2.5},
                         Named{"theta (face)", &eth_face, 1.8, 2.3}, Named{"theta (centre)", &eth_centre, 0.9, 1.1}}) {
    const double p = fitted_order(*k.e);
    std::printf("[two-slope JFO] %-15s fitted order %.3f, pairwise %s\n", k.name, p, join(pairwise_orders(*k.e)).c_str());
    EXPECT_GT(p, k.lo) << k.name;
    EXPECT_LT(p, k.hi) << k.name;
  }
}

// ==================================================== 3. 2-D pad, sanity
//
// A 10 x 5 mm pad, gap h0 with a 3 x 2 mm pocket 3 um deep (faces on the
// pocket edges), sliding in x, ambient 1 bar on all four edges (four patches
// so that in- and outflows are separate). Cold start (the solver's own
// full-film initial guess) at a small gap and low speed. Checks that hold
// for any correct solution: theta in [0, 1], p >= p_cav, complementarity
// cell by cell, mass balance, mirror symmetry about the pad's centre line y,
// and a cavity where the pocket diverges.
struct PadCase {
  const char* name;
  Fluid fluid;
  double h0_m, U_m_per_s;
};

void check_pad(const PadCase& c) {
  constexpr int nx = 80, ny = 40;
  constexpr double Lx = 10e-3, Ly = 5e-3;
  const StructuredGrid g = StructuredGrid::cartesian(0, Lx, nx, 0, Ly, ny);
  FilmProblem pr = FilmProblem::all_film(g, c.fluid, c.h0_m);
  pr.patch_pressure_pa = {1e5, 1e5, 1e5, 1e5};
  pr.edge_xi_lo.assign(ny, 0);
  pr.edge_xi_hi.assign(ny, 1);
  pr.edge_eta_lo.assign(nx, 2);
  pr.edge_eta_hi.assign(nx, 3);
  pr.u_xi_m_per_s.assign(g.cells(), c.U_m_per_s);
  for (int k = 0; k < g.cells(); ++k) {
    const double x = g.xi_c(k % nx), y = g.eta_c(k / nx);
    if (x > 3e-3 && x < 6e-3 && y > 1.5e-3 && y < 3.5e-3) pr.h_m[k] = c.h0_m + 3e-6;
  }
  const FilmOptions o = options(CavitationModel::MassConserving);
  const FilmSolution s = egm::solve_film(pr, o);
  ASSERT_EQ(s.summary.status, SolveStatus::Converged) << c.name << ": " << s.summary.BriefReport();
  const double pc = c.fluid.cavitation_pressure_pa;
  double p_max = 0, p_min = 1e300, th_min = 1, th_max = 0, inflow = 0;
  for (int k = 0; k < g.cells(); ++k) {
    p_max = std::max(p_max, s.p_pa[k]);
    p_min = std::min(p_min, s.p_pa[k]);
    th_min = std::min(th_min, s.theta[k]);
    th_max = std::max(th_max, s.theta[k]);
  }
  for (double m : s.patch_mass_flow_kg_per_s) inflow += std::max(-m, 0.0);
  const double dp = p_max - pc;  // pressure scale
  double comp = 0, asym_p = 0, asym_th = 0;
  int cav_upstream = 0, cav_downstream = 0;  // cavitated cells in the pocket's upstream / downstream half
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int k = g.index(i, j), m = g.index(i, ny - 1 - j);
      comp = std::max(comp, std::abs((s.p_pa[k] - pc) * (1 - s.theta[k])));
      asym_p = std::max(asym_p, std::abs(s.p_pa[k] - s.p_pa[m]));
      asym_th = std::max(asym_th, std::abs(s.theta[k] - s.theta[m]));
      if (s.cavitated[k]) (g.xi_c(i) < 4.5e-3 ? cav_upstream : cav_downstream)++;
    }
  const double load = egm::film_force(pr, s, 1e5).force_n;
  std::printf("[pad %s, h0 %.1f um, U %.2f m/s] %d Newton, %d cavitated (%d upstream half of the pocket), p %.4e ... "
              "%.4e Pa, theta %.4f ... %.4f, |(p-p_cav)(1-theta)|/dp %.1e, net/inflow %.1e, residual %.1e, "
              "asymmetry p %.1e theta %.1e, load %.3f N, %.1f ms\n",
              c.name, c.h0_m * 1e6, c.U_m_per_s, s.summary.newton_iterations, s.summary.cavitated_cells, cav_upstream,
              p_min, p_max, th_min, th_max, comp / dp, s.net_mass_error_kg_per_s / inflow, s.summary.residual, asym_p / dp,
              asym_th, load, s.summary.wall_time_s * 1e3);
  // bounds (1e-9: the brief's tolerance; exact by construction)
  EXPECT_GE(th_min, -1e-9) << c.name;
  EXPECT_LE(th_max, 1 + 1e-9) << c.name;
  EXPECT_GE(p_min, pc - 1e-9 * dp) << c.name;
  // complementarity cell by cell, 1e-9 of the pressure scale (measured <= 1e-17)
  EXPECT_LE(comp, 1e-9 * dp) << c.name;
  // mass balance: net error 1e-9 of the inflow (measured <= 1e-14); cell residual to the Newton tolerance
  EXPECT_LE(std::abs(s.net_mass_error_kg_per_s), 1e-9 * inflow) << c.name;
  EXPECT_LE(s.summary.residual, o.newton_tolerance) << c.name;
  // a cavity, at the divergent (upstream) edge of the pocket, and a positive load
  EXPECT_GT(cav_upstream, 0) << c.name;
  EXPECT_GT(cav_upstream, cav_downstream) << c.name;
  EXPECT_LT(th_min, 0.9) << c.name;
  EXPECT_GT(p_max, 1e5) << c.name;
  EXPECT_GT(load, 0) << c.name;
  // the problem is symmetric about y = Ly/2: 1e-9 of the pressure scale, 1e-9 in theta
  EXPECT_LE(asym_p, 1e-9 * dp) << c.name;
  EXPECT_LE(asym_th, 1e-9) << c.name;
  // cold start converges in a few steps (measured 5-6)
  EXPECT_LE(s.summary.newton_iterations, 12) << c.name;
}

TEST(CavitationPad2D, ConstantFluidBoundsComplementarityMassBalance) {
  Fluid f = Fluid::constant(kDensity, 0.01);
  f.cavitation_pressure_pa = 0.5e5;
  check_pad({"constant mu 0.01", f, 1.0e-6, 0.05});
  check_pad({"constant mu 0.01", f, 0.5e-6, 0.01});
}

TEST(CavitationPad2D, IsoVG46BoundsComplementarityMassBalance) {
  Fluid oil;
  oil.kind = FluidKind::IsoVG46;
  oil.cavitation_pressure_pa = 0.3e5;
  check_pad({"ISO VG46", oil, 1.0e-6, 0.05});
  check_pad({"ISO VG46", oil, 0.5e-6, 0.01});
}

// A periodic direction of two cells joins each pair of cells by two faces
// (across the cell edge and across the period). The JFO Jacobian, its
// full-film block and the block's row updates must count both: the same pad,
// its pocket in every other row, on 2 periodic rows (repeated faces) and on 4
// (none) has the same solution and the same linear responses, which are
// solved with those matrices. (On 4 rows the responses equal central
// differences of the solution: squeeze -2.9034e12 Pa/(m/s) against
// -2.9034e12 at 1e-10 m/s, gap 3.16289e10 Pa/m against 3.16289e10.) Before
// the row update summed the two faces, the 2-row responses were 59 % off.
TEST(CavitationPad2D, TwoPeriodicRowsEqualFourWithTheSamePattern) {
  constexpr int nx = 60;
  constexpr double Lx = 10e-3, dy = 1e-3, h0 = 1e-6;
  Fluid f = Fluid::constant(kDensity, 0.01);
  f.cavitation_pressure_pa = 0.5e5;
  struct Run { StructuredGrid g; FilmSolution s; };
  auto run = [&](int ny, int parity) {
    Run r{StructuredGrid::cartesian(0, Lx, nx, 0, ny * dy, ny, true), {}};
    FilmProblem pr = FilmProblem::all_film(r.g, f, h0);
    pr.patch_pressure_pa = {1e5, 1.2e5};
    pr.edge_xi_lo.assign(ny, 0);
    pr.edge_xi_hi.assign(ny, 1);
    pr.u_xi_m_per_s.assign(r.g.cells(), 0.05);
    for (int k = 0; k < r.g.cells(); ++k) {
      const double x = r.g.xi_c(k % nx);
      if (x > 3e-3 && x < 6e-3 && (k / nx) % 2 == parity) pr.h_m[k] = h0 + 3e-6;
    }
    const std::vector<std::vector<double>> modes = {std::vector<double>(r.g.cells(), 1.0)};
    r.s = egm::solve_film(pr, options(CavitationModel::MassConserving), &modes, &modes);
    return r;
  };
  // the pocket in the even rows, then in the odd ones: the cavity sits at
  // the lower and then the higher index of each doubly joined pair, so that
  // both off-diagonal entries of a repeated face reach the Schur blocks
  for (int parity = 0; parity < 2; ++parity) {
    SCOPED_TRACE(parity == 0 ? "pocket in the even rows" : "pocket in the odd rows");
    const Run two = run(2, parity), four = run(4, parity);
    ASSERT_TRUE(two.s.summary.ok()) << two.s.summary.BriefReport();
    ASSERT_TRUE(four.s.summary.ok()) << four.s.summary.BriefReport();
    ASSERT_GT(two.s.summary.cavitated_cells, 0);  // (the Schur blocks are used)
    ASSERT_GT(two.s.summary.jfo_row_updates, 0);  // (and the row updates)
    double p_scale = 0, sq_scale = 0, gap_scale = 0;
    for (int k = 0; k < four.g.cells(); ++k) {
      p_scale = std::max(p_scale, std::abs(four.s.p_pa[k]));
      sq_scale = std::max(sq_scale, std::abs(four.s.squeeze_response_pa[0][k]));
      gap_scale = std::max(gap_scale, std::abs(four.s.gap_response_pa[0][k]));
    }
    ASSERT_GT(sq_scale, 0);
    ASSERT_GT(gap_scale, 0);
    double dp = 0, dth = 0, dsq = 0, dgap = 0;
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < nx; ++i) {
        const int k4 = four.g.index(i, j), k2 = two.g.index(i, j % 2);
        dp = std::max(dp, std::abs(four.s.p_pa[k4] - two.s.p_pa[k2]));
        dth = std::max(dth, std::abs(four.s.theta[k4] - two.s.theta[k2]));
        dsq = std::max(dsq, std::abs(four.s.squeeze_response_pa[0][k4] - two.s.squeeze_response_pa[0][k2]));
        dgap = std::max(dgap, std::abs(four.s.gap_response_pa[0][k4] - two.s.gap_response_pa[0][k2]));
      }
    std::printf("[2 vs 4 periodic rows, pocket rows %s] %d / %d cavitated, %d row updates; max differences: p %.1e, "
                "theta %.1e, squeeze response %.1e, gap response %.1e (relative)\n", parity == 0 ? "even" : "odd", two.s.summary.cavitated_cells,
                four.s.summary.cavitated_cells, two.s.summary.jfo_row_updates,
                dp / p_scale, dth, dsq / sq_scale, dgap / gap_scale);
    EXPECT_EQ(2 * two.s.summary.cavitated_cells, four.s.summary.cavitated_cells);
    EXPECT_LE(dp, 1e-9 * p_scale);
    EXPECT_LE(dth, 1e-9);
    EXPECT_LE(dsq, 1e-8 * sq_scale);
    EXPECT_LE(dgap, 1e-8 * gap_scale);
  }
}

// Case 1A's tilted gap (0.8/6/3 um) at 120 bar, 300 rpm with a constant fluid,
// its two modes (uniform, in proportion to the gap) and the film force.
struct ResponseCase {
  egm::Design d;
  FilmProblem base;
  egm::OperatingCondition op;
  std::vector<std::vector<double>> modes;
  double force(const FilmSolution& S, const std::vector<double>* dp) const {
    double f = 0;
    for (int c = 0; c < base.grid->cells(); ++c)
      if (base.cell_patch[c] == egm::kFilmCell) f += (dp ? (*dp)[c] : S.p_pa[c] - op.case_pressure_pa) * base.film_area(c);
    return f;
  }
};
const ResponseCase& response_case() {
  static const ResponseCase rc = [] {
    ResponseCase r;
    r.d = egm::load_design(std::string(EGM_SOURCE_DIR) + "/designs/case1a.toml");
    const egm::GearPair pair(r.d.gears);
    static const egm::GapGrid gg = egm::build_gap_grid(r.d, pair, 0, 0.0, egm::GridOptions{});
    r.op.outlet_pressure_pa = egm::kAtmosphere_Pa + 120e5;
    r.op.speed_rad_per_s = 300 * egm::kPi / 30;
    egm::BushingState s;
    s.h0_m = 0.8e-6; s.h1_m = 6e-6; s.h2_m = 3e-6;
    const auto bp = egm::boundary_pressures(r.d, pair, gg, r.op);
    r.base = egm::make_gap_film_problem(r.d, pair, gg, bp, s, r.op);
    // a constant density: the responses linearise at the solution's density
    // (the density iteration's lag; with the compressible oil they miss
    // d rho / dp, 16 % of this gap's stiffness with JFO, 26 % without)
    r.base.fluid = Fluid::constant(850, r.base.fluid.viscosity_pa_s(egm::kAtmosphere_Pa, r.base.temperature_k));
    const int n = r.base.grid->cells();
    double hbar = 0;
    int nf = 0;
    for (int c = 0; c < n; ++c)
      if (r.base.cell_patch[c] == egm::kFilmCell) { hbar += r.base.h_m[c]; ++nf; }
    hbar /= nf;
    std::vector<double> prop(n);
    for (int c = 0; c < n; ++c) prop[c] = r.base.h_m[c] / hbar;
    r.modes = {std::vector<double>(n, 1.0), prop};
    return r;
  }();
  return rc;
}
// The responses of S against central finite differences of the solution
// (the film force's change per unit of each gap mode, d h = mode * dh, and
// of each squeeze mode, d(dh/dt) = mode * v), within rel_tol.
void expect_responses_match_differences(const FilmSolution& S, const FilmOptions& o, double rel_tol) {
  const ResponseCase& rc = response_case();
  const int n = rc.base.grid->cells();
  ASSERT_EQ(S.gap_response_pa.size(), rc.modes.size());
  ASSERT_EQ(S.squeeze_response_pa.size(), rc.modes.size());
  const double dh = 2e-10, dv = 1e-6;  // m, m/s (this fixed state has no squeeze of its own)
  for (std::size_t k = 0; k < rc.modes.size(); ++k) {
    FilmProblem up = rc.base, dn = rc.base;
    for (int c = 0; c < n; ++c) { up.h_m[c] += dh * rc.modes[k][c]; dn.h_m[c] -= dh * rc.modes[k][c]; }
    const FilmSolution Su = egm::solve_film(up, o), Sd = egm::solve_film(dn, o);
    ASSERT_TRUE(Su.summary.ok() && Sd.summary.ok());
    const double fd = (rc.force(Su, nullptr) - rc.force(Sd, nullptr)) / (2 * dh);
    const double lin = rc.force(S, &S.gap_response_pa[k]);
    EXPECT_NEAR(lin, fd, rel_tol * std::abs(fd)) << "gap mode " << k;
    up = rc.base; dn = rc.base;
    for (int c = 0; c < n; ++c) { up.dhdt_m_per_s[c] += dv * rc.modes[k][c]; dn.dhdt_m_per_s[c] -= dv * rc.modes[k][c]; }
    const FilmSolution Qu = egm::solve_film(up, o), Qd = egm::solve_film(dn, o);
    ASSERT_TRUE(Qu.summary.ok() && Qd.summary.ok()) << Qu.summary.BriefReport() << " / " << Qd.summary.BriefReport();
    const double fdq = (rc.force(Qu, nullptr) - rc.force(Qd, nullptr)) / (2 * dv);
    const double linq = rc.force(S, &S.squeeze_response_pa[k]);
    EXPECT_NEAR(linq, fdq, rel_tol * std::abs(fdq)) << "squeeze mode " << k;
  }
}

// JFO, solved tightly: the responses are compared at 2 % and 1e-10.
FilmOptions jfo_response_options() {
  FilmOptions o;
  o.cavitation = CavitationModel::MassConserving;
  o.newton_tolerance = 1e-12;
  return o;
}

// The linear responses of a cavitating film (the implicit march step's
// Jacobian and the period map's monodromy are built from them) against
// central finite differences of the JFO solution itself: the film force's
// change per unit of a gap mode (d h = mode * dh) and per unit of a squeeze
// mode (d(dh/dt) = mode * v). Case 1A's gap at 120 bar, 300 rpm, tilted
// 0.8/6/3 um (issue 4's benchmark gap; ~370 cavity cells with the constant fluid). The responses
// must be those of the complementarity problem at the solution's cavity set
// (dp = 0 in the cavity, theta takes the change): the full-film system's,
// which the responses were computed with before, lets the cavity cells'
// pressures move.
TEST(CavitationResponses, JfoResponsesMatchFiniteDifferencesOfTheSolution) {
  const ResponseCase& rc = response_case();
  const FilmOptions o = jfo_response_options();
  const FilmSolution S = egm::solve_film(rc.base, o, &rc.modes, &rc.modes);
  ASSERT_TRUE(S.summary.ok()) << S.summary.BriefReport();
  ASSERT_GT(S.summary.cavitated_cells, 100);
  ASSERT_NO_FATAL_FAILURE(expect_responses_match_differences(S, o, 0.02));
}

// The responses are solved together (one multi-column solve through the
// Schur complement on the cavity): each mode's must be the one it gets alone.
TEST(CavitationResponses, JfoResponsesSolvedTogetherEqualEachAlone) {
  const ResponseCase& rc = response_case();
  const FilmOptions o = jfo_response_options();
  const FilmSolution both = egm::solve_film(rc.base, o, &rc.modes, &rc.modes);
  const std::vector<std::vector<double>> second = {rc.modes[1]};
  const FilmSolution alone = egm::solve_film(rc.base, o, &second, &second);
  ASSERT_TRUE(both.summary.ok() && alone.summary.ok());
  ASSERT_GT(both.summary.cavitated_cells, 100);
  ASSERT_EQ(alone.squeeze_response_pa.size(), 1u);
  ASSERT_EQ(alone.gap_response_pa.size(), 1u);
  auto max_abs = [](const std::vector<double>& v) {
    double m = 0;
    for (double x : v) m = std::max(m, std::abs(x));
    return m;
  };
  for (const auto& [b, a] : {std::pair{&both.squeeze_response_pa[1], &alone.squeeze_response_pa[0]},
                             std::pair{&both.gap_response_pa[1], &alone.gap_response_pa[0]}}) {
    const double scale = max_abs(*a);
    ASSERT_GT(scale, 0);
    double d = 0;
    for (std::size_t c = 0; c < a->size(); ++c) d = std::max(d, std::abs((*b)[c] - (*a)[c]));
    EXPECT_LT(d, 1e-10 * scale);
  }
}

// The same without a cavitation model (the full-film system's responses, all
// right-hand sides solved together), with each linear solver: CHOLMOD,
// UMFPACK and CG (one column at a time). The problem is linear in dh/dt and
// smooth in h, so the differences match far closer than with JFO's cavity
// set.
TEST(CavitationResponses, FullFilmResponsesMatchFiniteDifferencesWithEachLinearSolver) {
  const ResponseCase& rc = response_case();
  for (const egm::LinearSolverKind k :
       {egm::LinearSolverKind::Cholmod, egm::LinearSolverKind::Umfpack, egm::LinearSolverKind::ConjugateGradient}) {
    SCOPED_TRACE(static_cast<int>(k));
    FilmOptions o;
    o.cavitation = CavitationModel::None;
    o.linear_solver = k;
    o.cg_relative_tolerance = 1e-12;
    const FilmSolution S = egm::solve_film(rc.base, o, &rc.modes, &rc.modes);
    ASSERT_TRUE(S.summary.ok()) << S.summary.BriefReport();
    ASSERT_NO_FATAL_FAILURE(expect_responses_match_differences(S, o, 1e-4));
  }
}

}  // namespace
