// Fixed-gap evaluation of a design (seed §4.2): scaling laws of the whole
// gap, the mass balance, and the `egmopt evaluate` command end to end.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "egm/design_io.hpp"
#include "egm/fixed_gap.hpp"
#include "egm/flow_factors.hpp"
#include "egm/gap.hpp"
#include "egm/image.hpp"
#include "egm/io.hpp"

#include <png.h>
#include <limits>

#include <algorithm>
#include <cstdio>

using namespace egm;
namespace fs = std::filesystem;

namespace {
const std::string kDesigns = std::string(EGM_SOURCE_DIR) + "/designs/";

OperatingCondition op_at(double p_bar, double rpm) {
  OperatingCondition op;
  op.outlet_pressure_pa = kAtmosphere_Pa + p_bar * 1e5;
  op.speed_rad_per_s = rpm * kPi / 30;
  return op;
}
BushingState uniform(double h) {
  BushingState s;
  s.h0_m = s.h1_m = s.h2_m = h;
  return s;
}
}  // namespace

// At a uniform gap the pressure field does not depend on h (Laplace problem
// with the same Dirichlet data; the Couette flux U h/2 is divergence-free),
// so the drain leakage -- pure Poiseuille flow into the bore -- scales as h^3
// (seed §5.3, finding 5). Exact for an incompressible fluid; ISO VG46's
// compressibility perturbs it through the Couette term only.
TEST(FixedGap, DrainLeakageScalesAsHCubed) {
  const Design d = load_design(kDesigns + "case1b.toml");
  FixedGapOptions o;
  o.film.flow_factors = false;  // smooth surfaces: flow factors would add their own h-dependence
  const auto op = op_at(100, 1000);
  const double q2 = evaluate_fixed_gap(d, op, uniform(2e-6), 0.05, o).drain_leakage_m3_per_s;
  const double q4 = evaluate_fixed_gap(d, op, uniform(4e-6), 0.05, o).drain_leakage_m3_per_s;
  const double q8 = evaluate_fixed_gap(d, op, uniform(8e-6), 0.05, o).drain_leakage_m3_per_s;
  ASSERT_GT(q2, 0);
  constexpr double kRelTol = 3e-4;  // of the h^3 ratio (compressibility; measured 1.1e-4 and 2.9e-5)
  EXPECT_NEAR(q4 / q2 / 8.0, 1.0, kRelTol);
  EXPECT_NEAR(q8 / q4 / 8.0, 1.0, kRelTol);
  // Constant fluid: exact to round-off.
  Design dc = d;
  dc.fluid = Fluid::constant(850, 0.026);
  const double c2 = evaluate_fixed_gap(dc, op, uniform(2e-6), 0.05, o).drain_leakage_m3_per_s;
  const double c4 = evaluate_fixed_gap(dc, op, uniform(4e-6), 0.05, o).drain_leakage_m3_per_s;
  EXPECT_NEAR(c4 / c2 / 8.0, 1.0, 1e-12);  // (measured 2e-16)
}

// With no pressure difference the torque is pure Couette shear,
// T = sum r mu omega r / h dA, so T h is constant (seed 2.33-2.34); and it
// equals the closed-form annulus integral over the film area within the
// area error of the grid.
TEST(FixedGap, CouetteTorqueScalesAsOneOverH) {
  Design d = load_design(kDesigns + "case1b.toml");
  d.fluid = Fluid::constant(850, 0.026);
  FixedGapOptions o;
  o.film.flow_factors = false;
  const auto op = op_at(0, 1500);
  const auto r2 = evaluate_fixed_gap(d, op, uniform(2e-6), 0.05, o);
  const auto r5 = evaluate_fixed_gap(d, op, uniform(5e-6), 0.05, o);
  ASSERT_TRUE(r2.ok) << r2.message;
  EXPECT_NEAR(r5.torque_n_m * 5e-6 / (r2.torque_n_m * 2e-6), 1.0, 1e-9);
  // T = mu omega / h * sum r^2 dA over film cells (polar moment of the film area)
  const auto& g0 = r2.gears[0];
  const StructuredGrid& G = g0.gap->grid;
  double J = 0;
  for (int c = 0; c < G.cells(); ++c)
    if (g0.problem.cell_patch[c] == kFilmCell) J += std::pow(G.xi_c(c % G.n_xi()), 2) * g0.problem.film_area(c);
  EXPECT_NEAR(g0.torque_n_m / (0.026 * op.speed_rad_per_s / 2e-6 * J), 1.0, 1e-9);
  // and the shear power, -sum tau . U dA of the film, is mu omega^2 J / h
  EXPECT_NEAR(g0.shear_power_w / (0.026 * op.speed_rad_per_s * op.speed_rad_per_s / 2e-6 * J), 1.0, 1e-9);
  // no pressure difference -> no leakage
  EXPECT_LT(std::abs(r2.drain_leakage_m3_per_s), 1e-15);
}

// The average-flow model tends to the smooth one as h/sigma grows (docs/model.md
// §4). At a uniform gap only the pressure flow crosses the drain (the Couette
// and shear flows run around the gear and are divergence-free there), so the
// drain leakage of the mixed model is phi_x(H) times the smooth model's,
// Patir-Cheng phi_x = 1 - 0.9 exp(-0.56 H): at h = 24 sigma 1 - 1.3e-6.
TEST(FixedGap, MixedTendsToFullFilmAtLargeGap) {
  const Design d = load_design(kDesigns + "case1b.toml");
  FixedGapOptions mixed, full;
  full.film.flow_factors = false;
  const auto op = op_at(100, 1000);
  const double sigma = std::hypot(d.gears.roughness_rq_m, d.bushing.roughness_rq_m);
  for (double h : {1.5e-6, 3e-6, 6e-6, 12e-6}) {
    const double qm = evaluate_fixed_gap(d, op, uniform(h), 0.05, mixed).drain_leakage_m3_per_s;
    const double qf = evaluate_fixed_gap(d, op, uniform(h), 0.05, full).drain_leakage_m3_per_s;
    const double phi = flow::phi_x(h / sigma);
    std::printf("  h/sigma %g: leakage ratio - 1 = %.4e, phi_x - 1 = %.4e\n", h / sigma, qm / qf - 1, phi - 1);
    // measured 3.0e-5 at H = 3 (the asperities' share of the compliance), 1.4e-10 at H = 24
    EXPECT_NEAR(qm / qf / phi, 1.0, 1e-4) << "h = " << h;
  }
}

// Every patch flow is accounted: the discrete mass balance closes (the seed's
// net flow error, Table 4.2) to round-off, also with a tilted gap and shaping.
TEST(FixedGap, NetFlowErrorIsRoundOff) {
  Design d = load_design(kDesigns + "case1b.toml");
  d.shaping.step_fraction = 0.5;
  d.shaping.wedge_depth_m = 2e-6;
  BushingState s;
  s.h0_m = 2e-6; s.h1_m = 4e-6; s.h2_m = 6e-6;
  s.dh0_m_per_s = 1e-5;  // and squeezing
  const auto r = evaluate_fixed_gap(d, op_at(150, 2000), s, 0.1, FixedGapOptions{});
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_LT(r.net_flow_error, 1e-12);  // of the drain leakage (measured 2.1e-13)
  EXPECT_GT(r.drain_leakage_m3_per_s, 0);
  EXPECT_GT(r.shear_power_w, 0);
  // the film pushes the bushing away and its resultant lies on the delivery (-y) side
  EXPECT_GT(r.film_force_n, 0);
  EXPECT_LT(r.film_force_point_m.y, 0);
}

TEST(FixedGap, EvaluateCommandWritesOutputs) {
  const fs::path out = fs::temp_directory_path() / "egm_fixed_gap_cli";
  fs::remove_all(out);
  const std::string cmd = std::string(EGM_BINARY_DIR) + "/egmopt evaluate " + kDesigns +
                          "case1b.toml --op pressure_bar=100,speed_rpm=1000 --fixed-gap-um 2,4,3 --angle 5 --out " +
                          out.string() + " > " + (out.string() + ".txt");
  const int rc = std::system(cmd.c_str());
  ASSERT_EQ(WEXITSTATUS(rc), 0);
  for (const char* f : {"summary.json", "fields.vtk", "h.png", "p.png"}) EXPECT_TRUE(fs::exists(out / f)) << f;
  std::ifstream in(out / "summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_TRUE(j["ok"].get<bool>());
  EXPECT_GT(j["interface"]["drain_leakage_l_per_min"].get<double>(), 0);
  EXPECT_GT(j["interface"]["shear_power_w"].get<double>(), 0);
  EXPECT_EQ(j["gears"].size(), 2u);
  EXPECT_EQ(j["gears"][0]["patches"][0]["name"], "drain");
  EXPECT_DOUBLE_EQ(j["shaft_angle_deg"].get<double>(), 5.0);
  EXPECT_NEAR(j["machine"]["shear_power_w"].get<double>(), 2 * j["interface"]["shear_power_w"].get<double>(), 1e-9);
}

// Energy balance of the film (full film, incompressible, steady): the power
// the gear puts in (shear) plus the hydraulic power the ports put in
// (-sum p Q, which is negative where the gear pumps fluid up a pressure
// difference) equals the viscous dissipation
//   Phi = int [ h^3 |grad p|^2 / (12 mu) + mu |U|^2 / h ] dA
// (depth-integrated mu (du/dz)^2 of the Couette-Poiseuille profile; the cross
// term integrates to zero).
TEST(FixedGap, PowerBalanceEqualsViscousDissipation) {
  Design d = load_design(kDesigns + "case1b.toml");
  d.fluid = Fluid::constant(850, 0.026);
  FixedGapOptions o;
  o.film.flow_factors = false;
  BushingState s;
  s.h0_m = 2e-6; s.h1_m = 4e-6; s.h2_m = 6e-6;
  for (int refine = 0; refine <= 1; ++refine) {
    o.grid.refine = refine;
    const auto r = evaluate_fixed_gap(d, op_at(100, 1500), s, 0.05, o);
    ASSERT_TRUE(r.ok) << r.message;
    double phi = 0;
    for (const auto& g : r.gears) {
      const StructuredGrid& G = g.gap->grid;
      for (int c = 0; c < G.cells(); ++c) {
        if (g.problem.cell_patch[c] != kFilmCell) continue;
        const double h = g.problem.h_m[c], u = g.problem.u_eta_m_per_s[c];
        const double gp2 = std::pow(g.film.dpdxi_pa_per_m[c], 2) + std::pow(g.film.dpdeta_pa_per_m[c], 2);
        phi += (h * h * h * gp2 / (12 * 0.026) + 0.026 * u * u / h) * g.problem.film_area(c);
      }
    }
    const double balance = r.shear_power_w + r.leakage_power_w;
    // of the dissipation; discretisation error of the cell gradients
    EXPECT_NEAR(balance / phi, 1.0, 2e-3) << "refine " << refine;  // measured 7e-5 and 5e-4
    std::printf("refine %d: shear %.4f W + leakage %.4f W = %.4f W; dissipation %.4f W (%.2e)\n", refine,
                r.shear_power_w, r.leakage_power_w, balance, phi, balance / phi - 1);
  }
}

// The mixed model reduces to the smooth full-film one at large H = h/sigma
// (docs/model.md §4, issue 5): with equal roughness on both surfaces (no shear
// flow factor) and H > 6 everywhere, the pressure field -- hence the film
// force -- is within 0.1 % of the full film, the leakage scales by exactly the
// Patir-Cheng phi_x(H) (1 - 0.9 exp(-0.56 H): 3 % at H = 6, the fit's own
// slow approach to 1), and the asperities carry nothing.
TEST(FixedGap, MixedReducesToFullFilmAboveHSix) {
  Design d = load_design(kDesigns + "case1a.toml");
  d.gears.roughness_rq_m = d.bushing.roughness_rq_m = 0.5e-6 / std::sqrt(2.0);  // sigma = 0.5 um
  const double sigma = 0.5e-6;
  const auto op = op_at(120, 300);
  FixedGapOptions mixed, full;
  full.film.flow_factors = false;
  for (double H : {6.5, 9.0}) {
    const BushingState s = uniform(H * sigma);
    const auto m = evaluate_fixed_gap(d, op, s, 0.0, mixed);
    const auto f = evaluate_fixed_gap(d, op, s, 0.0, full);
    ASSERT_TRUE(m.ok && f.ok);
    EXPECT_NEAR(m.film_force_n / f.film_force_n, 1.0, 1e-3) << "H = " << H;
    const double phi_x = 1 - 0.9 * std::exp(-0.56 * H);
    EXPECT_NEAR(m.drain_leakage_m3_per_s / f.drain_leakage_m3_per_s / phi_x, 1.0, 1e-3) << "H = " << H;
    EXPECT_LT(m.contact_force_n, 1e-6 * m.film_force_n) << "H = " << H;
  }
}

// Contact fields in the fixed-gap outputs: at a gap inside the roughness the
// asperities carry a share that grows as the gap closes (seed Figs. 4.9-4.10).
TEST(FixedGap, AsperityShareGrowsAsTheGapCloses) {
  const Design d = load_design(kDesigns + "case1a.toml");
  const auto op = op_at(120, 300);
  double last = -1;
  for (double h : {2.0e-6, 1.0e-6, 0.6e-6, 0.4e-6}) {
    const auto r = evaluate_fixed_gap(d, op, uniform(h), 0.0, FixedGapOptions{});
    ASSERT_TRUE(r.ok) << r.message;
    const double share = r.contact_force_n / (r.contact_force_n + r.film_force_n);
    EXPECT_GT(share, last) << "h = " << h;
    last = share;
    EXPECT_NEAR(r.contact_force_point_m.y, 0.0, 1e-4);  // uniform gap: symmetric about the line of centres
  }
  EXPECT_GT(last, 0.3);
}

// Seed Table 4.2 (§4.3): Case 1A at 0.4 p_ref = 120 bar, 300 rpm, a fixed
// tilted gap 0.8 / 6 / 3 um where the film cavitates (shaft angle 0,
// isothermal). The seed's clamped model loses 18.5 % of the flow (net flow
// error 0.185), its JFO 4.4 % and 2.8 %. Ours: the Swift-Stieber clamp is not
// mass conserving (measured 1.26e-2: milder than the seed's, whose clamp
// also went unstable), JFO conserves mass to round-off (measured 7e-15);
// both cavitate a few percent of the film (measured 6.7 % and 6.2 %).
TEST(FixedGap, CavitatingCase1AGapNetFlowErrorTable42) {
  const Design d = load_design(kDesigns + "case1a.toml");
  BushingState s;
  s.h0_m = 0.8e-6; s.h1_m = 6e-6; s.h2_m = 3e-6;
  FixedGapOptions ss, jfo;
  ss.film.cavitation = CavitationModel::SwiftStieber;
  jfo.film.cavitation = CavitationModel::MassConserving;
  const auto a = evaluate_fixed_gap(d, op_at(120, 300), s, 0, ss);
  const auto b = evaluate_fixed_gap(d, op_at(120, 300), s, 0, jfo);
  ASSERT_TRUE(a.ok) << a.message;
  ASSERT_TRUE(b.ok) << b.message;
  std::printf("[Case 1A 120 bar 300 rpm 0.8/6/3 um] net flow error Swift-Stieber %.3e, JFO %.3e (seed 0.185 / 0.044 / 0.028); "
              "cavitated %.2f %% / %.2f %%\n", a.net_flow_error, b.net_flow_error,
              a.cavitated_area_percent, b.cavitated_area_percent);
  // JFO: the discrete mass balance holds to round-off (measured 7.2e-15)
  EXPECT_LT(std::abs(b.net_flow_error), 1e-12);
  // The clamp loses mass: 1.256e-2 of the drain leakage, less than the
  // seed's 0.185 (its clamp also went unstable). Our value pinned to 2 %, and
  // the cavitated areas (6.69 % / 6.15 %) to 0.2 points: they are properties
  // of our clamp and grid, and a change of either should show.
  EXPECT_NEAR(std::abs(a.net_flow_error) / 1.256e-2, 1.0, 0.02);
  EXPECT_LT(std::abs(a.net_flow_error), 0.185);
  EXPECT_NEAR(a.cavitated_area_percent, 6.69, 0.2);
  EXPECT_NEAR(b.cavitated_area_percent, 6.15, 0.2);
}

// The JFO Newton updates its full-film factorisation row by row (CHOLMOD
// rowdel / rowadd) when few cells change side. On the Table 4.2 gap from a
// cold start it must give the same solution as refactorising every time:
// pressure and film fraction to 1e-9 of their scales, and use the updates.
TEST(FixedGap, JfoRowUpdatesMatchRefactorisation) {
  const Design d = load_design(kDesigns + "case1a.toml");
  const GearPair pair(d.gears);
  const GapGrid gg = build_gap_grid(d, pair, 0, 0.0, GridOptions{});
  const auto op = op_at(120, 300);
  BushingState s;
  s.h0_m = 0.8e-6; s.h1_m = 6e-6; s.h2_m = 3e-6;
  const FilmProblem pr = make_gap_film_problem(d, pair, gg, boundary_pressures(d, pair, gg, op), s, op);
  FilmOptions upd, fresh;
  upd.cavitation = fresh.cavitation = CavitationModel::MassConserving;
  fresh.jfo_row_update_limit = 0;
  const FilmSolution a = solve_film(pr, upd), b = solve_film(pr, fresh);
  ASSERT_TRUE(a.summary.ok()) << a.summary.BriefReport();
  ASSERT_TRUE(b.summary.ok()) << b.summary.BriefReport();
  EXPECT_GT(a.summary.jfo_row_updates, 0);
  EXPECT_EQ(b.summary.jfo_row_updates, 0);
  EXPECT_EQ(a.summary.cavitated_cells, b.summary.cavitated_cells);
  double pmax = 0, dp = 0, dth = 0;
  for (std::size_t c = 0; c < a.p_pa.size(); ++c) {
    pmax = std::max(pmax, std::abs(b.p_pa[c]));
    dp = std::max(dp, std::abs(a.p_pa[c] - b.p_pa[c]));
    dth = std::max(dth, std::abs(a.theta[c] - b.theta[c]));
  }
  std::printf("[JFO row updates] %d of %d iterations updated, |dp| %.2e of p_max, |dtheta| %.2e\n",
              a.summary.jfo_row_updates, a.summary.newton_iterations, dp / pmax, dth);
  EXPECT_LE(dp, 1e-9 * pmax);
  EXPECT_LE(dth, 1e-9);
}

// The march warm-starts every JFO solve from the previous solution of its
// step (pressure and film fraction); the solve then skips its full-film
// start. A warm start from a nearby gap must land on the cold solution of the
// new gap: the same cavity, pressure and film fraction within 1e-5 of the
// peak and of theta (measured 1.3e-6 / 2e-6: the two solves build their
// Kirchhoff tables over different pressure ranges, from their starts' peaks,
// and the tables' interpolation differs at that level), the discrete mass
// balance within the Newton tolerance, and in fewer Newton steps, at the
// default grid and at 4x the cells (26.6k unknowns).
TEST(FixedGap, JfoWarmStartLandsOnTheColdSolution) {
  const Design d = load_design(kDesigns + "case1a.toml");
  const GearPair pair(d.gears);
  const auto op = op_at(120, 300);
  for (int refine : {0, 1}) {
    GridOptions go;
    go.refine = refine;
    const GapGrid gg = build_gap_grid(d, pair, 0, 0.0, go);
    const BoundaryPressures bp = boundary_pressures(d, pair, gg, op);
    BushingState s0, s1;
    s0.h0_m = 0.8e-6; s0.h1_m = 6e-6; s0.h2_m = 3e-6;
    s1 = s0;
    s1.h0_m = 0.85e-6; s1.h2_m = 2.9e-6;
    FilmOptions o;
    o.cavitation = CavitationModel::MassConserving;
    const FilmSolution prev = solve_film(make_gap_film_problem(d, pair, gg, bp, s0, op), o);
    const FilmProblem pr = make_gap_film_problem(d, pair, gg, bp, s1, op);
    FilmProblem warm_pr = pr;
    warm_pr.initial_pressure_pa = prev.p_pa;
    warm_pr.initial_theta = prev.theta;
    const FilmSolution cold = solve_film(pr, o), warm = solve_film(warm_pr, o);
    ASSERT_TRUE(prev.summary.ok()) << prev.summary.BriefReport();
    ASSERT_TRUE(cold.summary.ok()) << cold.summary.BriefReport();
    ASSERT_TRUE(warm.summary.ok()) << warm.summary.BriefReport();
    double pmax = 0, dp = 0, dth = 0;
    for (std::size_t c = 0; c < cold.p_pa.size(); ++c) {
      if (pr.cell_patch[c] != kFilmCell) continue;
      pmax = std::max(pmax, std::abs(cold.p_pa[c]));
      dp = std::max(dp, std::abs(warm.p_pa[c] - cold.p_pa[c]));
      dth = std::max(dth, std::abs(warm.theta[c] - cold.theta[c]));
    }
    double fl = 0;
    for (double m : cold.patch_mass_flow_kg_per_s) fl += std::abs(m);
    std::printf("[refine %d] warm start: %d vs %d Newton steps, %d vs %d cavitated cells; p %.2e of the peak, theta %.2e; "
                "net mass error %.1e / %.1e of the patch flows\n",
                refine, warm.summary.newton_iterations, cold.summary.newton_iterations, warm.summary.cavitated_cells,
                cold.summary.cavitated_cells, dp / pmax, dth, warm.net_mass_error_kg_per_s / fl, cold.net_mass_error_kg_per_s / fl);
    EXPECT_EQ(warm.summary.cavitated_cells, cold.summary.cavitated_cells);
    EXPECT_LT(warm.summary.newton_iterations, cold.summary.newton_iterations);
    EXPECT_LT(dp, 1e-5 * pmax);
    EXPECT_LT(dth, 1e-5);
    double flow = 0;
    for (double m : cold.patch_mass_flow_kg_per_s) flow += std::abs(m);
    // within the Newton tolerance (1e-9 of the flow per cell; measured 8e-10
    // warm, where the cold solve happened to stop at 4e-15)
    EXPECT_LT(std::abs(warm.net_mass_error_kg_per_s), 1e-8 * flow);
  }
}

// The field maps drawn together (write_field_pngs, which locates the cell
// under each pixel once for all of them) each show their own field: a field
// 0 on the drive gear's film and 1 on the driven gear's is drawn with
// viridis(0) on the left gear and viridis(1) on the right, the field swapped
// the other way round, and a single map (write_field_png) is pixel for pixel
// the first of the pair.
TEST(FixedGap, FieldMapsDrawnTogetherShowTheirOwnFields) {
  const Design d = load_design(kDesigns + "case1b.toml");
  const GearPair pair(d.gears);
  const GapGrid g0 = build_gap_grid(d, pair, 0, 0.0, GridOptions{});
  const GapGrid g1 = build_gap_grid(d, pair, 1, 0.0, GridOptions{});
  const std::vector<const GapGrid*> grids{&g0, &g1};
  auto field = [&](double v0, double v1) {
    io::CellField f{"side", {}};
    for (const GapGrid* gg : grids) {
      std::vector<double> v(gg->grid.cells(), std::numeric_limits<double>::quiet_NaN());
      for (int c = 0; c < gg->grid.cells(); ++c)
        if (gg->cell_patch[c] == GapGrid::kFilm) v[c] = gg == &g0 ? v0 : v1;
      f.per_gear.push_back(v);
    }
    return f;
  };
  const io::CellField a = field(0, 1), b = field(1, 0);
  const fs::path dir = fs::temp_directory_path() / "egm_field_maps";
  fs::remove_all(dir);
  fs::create_directories(dir);
  io::write_field_pngs(d, pair, grids, {{(dir / "a.png").string(), &a, "a", "-"}, {(dir / "b.png").string(), &b, "b", "-"}});
  io::write_field_png((dir / "single.png").string(), d, pair, grids, a, "a", "-", 1.0);
  // decoded RGB rows
  auto read = [](const fs::path& p, int* w) {
    png_image im{};
    im.version = PNG_IMAGE_VERSION;
    EXPECT_TRUE(png_image_begin_read_from_file(&im, p.string().c_str())) << p;
    im.format = PNG_FORMAT_RGB;
    std::vector<std::uint8_t> px(PNG_IMAGE_SIZE(im));
    EXPECT_TRUE(png_image_finish_read(&im, nullptr, px.data(), 0, nullptr)) << p;
    *w = static_cast<int>(im.width);
    return px;
  };
  int w = 0;
  const auto pa = read(dir / "a.png", &w), pb = read(dir / "b.png", &w), ps = read(dir / "single.png", &w);
  EXPECT_EQ(pa, ps);
  // the mean pixel column of each colour, and how many pixels have it, left
  // of the colour bar (the 260 px on the right, whose ends have both colours)
  auto where = [&](const std::vector<std::uint8_t>& px, img::Rgb c, double* mean_x) {
    long n = 0;
    double sx = 0;
    for (std::size_t k = 0; k + 2 < px.size(); k += 3)
      if (static_cast<int>((k / 3) % static_cast<std::size_t>(w)) < w - 260 && px[k] == c.r && px[k + 1] == c.g &&
          px[k + 2] == c.b) {
        ++n;
        sx += static_cast<double>((k / 3) % static_cast<std::size_t>(w));
      }
    *mean_x = n ? sx / n : 0;
    return n;
  };
  const img::Rgb lo = img::colormap(0), hi = img::colormap(1);
  double xa0, xa1, xb0, xb1;
  const long na0 = where(pa, lo, &xa0), na1 = where(pa, hi, &xa1), nb0 = where(pb, lo, &xb0), nb1 = where(pb, hi, &xb1);
  EXPECT_GT(na0, 100000);  // each gear's film covers ~1/6 of the 1400 x 900 map
  EXPECT_GT(na1, 100000);
  EXPECT_LT(xa0, 0.45 * w);  // drive gear on the left
  EXPECT_GT(xa1, 0.45 * w);
  EXPECT_EQ(nb0, na1);  // b is a with the gears' values swapped
  EXPECT_EQ(nb1, na0);
  EXPECT_DOUBLE_EQ(xb0, xa1);
  EXPECT_DOUBLE_EQ(xb1, xa0);
}
