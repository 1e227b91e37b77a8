// The whole TEHD model (elastic + thermal + thermal deformation, JFO) on
// coarse settings, so that it also runs under the sanitizers
// (scripts/quality.sh; tehd_test's default-resolution runs are left out
// there): a 3 mm FE mesh of 2 layers, 4 steps per pitch, 3 periods. What is
// checked is what holds at any resolution: every step in equilibrium, the
// energy balance to round-off, the deformation re-derived from the final
// pressures, and a restart from the reported state (its deformation and
// temperatures) going on where the march stopped.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>

#include "egm/design_io.hpp"
#include "egm/ehd.hpp"
#include "egm/evaluate.hpp"
#include "test_support.hpp"

using namespace egm;

namespace {
std::shared_ptr<DeformationModel> coarse_structure(const Design& d) {
  StructureOptions so;
  so.element_size_m = 3e-3;
  so.layers = 2;
  const char* cache = std::getenv("EGMOPT_CACHE_DIR");
  so.cache_dir = cache ? cache : (std::filesystem::temp_directory_path() / "egm_tehd_coarse_cache").string();
  return std::make_shared<DeformationModel>(d, so);
}
ModelOptions coarse_tehd(std::shared_ptr<DeformationModel> model) {
  ModelOptions o;
  o.film.cavitation = CavitationModel::MassConserving;
  o.deformation = std::move(model);
  o.steps_per_period = 4;
  o.max_periods = 3;
  o.verify_step_equilibrium = true;
  return o;
}
}  // namespace

TEST(TehdCoarse, Case1BRunsItsWholeModelAndRestarts) {
  const Design d = load_design(egm_test::kSrc + "/designs/case1b.toml");
  OperatingCondition op;
  op.outlet_pressure_pa = kAtmosphere_Pa + 100e5;
  op.speed_rad_per_s = 1000 * kPi / 30;
  auto model = coarse_structure(d);
  ASSERT_TRUE(model->ok()) << model->report();
  const ModelOptions o = coarse_tehd(model);
  ASSERT_TRUE(o.elastic && o.thermal && o.thermal_deformation);
  const Result r = evaluate(d, op, o);
  ASSERT_NE(r.status, EvalStatus::Failed) << r.message;
  ASSERT_EQ(r.last_period.size(), 4u);
  for (const StepRecord& s : r.last_period) EXPECT_LE(s.verified_residual, o.step_tolerance) << s.phi_deg;
  EXPECT_LT(r.metrics.gaps[0].heat_balance_error, 1e-12);
  EXPECT_GT(r.metrics.gaps[0].elastic_deformation_max_m, 1e-6);  // the HP side bends open
  EXPECT_NE(r.metrics.gaps[0].thermal_deformation_min_m, 0);
  // the reported state carries every step's deformation and temperatures
  ASSERT_TRUE(r.end_state);
  ASSERT_EQ(r.end_state->elastic_deformation_m.size(), 4u);
  EXPECT_EQ(r.end_state->elastic_deformation_m[0][0].size(), r.snapshot.gears[0].problem.h_m.size());
  EXPECT_EQ(r.end_state->film_temperature_k[3][1].size(), r.snapshot.gears[1].problem.h_m.size());
  EXPECT_FALSE(r.end_state->bearing_face_rise_k[0].empty());
  // the snapshot's deformation is that of its own film + contact pressure
  // (the EHD fixed point at the last step, to 10x its tolerance)
  {
    std::array<std::vector<double>, 2> load, u;
    for (int g = 0; g < 2; ++g) {
      load[g] = r.snapshot.gears[g].film.p_pa;
      for (std::size_t c = 0; c < load[g].size(); ++c) load[g][c] += r.snapshot_contact_pa[g][c];
    }
    const GearPair pair(d.gears);
    model->displacement(d, pair, {r.snapshot.gears[0].gap.get(), r.snapshot.gears[1].gap.get()}, {&load[0], &load[1]},
                        op, u);
    double worst = 0;
    for (int g = 0; g < 2; ++g)
      for (std::size_t c = 0; c < u[g].size(); ++c)
        if (r.snapshot.gears[g].problem.cell_patch[c] == kFilmCell)
          worst = std::max(worst, std::abs(u[g][c] - r.snapshot_elastic_deformation_m[g][c]));
    EXPECT_LT(worst, 10 * o.ehd_tolerance_m);
  }
  // a restart goes on from there: one more period lands near the end state
  // (a march this coarse is not periodic to its tolerance in 3 periods, so
  // against the last period's own drift)
  ModelOptions again = o;
  again.restart = r.end_state;
  again.max_periods = 1;
  const Result p = evaluate(d, op, again);
  ASSERT_NE(p.status, EvalStatus::Failed) << p.message;
  EXPECT_EQ(p.periods, 1);
  const double drift_before = std::abs(r.last_period.back().h_m[1] - r.start_state.h1_m);
  const double drift_after = std::abs(p.last_period.back().h_m[1] - r.end_state->bushing.h1_m);
  EXPECT_LT(drift_after, std::max(2 * drift_before, 1e-3 * r.metrics.gaps[0].h_avg_m));
}

// The asymmetric machine's whole model (both gaps deforming, gap B's films
// with their own temperatures), coarse: it runs and both gaps hold their
// equilibria at every step.
TEST(TehdCoarse, AsymmetricMachineRunsItsWholeModel) {
  const Design d = load_design(egm_test::kSrc + "/designs/case2_asymmetric.toml");
  auto model = coarse_structure(d);
  ASSERT_TRUE(model->ok()) << model->report();
  ModelOptions o = coarse_tehd(model);
  // one period marched from near its state (no settling: the settling's EHD
  // rounds cost 10x the period here)
  o.max_periods = 1;
  o.quasi_static_start = false;
  BushingState start;
  start.h0_m = 1.2e-6;
  start.h1_m = 2.3e-6;
  start.h2_m = 1.8e-6;
  start.hb_m = 1.5e-6;
  o.initial_state = start;
  const Result r = evaluate(d, egm_test::case2_op(), o);
  std::printf("  %d periods, %d film solves, %.1f s\n", r.periods, r.film_solves, r.wall_time_s);
  ASSERT_NE(r.status, EvalStatus::Failed) << r.message;
  for (const StepRecord& s : r.last_period) {
    EXPECT_LE(s.block_residual, o.step_tolerance);
    EXPECT_LE(s.gear_residual, o.step_tolerance);
  }
  EXPECT_GT(r.metrics.gaps[1].max_film_temperature_k, 0);
  EXPECT_NE(r.metrics.gaps[1].elastic_deformation_max_m, 0);
}
