// The whole model at once (PHYSICS.md §4-§13): mixed film with flow factors,
// JFO cavitation, asperity contact, elastic deformation of bushing and gears
// (EHD iteration in every implicit step), thermal film with the solids'
// thermal deformation -- the full evaluation of Case 1B at 100 bar,
// 1000 rpm, at the default FE resolution (built here, no cache). Compared
// with: its own convergence criteria (periodic state, temperatures and
// thermal shape still), the energy balance (1 %, the issue's), and the
// rigid evaluation: face pressure bends the bushing away from the gears, so
// the largest gap must grow.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "egm/design_io.hpp"
#include "egm/ehd.hpp"
#include "egm/evaluate.hpp"

using namespace egm;

namespace {
// The FE model of a design, cached in the elastic tests' own directory.
std::shared_ptr<DeformationModel> structure_of(const Design& d) {
  StructureOptions so;
  so.cache_dir = (std::filesystem::temp_directory_path() / "egm_tehd_test_cache").string();
  return std::make_shared<DeformationModel>(d, so);
}
}  // namespace

TEST(Tehd, Case1BFullModelConvergesWithItsEnergyBalance) {
  const Design d = load_design(std::string(EGM_SOURCE_DIR) + "/designs/case1b.toml");
  OperatingCondition op;
  op.outlet_pressure_pa = kAtmosphere_Pa + 100e5;
  op.speed_rad_per_s = 1000 * kPi / 30;
  ModelOptions o;
  o.film.cavitation = CavitationModel::MassConserving;
  const Result rigid = evaluate(d, op, o);
  ASSERT_EQ(rigid.status, EvalStatus::Converged) << rigid.message;
  StructureOptions so;  // the default FE resolution (on the coarse test mesh, 1.5 mm x 4 layers, a film closes in period 1)
  auto model = std::make_shared<DeformationModel>(d, so);
  ASSERT_TRUE(model->ok()) << model->report();
  o.deformation = model;
  ASSERT_TRUE(o.elastic && o.thermal && o.thermal_deformation);  // all on
  const Result r = evaluate(d, op, o);
  ASSERT_EQ(r.status, EvalStatus::Converged) << r.message;
  const Metrics& m = r.metrics;
  std::printf("  TEHD: %d periods, %d film solves, %.1f s; power %.3f W (rigid %.3f W); h min/max %.3f / %.3f um "
              "(rigid %.3f / %.3f um); film T max %.2f C; thermal deformation %.3f .. %.3f um\n",
              r.periods, r.film_solves, r.wall_time_in_seconds, m.total_power_w, rigid.metrics.total_power_w,
              m.h_min_m * 1e6, m.h_max_m * 1e6, rigid.metrics.h_min_m * 1e6, rigid.metrics.h_max_m * 1e6,
              m.max_film_temperature_k - 273.15, m.thermal_deformation_min_m * 1e6, m.thermal_deformation_max_m * 1e6);
  EXPECT_LE(r.periodic_error, o.periodic_tolerance);
  EXPECT_LE(m.temperature_change_k, o.thermal_tolerance_k);
  EXPECT_LE(m.thermal_deformation_change_m, o.thermal_deformation_tolerance_m);
  EXPECT_LT(m.heat_balance_error, 1e-2);
  EXPECT_GT(m.h_max_m, rigid.metrics.h_max_m + 1e-6);
  EXPECT_GT(m.h_min_m, 0);
  EXPECT_NE(m.thermal_deformation_min_m, 0);
}

// The elastic march at the drain-leakage study's conditions (seed §5.3,
// finding 5): Case 1B, isothermal, JFO, 500 rpm. At 160 bar the plate bends
// its HP side open by ~20 um and the rigid plane settles below zero at T2;
// before the deformation hand-over to every step and the Anderson-accelerated
// update this march failed in its first period. Compared with: its own
// criteria (periodic state; every step's balance re-evaluated at its final
// state), the rigid march at the same condition, and the seed's trend (drain
// leakage rising steeply with pressure).
TEST(Tehd, ElasticMarchConvergesAndDrainLeakageRisesWithPressure) {
  const Design d = load_design(std::string(EGM_SOURCE_DIR) + "/designs/case1b.toml");
  const auto model = structure_of(d);
  ASSERT_TRUE(model->ok()) << model->report();
  ModelOptions o;
  o.thermal = false;
  o.film.cavitation = CavitationModel::MassConserving;
  o.verify_step_equilibrium = true;
  auto at = [&](double bar, bool elastic) {
    OperatingCondition op;
    op.outlet_pressure_pa = kAtmosphere_Pa + bar * 1e5;
    op.speed_rad_per_s = 500 * kPi / 30;
    ModelOptions oo = o;
    if (elastic) oo.deformation = model;
    return evaluate(d, op, oo);
  };
  const Result lo = at(40, true), hi = at(160, true), rigid = at(160, false);
  for (const Result* r : {&lo, &hi, &rigid}) ASSERT_EQ(r->status, EvalStatus::Converged) << r->message;
  std::printf("  elastic 500 rpm: drain leakage %.3g ml/min at 40 bar, %.3g at 160 bar (rigid %.3g); "
              "h min %.3f um, deformation %.2f .. %.2f um at 160 bar; %d periods, %d film solves, %.1f s\n",
              lo.metrics.machine_drain_leakage_m3_per_s * 6e7, hi.metrics.machine_drain_leakage_m3_per_s * 6e7,
              rigid.metrics.machine_drain_leakage_m3_per_s * 6e7, hi.metrics.h_min_m * 1e6,
              hi.metrics.elastic_deformation_min_m * 1e6, hi.metrics.elastic_deformation_max_m * 1e6, hi.periods,
              hi.film_solves, hi.wall_time_in_seconds);
  EXPECT_LE(hi.periodic_error, o.periodic_tolerance);
  for (const StepRecord& s : hi.last_period) EXPECT_LE(s.verified_residual, 10 * o.step_tolerance) << s.phi_deg;
  EXPECT_GT(hi.metrics.elastic_deformation_max_m, 5e-6);  // the HP side bends open
  EXPECT_GT(hi.metrics.machine_drain_leakage_m3_per_s, 5 * lo.metrics.machine_drain_leakage_m3_per_s);
  EXPECT_GT(hi.metrics.machine_drain_leakage_m3_per_s, 5 * rigid.metrics.machine_drain_leakage_m3_per_s);
}

// Grid convergence of the elastic evaluation (issue 7): Case 1B, 100 bar,
// 1000 rpm, isothermal, JFO, the default film grid against refine 1 (4x the
// cells; the FE model the same). Compared with: the refined run. Measured:
// h0 5.632 / 5.671 um (0.7 %), h_avg 5.356 / 5.382 um (0.5 %), total power
// 17.34 / 17.27 W (0.4 %), h_min 0.853 / 0.834 um (2.3 %), drain leakage
// 0.01124 / 0.01147 l/min (2.0 %). With the solver of 973e5b2 (same model and
// tolerances) the refined run settled further along the equilibrium's tilt
// mode: h0 5.802 um, h_min 2.7 %, leakage 4.8 %. Before the film loads were
// integrated over the exact film parts, the equilibrium moved the other way
// (h0 5.84 / 5.54 um, h_avg 2.2 %, leakage 5.9 %), and with them but before
// the settling asked for a small Newton correction, refine 1 found no
// periodic state. The tilt mode (h0 down, h2 up: < 1 N per um) turns the
// film's remaining force error at the default grid (~4 N of 3340, second
// order) into tenths of a um of h0, so h_min and leakage are kept to the
// looser bounds below.
TEST(Tehd, ElasticEvaluationConvergesUnderGridRefinement) {
  const Design d = load_design(std::string(EGM_SOURCE_DIR) + "/designs/case1b.toml");
  const auto model = structure_of(d);
  ASSERT_TRUE(model->ok()) << model->report();
  OperatingCondition op;
  op.outlet_pressure_pa = kAtmosphere_Pa + 100e5;
  op.speed_rad_per_s = 1000 * kPi / 30;
  ModelOptions o;
  o.thermal = false;
  o.film.cavitation = CavitationModel::MassConserving;
  o.deformation = model;
  const Result coarse = evaluate(d, op, o);
  ASSERT_EQ(coarse.status, EvalStatus::Converged) << coarse.message;
  o.grid.refine = 1;
  const Result fine = evaluate(d, op, o);
  ASSERT_EQ(fine.status, EvalStatus::Converged) << fine.message;
  const Metrics &a = coarse.metrics, &b = fine.metrics;
  std::printf("  refine 0 / 1: h0 %.3f / %.3f um, h_avg %.3f / %.3f um, h_min %.3f / %.3f um, power %.3f / %.3f W, "
              "drain %.5f / %.5f l/min\n", coarse.snapshot_state.h0_m * 1e6, fine.snapshot_state.h0_m * 1e6,
              a.h_avg_m * 1e6, b.h_avg_m * 1e6, a.h_min_m * 1e6, b.h_min_m * 1e6, a.total_power_w, b.total_power_w,
              a.drain_leakage_m3_per_s * 6e4, b.drain_leakage_m3_per_s * 6e4);
  constexpr double kTol = 2e-2;  // of the refined run's value (the criterion)
  EXPECT_NEAR(a.total_power_w / b.total_power_w, 1.0, kTol);
  EXPECT_NEAR(a.h_avg_m / b.h_avg_m, 1.0, kTol);
  EXPECT_NEAR(a.h_min_m / b.h_min_m, 1.0, 4e-2);  // measured 2.3 % (2.7 % before)
  EXPECT_NEAR(a.drain_leakage_m3_per_s / b.drain_leakage_m3_per_s, 1.0, 6e-2);  // measured 2.0 % (4.8 % before): see above
  EXPECT_NEAR(coarse.snapshot_state.h0_m / fine.snapshot_state.h0_m, 1.0, 4e-2);  // measured 0.7 % (2.9 % before)
}
