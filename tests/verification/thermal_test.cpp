// Film energy equation (egm/thermal.hpp, docs/model.md §10): Couette films with
// viscous heating against their closed forms, the exact discrete energy
// balance of a whole gap, and the temperature-dependent film (per-cell
// viscosity and density through the conductance factor).
#include <gtest/gtest.h>

#include <cmath>

#include <memory>

#include "egm/design_io.hpp"
#include "egm/ehd.hpp"
#include "egm/evaluate.hpp"
#include "egm/fixed_gap.hpp"
#include "egm/thermal.hpp"

using namespace egm;

namespace {

const std::string kDesigns = std::string(EGM_SOURCE_DIR) + "/designs/";

// Plane Couette channel: 0 < x < L (n cells), periodic in y, both ends open
// to patches at the same pressure, gap h, the moving wall at U along x.
// The pressure stays uniform, the flow is the Couette flux rho U h / 2 per
// width and the dissipation mu U^2 / h per area.
struct Couette {
  double L = 0.02, h = 10e-6, U = 5.0, mu = 0.03, rho = 850, cp = 2000, k = 0.13;
  double T_in = 320.0;
  int n = 200;
  StructuredGrid grid;
  FilmProblem pr;
  FilmSolution sol;
  void solve() {
    grid = StructuredGrid::cartesian(0, L, n, 0, 1e-3, 2, true);
    Fluid f = Fluid::constant(rho, mu);
    f.constant_specific_heat_j_per_kgk = cp;
    f.constant_thermal_conductivity_w_per_mk = k;
    pr = FilmProblem::all_film(grid, f, h);
    pr.patch_pressure_pa = {1e5, 1e5};
    pr.edge_xi_lo.assign(grid.n_eta, 0);
    pr.edge_xi_hi.assign(grid.n_eta, 1);
    pr.u_xi_m_per_s.assign(grid.cells(), U);
    FilmOptions fo;
    fo.flow_factors = false;
    sol = solve_film(pr, fo);
    ASSERT_TRUE(sol.summary.ok()) << sol.summary.BriefReport();
  }
  ThermalProblem thermal(double wall_conductance) const {
    ThermalProblem tp;
    tp.film = &pr;
    tp.solution = &sol;
    tp.flow_factors = false;
    tp.patch_temperature_k = {T_in, T_in};
    tp.bushing_temperature_k = tp.gear_temperature_k = T_in;
    tp.bushing_conductance_w_per_m2k = tp.gear_conductance_w_per_m2k = wall_conductance;
    tp.reference_temperature_k = T_in;
    return tp;
  }
  double x_face(int i) const { return grid.xi_faces[i + 1]; }  // downstream face of cell i
};

}  // namespace

// Adiabatic plane Couette flow: all the dissipation is carried by the flow,
//   rho c_p (U h / 2) dT/dx = mu U^2 / h   =>   T(x) = T_in + 2 mu U x / (rho c_p h^2).
// Upwind finite volumes carry in each cell the temperature of the fluid
// leaving it, i.e. T at its downstream face: exact for this linear profile.
TEST(ThermalCouette, AdiabaticRiseIsExact) {
  Couette c;
  c.solve();
  ThermalOptions o;
  o.inplane_conduction = false;
  const ThermalSolution T = solve_film_temperature(c.thermal(0.0), o);
  ASSERT_TRUE(T.ok()) << T.message;
  const double slope = 2 * c.mu * c.U / (c.rho * c.cp * c.h * c.h);  // K/m
  constexpr double kAbsTol_K = 1e-9;  // of a rise of ~35 K: round-off only
  for (int i = 0; i < c.n; ++i) EXPECT_NEAR(T.temperature_k[c.grid.index(i, 0)], c.T_in + slope * c.x_face(i), kAbsTol_K);
  EXPECT_LT(T.balance_error, 1e-12);
  // with conduction along the film the outlet temperature is still exact
  // (global balance: no conduction across the ends), the interior barely changes (Pe ~ 1e5)
  const ThermalSolution Tk = solve_film_temperature(c.thermal(0.0), ThermalOptions{});
  ASSERT_TRUE(Tk.ok());
  EXPECT_NEAR(Tk.temperature_k[c.grid.index(c.n - 1, 0)], c.T_in + slope * c.L, 1e-8);
  EXPECT_NEAR(Tk.max_temperature_k, T.max_temperature_k, 1e-3 * slope * c.L);
}

// Couette flow between conducting walls: each wall takes q_w = G (T - T_w),
// G = 1 / (h / (6 k) + 1 / C) (film parabolic profile in series with the
// solid's conductance C), so
//   a dT/dx = q - 2 G (T - T_w),  a = rho c_p U h / 2,  q = mu U^2 / h,
//   T(x) = T_w + dT_inf + (T_in - T_w - dT_inf) exp(-x / l),  dT_inf = q / (2 G),  l = a / (2 G).
// Far downstream this is the fully developed profile: the mean of the
// parabola, T_surface + q h / (12 k), with T_surface = T_w + q / (2 C).
// Upwind is first order: the error at the downstream faces halves with the cell size.
TEST(ThermalCouette, ConductingWallsMatchClosedForm) {
  const double C = 2e3;  // W/(m^2 K): relaxation length l ~ 11 mm
  double err_prev = 0;
  for (int n : {400, 800, 1600}) {
    Couette c;
    c.n = n;
    c.L = 0.1;
    c.solve();
    ThermalOptions o;
    o.inplane_conduction = false;
    const ThermalSolution T = solve_film_temperature(c.thermal(C), o);
    ASSERT_TRUE(T.ok()) << T.message;
    const double G = 1 / (c.h / (6 * c.k) + 1 / C);
    const double q = c.mu * c.U * c.U / c.h, a = c.rho * c.cp * c.U * c.h / 2;
    const double dT_inf = q / (2 * G), l = a / (2 * G);
    ASSERT_LT(l, c.L / 8);  // the channel is long enough to develop (exp(-L/l) < 4e-4)
    double err = 0;
    for (int i = 0; i < n; ++i) {
      const double x = c.x_face(i);
      const double exact = c.T_in + dT_inf * (1 - std::exp(-x / l));  // T_in = T_w
      err = std::max(err, std::abs(T.temperature_k[c.grid.index(i, 0)] - exact));
    }
    constexpr double kRelTol = 1e-2;  // of the developed rise dT_inf, at 400 cells (dx = l / 22) and finer
    EXPECT_LT(err, kRelTol * dT_inf) << n << " cells";
    if (err_prev > 0) { EXPECT_NEAR(err_prev / err, 2.0, 0.1) << "first-order convergence"; }
    err_prev = err;
    // developed: the mean of the parabolic profile over a wall at T_w + q/(2C)
    const double developed = c.T_in + q / (2 * C) + q * c.h / (12 * c.k);
    EXPECT_NEAR(T.temperature_k[c.grid.index(n - 1, 0)], developed, 2e-3 * dT_inf);  // exp(-L/l) and first-order decay
    // energy balance: generated = carried out + into both walls
    EXPECT_LT(T.balance_error, 1e-12);
    EXPECT_NEAR(T.bushing_heat_w, T.gear_heat_w, 1e-12 * T.generated_w());
  }
}

// A film at a uniform cell temperature T1 through the conductance factor is
// the film solved with the Kirchhoff table at T1: exact for ISO VG46, whose
// rho/mu separates into f(p) g(T). Radial leakage of the Case 1B gap at a
// uniform 8 um, 100 bar.
TEST(ThermalFilm, CellTemperatureFactorMatchesUniformTemperature) {
  const Design d = load_design(kDesigns + "case1b.toml");
  OperatingCondition op;
  op.outlet_pressure_pa = kAtmosphere_Pa + 100e5;
  op.speed_rad_per_s = 1000 * kPi / 30;
  BushingState s;
  s.h0_m = s.h1_m = s.h2_m = 8e-6;
  const GearPair pair(d.gears);
  const GapGrid gg = build_gap_grid(d, pair, 0, 0.0, GridOptions{});
  const BoundaryPressures bp = boundary_pressures(d, pair, gg, op);
  FilmProblem hot = make_gap_film_problem(d, pair, gg, bp, s, op);
  FilmProblem ref = hot;
  const double T1 = op.temperature_k + 25;
  hot.temperature_k_cell.assign(hot.h_m.size(), T1);
  ref.temperature_k = T1;
  FilmOptions fo;
  const FilmSolution a = solve_film(hot, fo), b = solve_film(ref, fo);
  ASSERT_TRUE(a.summary.ok() && b.summary.ok());
  const double qa = a.patch_volume_flow_m3_per_s[GapGrid::kDrain], qb = b.patch_volume_flow_m3_per_s[GapGrid::kDrain];
  constexpr double kRelTol = 1e-6;  // of the drain leakage (the two Kirchhoff tables' interpolation)
  EXPECT_NEAR(qa, qb, kRelTol * std::abs(qb));
  double dp = 0;
  for (std::size_t c = 0; c < a.p_pa.size(); ++c) dp = std::max(dp, std::abs(a.p_pa[c] - b.p_pa[c]));
  EXPECT_LT(dp, 1e-6 * 100e5);
  // and the hotter film leaks more, by the viscosity ratio (the film is Poiseuille-dominated here)
  const FilmSolution c0 = solve_film(make_gap_film_problem(d, pair, gg, bp, s, op), fo);
  const double ratio = d.fluid.viscosity_pa_s(kAtmosphere_Pa, op.temperature_k) / d.fluid.viscosity_pa_s(kAtmosphere_Pa, T1);
  EXPECT_NEAR(qa / c0.patch_volume_flow_m3_per_s[GapGrid::kDrain], ratio, 0.02 * ratio);
}

// The whole Case 1B gap at a fixed, tilted gap with contact, JFO cavitation
// and the film <-> temperature coupling: the discrete energy balance
// (generated = carried out by the flow + conducted into the solids) closes
// to round-off, the heat generated matches the mechanical power the gap
// absorbs (shear + leakage + asperity friction), and the film is hotter than
// the inlet but never hotter than an adiabatic film would allow.
TEST(ThermalFixedGap, EnergyBalanceOfTheGap) {
  const Design d = load_design(kDesigns + "case1b.toml");
  OperatingCondition op;
  op.outlet_pressure_pa = kAtmosphere_Pa + 200e5;
  op.speed_rad_per_s = 2000 * kPi / 30;
  BushingState s;
  s.h0_m = 2e-6;
  s.h1_m = 6e-6;
  s.h2_m = 3e-6;
  FixedGapOptions o;
  o.film.cavitation = CavitationModel::MassConserving;
  o.thermal = true;
  const FixedGapResult r = evaluate_fixed_gap(d, op, s, 0.0, o);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_TRUE(r.thermal_converged);
  // exact to the JFO Newton's and the linear solves' residuals (measured 1.6e-12)
  constexpr double kBalanceTol = 5e-12;  // of the heat generated
  EXPECT_LT(r.heat_balance_error, kBalanceTol);
  for (const GearGapResult& G : r.gears) EXPECT_LT(G.thermal.balance_error, kBalanceTol);
  const double mech = r.shear_power_w + r.leakage_power_w + r.contact_friction_power_w;
  constexpr double kPowerTol = 6e-3;  // flow-factor dissipation vs the mechanical power, mixed film (measured 2.7e-3)
  EXPECT_NEAR(r.heat_generated_w, mech, kPowerTol * mech);
  EXPECT_GT(r.mean_film_temperature_k, op.temperature_k);
  EXPECT_GT(r.max_film_temperature_k, r.mean_film_temperature_k);
  EXPECT_GT(r.heat_to_bushing_w + r.heat_to_gears_w, 0);
}

// The full evaluation of Case 1B (100 bar, 1000 rpm, no cavitation model for
// speed) with the thermal coupling: periodic with the temperatures converged
// between periods, the period's energy balance closes (the issue asks 1 %;
// each step's balance is exact, the period sums carry the squeeze term), and
// the heat generated is the mechanical power the gap absorbs.
// Case 1B at 100 bar, 1000 rpm, no cavitation model (for speed), default
// (thermal) model options; its thermal evaluation is shared by the tests below.
namespace {
OperatingCondition case1b_op() {
  OperatingCondition op;
  op.outlet_pressure_pa = kAtmosphere_Pa + 100e5;
  op.speed_rad_per_s = 1000 * kPi / 30;
  return op;
}
ModelOptions case1b_options() {
  ModelOptions o;
  o.film.cavitation = CavitationModel::None;
  return o;
}
const Result& case1b_thermal() {
  static const Result r = evaluate(load_design(kDesigns + "case1b.toml"), case1b_op(), case1b_options());
  return r;
}
}  // namespace

// Where the thermal model fails, it says so and reports nothing as a result:
// the energy equation's bad inputs are statuses with their reason; a
// fixed-gap coupling that does not settle within its iterations fails the
// evaluation naming that; and a full evaluation whose energy equation cannot
// be solved (no heat capacity, no conduction: a zero matrix, built here on
// purpose) fails with the reason, naming the gear and the period.
TEST(ThermalFailures, AreStatusesWithTheirReason) {
  const Design d = load_design(kDesigns + "case1b.toml");
  {
    ThermalSolution none = solve_film_temperature(ThermalProblem{});
    EXPECT_FALSE(none.ok());
    EXPECT_NE(none.message.find("no film problem"), std::string::npos) << none.message;
  }
  OperatingCondition op = case1b_op();
  BushingState s;
  s.h0_m = 2e-6;
  s.h1_m = 6e-6;
  s.h2_m = 3e-6;
  FixedGapOptions fo;
  fo.thermal = true;
  fo.max_thermal_iterations = 1;
  const FixedGapResult one = evaluate_fixed_gap(d, op, s, 0.0, fo);
  EXPECT_FALSE(one.ok);
  EXPECT_FALSE(one.thermal_converged);
  EXPECT_NE(one.message.find("thermal coupling not converged in 1 iterations"), std::string::npos) << one.message;
  Design cold = d;
  cold.fluid = Fluid::constant(850, 0.026);
  cold.fluid.constant_specific_heat_j_per_kgk = 0;
  cold.fluid.constant_thermal_conductivity_w_per_mk = 0;
  ModelOptions o = case1b_options();
  o.thermal_options.inplane_conduction = false;
  cold.gears.material.thermal_conductivity_w_per_mk = 0;
  for (auto& m : cold.bushing.materials) m.material.thermal_conductivity_w_per_mk = 0;
  const Result r = evaluate(cold, op, o);
  EXPECT_EQ(r.status, EvalStatus::Failed);
  EXPECT_NE(r.message.find("gear thermal: "), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("energy equation"), std::string::npos) << r.message;
  EXPECT_FALSE(r.end_state);
}

TEST(ThermalEvaluate, PeriodicStateAndEnergyBalance) {
  const OperatingCondition op = case1b_op();
  const ModelOptions o = case1b_options();
  ASSERT_TRUE(o.thermal);  // on by default
  const Result& r = case1b_thermal();
  ASSERT_EQ(r.status, EvalStatus::Converged) << r.message;
  const Metrics& m = r.metrics;
  EXPECT_LE(m.temperature_change_k, o.thermal_tolerance_k);
  // The discrete energy balance is exact (egm/thermal.hpp): generated =
  // convected + conducted to round-off, per step and over the period
  // (measured 3.2e-14 and at worst 1.9e-13 of the heat generated).
  constexpr double kBalanceTol = 1e-12;  // of the heat generated: round-off
  EXPECT_LT(m.gaps[0].heat_balance_error, kBalanceTol);
  for (const StepRecord& s : r.last_period) {
    const double out = s.gaps[0].heat_convected_w + s.gaps[0].heat_to_solids_w;
    EXPECT_NEAR(s.gaps[0].heat_generated_w, out, kBalanceTol * s.gaps[0].heat_generated_w);
  }
  // The heat generated (the flow-factor dissipation integrals) against the
  // mechanical power the gap absorbs (shear + leakage + friction): two
  // different sums of the same energy, apart by the discretisation of the
  // pressure-flow dissipation (measured 3.8e-4).
  constexpr double kPowerTol = 1e-3;
  EXPECT_NEAR(m.gaps[0].heat_generated_w, m.gaps[0].total_power_w, kPowerTol * m.gaps[0].total_power_w);
  EXPECT_GT(m.gaps[0].max_film_temperature_k, m.gaps[0].mean_film_temperature_k);
  EXPECT_GT(m.gaps[0].mean_film_temperature_k, op.temperature_k);
  ASSERT_EQ(r.mean_temperature_k[0].size(), r.snapshot.gears[0].problem.h_m.size());
}

// Case 1B at 100 bar, 500 rpm with the default model: the thin corner
// (0.7 um) meets film cells whose cut-cell strips once summed to a negative
// area, and the energy equation then gave -117 K there. Now it converges,
// and the film is nowhere colder than what flows into it: heat is only
// generated in the film (the inlet and case at 50 C).
TEST(ThermalEvaluate, LowSpeedCase1BStaysAboveItsInletTemperature) {
  OperatingCondition op = case1b_op();
  op.speed_rad_per_s = 500 * kPi / 30;
  ModelOptions o;  // the command line's default model: JFO, contact, thermal
  o.film.cavitation = CavitationModel::MassConserving;
  const Result r = evaluate(load_design(kDesigns + "case1b.toml"), op, o);
  ASSERT_EQ(r.status, EvalStatus::Converged) << r.message;
  EXPECT_GE(r.metrics.gaps[0].mean_film_temperature_k, op.temperature_k);
  EXPECT_GT(r.metrics.gaps[0].max_film_temperature_k, op.temperature_k);
  for (int g = 0; g < 2; ++g)
    for (double T : r.snapshot.gears[g].thermal.temperature_k) {
      if (std::isfinite(T)) {
        EXPECT_GE(T, op.temperature_k - 1e-9);
      }
    }
}

// Thermal deformation (docs/model.md §10, seed 2.19) in the full evaluation:
// the FE thermal influence matrices (coarse mesh) driven by the solids' face
// temperature rises of the lumped law, bushing and gears, elastically rigid.
// Compared with: the energy balance (1 %); the lumped law's own bound -- heat
// flows from the film into the solid, so a face's rise above the bulk,
// (T - T_w) (L/k) / (h/(6 k_f) + L/k), stays below the hottest film's rise;
// and the same evaluation without it, which it must change.
TEST(ThermalEvaluate, ThermalDeformationOfBushingAndGears) {
  const Design d = load_design(kDesigns + "case1b.toml");
  const OperatingCondition op = case1b_op();
  ModelOptions o = case1b_options();
  const Result& rigid = case1b_thermal();
  ASSERT_EQ(rigid.status, EvalStatus::Converged) << rigid.message;
  StructureOptions so;
  so.element_size_m = 1.5e-3;
  so.layers = 4;
  auto model = std::make_shared<DeformationModel>(d, so);
  ASSERT_TRUE(model->ok()) << model->report();
  o.deformation = model;
  o.elastic = false;
  const Result r = evaluate(d, op, o);
  ASSERT_EQ(r.status, EvalStatus::Converged) << r.message;
  const Metrics& m = r.metrics;
  std::printf("  thermal deformation %.3f .. %.3f um; face rise bushing %.2f K, gears %.2f K; film max %.2f C; "
              "power %.3f W (rigid %.3f W), h_min %.3f um (rigid %.3f um), %d periods\n",
              m.gaps[0].thermal_deformation_min_m * 1e6, m.gaps[0].thermal_deformation_max_m * 1e6, m.bushing_face_rise_max_k,
              m.gear_face_rise_max_k, m.gaps[0].max_film_temperature_k - 273.15, m.gaps[0].total_power_w,
              rigid.metrics.gaps[0].total_power_w, m.gaps[0].h_min_m * 1e6, rigid.metrics.gaps[0].h_min_m * 1e6, r.periods);
  EXPECT_LT(m.gaps[0].heat_balance_error, 1e-12);  // exact to round-off (measured 1.5e-13)
  EXPECT_LE(m.thermal_deformation_change_m, o.thermal_deformation_tolerance_m);
  EXPECT_LT(m.gaps[0].thermal_deformation_min_m, 0);  // the hot faces grow towards each other somewhere
  EXPECT_GT(m.gaps[0].thermal_deformation_max_m - m.gaps[0].thermal_deformation_min_m, 0.05e-6);
  EXPECT_GT(m.bushing_face_rise_max_k, 0);
  EXPECT_GT(m.gear_face_rise_max_k, 0);
  const double film_rise = m.gaps[0].max_film_temperature_k - op.case_temperature();
  EXPECT_LT(m.bushing_face_rise_max_k, film_rise);
  EXPECT_LT(m.gear_face_rise_max_k, film_rise);
  EXPECT_GT(std::abs(m.gaps[0].h_min_m - rigid.metrics.gaps[0].h_min_m), 1e-9);
  ASSERT_EQ(r.snapshot_thermal_deformation_m[0].size(), r.snapshot.gears[0].problem.h_m.size());
  EXPECT_EQ(rigid.snapshot_thermal_deformation_m[0].size(), 0u);
}
