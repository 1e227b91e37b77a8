// Convergence of the full evaluation under refinement: the grid (4x the film
// cells and the face-load raster's points) and the steps per period, on
// Case 1B at 100 bar, 1000 rpm with the command line's default model
// (mixed film, contact, JFO, thermal). What each row of docs/validation.md
// states, held by a test. Slow (a refined evaluation takes 20-60 s): label
// "slow", run by CI after the default tests (ctest -L '^slow$').
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include "egm/design_io.hpp"
#include "egm/ehd.hpp"
#include "egm/evaluate.hpp"

using namespace egm;

namespace {
OperatingCondition case1b_100bar() {
  OperatingCondition op;
  op.outlet_pressure_pa = kAtmosphere_Pa + 100e5;
  op.speed_rad_per_s = 1000 * kPi / 30;
  return op;
}
ModelOptions default_model(int refine, int steps, bool thermal = true) {
  ModelOptions o;
  o.film.cavitation = CavitationModel::MassConserving;
  o.grid.refine = refine;
  o.steps_per_period = steps;
  o.thermal = thermal;
  return o;
}
Result run(const ModelOptions& o) {
  static const Design d = load_design(std::string(EGM_SOURCE_DIR) + "/designs/case1b.toml");
  return evaluate(d, case1b_100bar(), o);
}
double rel(double a, double b) { return std::abs(a / b - 1); }

// The metrics the validation rows state, each as |fine / coarse - 1|.
struct Spread {
  double power, drain, leakage_power, h_min, h_avg, h_max, gni, temperature_rise;
};
Spread spread(const Result& fine, const Result& coarse, const OperatingCondition& op) {
  const Metrics &f = fine.metrics, &c = coarse.metrics;
  Spread s;
  s.power = rel(f.gaps[0].total_power_w, c.gaps[0].total_power_w);
  s.drain = rel(f.gaps[0].drain_leakage_m3_per_s, c.gaps[0].drain_leakage_m3_per_s);
  s.leakage_power = rel(f.gaps[0].leakage_power_w, c.gaps[0].leakage_power_w);
  s.h_min = rel(f.gaps[0].h_min_m, c.gaps[0].h_min_m);
  s.h_avg = rel(f.gaps[0].h_avg_m, c.gaps[0].h_avg_m);
  s.h_max = rel(f.gaps[0].h_max_m, c.gaps[0].h_max_m);
  s.gni = rel(f.gaps[0].gni, c.gaps[0].gni);
  s.temperature_rise = f.gaps[0].max_film_temperature_k > 0
                           ? rel(f.gaps[0].max_film_temperature_k - op.temperature_k, c.gaps[0].max_film_temperature_k - op.temperature_k)
                           : 0.0;
  std::printf("  power %.2e, drain leakage %.2e, leakage power (zones) %.2e (face grid alone %.2e), h_min %.2e, "
              "h_avg %.2e, h_max %.2e, GNI %.2e, peak temperature rise %.2e\n",
              s.power, s.drain, s.leakage_power, rel(f.gaps[0].face_grid_leakage_power_w, c.gaps[0].face_grid_leakage_power_w), s.h_min,
              s.h_avg, s.h_max, s.gni, s.temperature_rise);
  return s;
}
}  // namespace

// 4x the film cells (refine 1) against the default grid. Measured: total
// power 4.5e-3, drain leakage 4.6e-3, the leakage power with the mesh zones
// refined 8.7e-3 (the face grid alone 7.3e-2), h min / avg / max 3.8e-3 /
// 2.6e-3 / 3.9e-3, GNI 2.9e-3, the peak film temperature's rise above the
// inlet 2.3e-2 (0.19 K of 8.2 K). Tolerances ~2-2.5x those.
TEST(Convergence, GridRefinementOfTheDefaultModel) {
  const Result coarse = run(default_model(0, 16)), fine = run(default_model(1, 16));
  ASSERT_EQ(coarse.status, EvalStatus::Converged) << coarse.message;
  ASSERT_EQ(fine.status, EvalStatus::Converged) << fine.message;
  const Spread s = spread(fine, coarse, case1b_100bar());
  EXPECT_LT(s.power, 1e-2);
  EXPECT_LT(s.drain, 1e-2);
  EXPECT_LT(s.leakage_power, 2e-2);
  EXPECT_LT(s.h_min, 1e-2);
  EXPECT_LT(s.h_avg, 6e-3);
  EXPECT_LT(s.h_max, 1e-2);
  EXPECT_LT(s.gni, 7e-3);
  EXPECT_LT(s.temperature_rise, 5e-2);
}

// 32 steps per period against 16. Measured isothermal / thermal: total
// power 8.2e-4 / 4.9e-4, drain leakage 4.6e-3 / 3.5e-3, h1 at the period's
// end 2.0e-3 / 1.6e-3.
TEST(Convergence, StepsPerPeriod32Against16) {
  for (bool thermal : {false, true}) {
    const Result coarse = run(default_model(0, 16, thermal)), fine = run(default_model(0, 32, thermal));
    ASSERT_EQ(coarse.status, EvalStatus::Converged) << coarse.message;
    ASSERT_EQ(fine.status, EvalStatus::Converged) << fine.message;
    std::printf(" %s:\n", thermal ? "thermal" : "isothermal");
    const Spread s = spread(fine, coarse, case1b_100bar());
    const double h1 = rel(fine.end_state->bushing.h1_m, coarse.end_state->bushing.h1_m);
    std::printf("  h1 %.2e\n", h1);
    EXPECT_LT(s.power, 2e-3) << (thermal ? "thermal" : "isothermal");
    EXPECT_LT(s.drain, 1e-2) << (thermal ? "thermal" : "isothermal");
    EXPECT_LT(h1, 5e-3) << (thermal ? "thermal" : "isothermal");
  }
}

// 64 steps per period against 16 at refine 1 (where a step of 64 turns the
// gear by one cell). Measured: total power 7.3e-4, drain leakage 3.4e-3,
// the leakage power with the zones refined 1.17e-2 (the face grid alone
// 6.2e-2; issue 7's criterion was 2 %), h min / max 1.3e-3 / 1.7e-3, GNI
// 1.2e-3.
TEST(Convergence, StepsPerPeriod64Against16OnTheRefinedGrid) {
  const Result coarse = run(default_model(1, 16)), fine = run(default_model(1, 64));
  ASSERT_EQ(coarse.status, EvalStatus::Converged) << coarse.message;
  ASSERT_EQ(fine.status, EvalStatus::Converged) << fine.message;
  const Spread s = spread(fine, coarse, case1b_100bar());
  EXPECT_LT(s.power, 2e-3);
  EXPECT_LT(s.drain, 8e-3);
  EXPECT_LT(s.leakage_power, 2.5e-2);
  EXPECT_LT(s.h_min, 3e-3);
  EXPECT_LT(s.h_max, 4e-3);
  EXPECT_LT(s.gni, 3e-3);
}

// 8 steps per period against 32: the quick look the README offers
// (--steps-per-period 8). Measured: total power 7.0e-4, drain leakage
// 8.1e-3, h min 1.2e-3, GNI 1.6e-3; the leakage power is the one metric that
// 8 steps do not resolve (5.3e-2 with the zones refined, 0.13 from the face
// grid alone).
TEST(Convergence, EightStepsAgainst32) {
  const Result coarse = run(default_model(0, 8)), fine = run(default_model(0, 32));
  ASSERT_EQ(coarse.status, EvalStatus::Converged) << coarse.message;
  ASSERT_EQ(fine.status, EvalStatus::Converged) << fine.message;
  const Spread s = spread(coarse, fine, case1b_100bar());
  EXPECT_LT(s.power, 2e-3);
  EXPECT_LT(s.drain, 2e-2);
  EXPECT_LT(s.h_min, 3e-3);
  EXPECT_LT(s.gni, 4e-3);
  EXPECT_LT(s.leakage_power, 0.12);
}

// The elastic bushing (isothermal, JFO; FE influence matrices at the default
// resolution, cached): 32 steps per period against 16. Measured: total
// power 1.2e-5, drain leakage 4.9e-4, h min 1.3e-4.
TEST(Convergence, ElasticMarchStepsPerPeriod32Against16) {
  static const Design d = load_design(std::string(EGM_SOURCE_DIR) + "/designs/case1b.toml");
  StructureOptions so;
  const char* cache = std::getenv("EGMOPT_CACHE_DIR");
  so.cache_dir = cache ? cache : (std::filesystem::temp_directory_path() / "egm_convergence_test_cache").string();
  auto model = std::make_shared<DeformationModel>(d, so);
  ASSERT_TRUE(model->ok()) << model->report();
  ModelOptions o16 = default_model(0, 16, false), o32 = default_model(0, 32, false);
  o16.deformation = o32.deformation = model;
  const Result coarse = run(o16), fine = run(o32);
  ASSERT_EQ(coarse.status, EvalStatus::Converged) << coarse.message;
  ASSERT_EQ(fine.status, EvalStatus::Converged) << fine.message;
  const Spread s = spread(fine, coarse, case1b_100bar());
  EXPECT_LT(s.power, 4e-5);
  EXPECT_LT(s.drain, 1.5e-3);
  EXPECT_LT(s.h_min, 4e-4);
}
