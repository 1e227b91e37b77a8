// The whole model at once (docs/model.md §4-§13): mixed film with flow factors,
// JFO cavitation, asperity contact, elastic deformation of bushing and gears
// (EHD iteration in every implicit step), thermal film with the solids'
// thermal deformation -- the full evaluation of Case 1B at 100 bar,
// 1000 rpm, at the default FE resolution (built here, no cache). Compared
// with: its own convergence criteria (periodic state, temperatures and
// thermal shape still), the energy balance (1 %, the issue's), and the
// rigid evaluation: face pressure bends the bushing away from the gears, so
// the largest gap must grow.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "test_support.hpp"

#include "egm/design_io.hpp"
#include "egm/ehd.hpp"
#include "egm/evaluate.hpp"
#include "egm/fixed_gap.hpp"
#include "egm/gear.hpp"

using namespace egm;

namespace {
// The FE model of a design, cached in the elastic tests' own directory.
std::shared_ptr<DeformationModel> structure_of(const Design& d) {
  StructureOptions so;
  so.cache_dir = (std::filesystem::temp_directory_path() / "egm_tehd_test_cache").string();
  return std::make_shared<DeformationModel>(d, so);
}
// The same, coarse (2 mm elements, 3 layers), for the asymmetric tests' run time.
std::shared_ptr<DeformationModel> coarse_structure_of(const Design& d) {
  StructureOptions so;
  so.element_size_m = 2e-3;
  so.layers = 3;
  so.cache_dir = (std::filesystem::temp_directory_path() / "egm_tehd_test_cache").string();
  return std::make_shared<DeformationModel>(d, so);
}
using egm_test::case2_op;  // 0.3 p_ref, 0.78 n_ref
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
  o.verify_step_equilibrium = true;
  ASSERT_TRUE(o.elastic && o.thermal && o.thermal_deformation);  // all on
  const Result r = evaluate(d, op, o);
  ASSERT_EQ(r.status, EvalStatus::Converged) << r.message;
  // every step in equilibrium, and one more period from the reported state
  // (every step's deformation, temperatures and thermal shape) comes back
  double drift = 0;
  egm_test::expect_periodic_equilibrium(d, op, o, r, &drift);
  EXPECT_LT(drift, 0.2 * o.periodic_tolerance);  // measured 1.35e-4 of the gap
  const Metrics& m = r.metrics;
  std::printf("  TEHD: %d periods, %d film solves, %.1f s; power %.3f W (rigid %.3f W); h min/max %.3f / %.3f um "
              "(rigid %.3f / %.3f um); film T max %.2f C; thermal deformation %.3f .. %.3f um\n",
              r.periods, r.film_solves, r.wall_time_s, m.gaps[0].total_power_w, rigid.metrics.gaps[0].total_power_w,
              m.gaps[0].h_min_m * 1e6, m.gaps[0].h_max_m * 1e6, rigid.metrics.gaps[0].h_min_m * 1e6, rigid.metrics.gaps[0].h_max_m * 1e6,
              m.gaps[0].max_film_temperature_k - 273.15, m.gaps[0].thermal_deformation_min_m * 1e6, m.gaps[0].thermal_deformation_max_m * 1e6);
  EXPECT_LE(r.periodic_error, o.periodic_tolerance);
  EXPECT_LE(m.temperature_change_k, o.thermal_tolerance_k);
  EXPECT_LE(m.thermal_deformation_change_m, o.thermal_deformation_tolerance_m);
  EXPECT_LT(m.gaps[0].heat_balance_error, 1e-12);  // exact to round-off (measured 5.5e-16)
  EXPECT_GT(m.gaps[0].h_max_m, rigid.metrics.gaps[0].h_max_m + 1e-6);
  EXPECT_GT(m.gaps[0].h_min_m, 0);
  EXPECT_NE(m.gaps[0].thermal_deformation_min_m, 0);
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
              rigid.metrics.machine_drain_leakage_m3_per_s * 6e7, hi.metrics.gaps[0].h_min_m * 1e6,
              hi.metrics.gaps[0].elastic_deformation_min_m * 1e6, hi.metrics.gaps[0].elastic_deformation_max_m * 1e6, hi.periods,
              hi.film_solves, hi.wall_time_s);
  EXPECT_LE(hi.periodic_error, o.periodic_tolerance);
  for (const StepRecord& s : hi.last_period) EXPECT_LE(s.verified_residual, 10 * o.step_tolerance) << s.phi_deg;
  EXPECT_GT(hi.metrics.gaps[0].elastic_deformation_max_m, 5e-6);  // the HP side bends open
  EXPECT_GT(hi.metrics.machine_drain_leakage_m3_per_s, 5 * lo.metrics.machine_drain_leakage_m3_per_s);
  EXPECT_GT(hi.metrics.machine_drain_leakage_m3_per_s, 5 * rigid.metrics.machine_drain_leakage_m3_per_s);
}

// Grid convergence of the elastic evaluation (issue 7): Case 1B, 100 bar,
// 1000 rpm, isothermal, JFO, the default film grid against refine 1 (4x the
// cells; the FE model the same). Compared with: the refined run. Measured:
// h0 5.632 / 5.671 um (0.7 %), h_avg 5.356 / 5.382 um (0.5 %), total power
// 17.34 / 17.27 W (0.4 %), h_min 0.820 / 0.817 um (0.4 %; its cell-centre
// value was 0.853 / 0.834 um, 2.3 %), drain leakage 0.01124 / 0.01147 l/min
// (2.0 %). With the solver of 973e5b2 (same model and
// tolerances) the refined run settled further along the equilibrium's tilt
// mode: h0 5.802 um, h_min 2.7 %, leakage 4.8 %. Before the film loads were
// integrated over the exact film parts, the equilibrium moved the other way
// (h0 5.84 / 5.54 um, h_avg 2.2 %, leakage 5.9 %), and with them but before
// the settling asked for a small Newton correction, refine 1 found no
// periodic state. The tilt mode (h0 down, h2 up: < 1 N per um) turns the
// film's remaining force error at the default grid (~4 N of 3340, second
// order) into tenths of a um of h0, so the leakage and h0 are kept to the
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
              a.gaps[0].h_avg_m * 1e6, b.gaps[0].h_avg_m * 1e6, a.gaps[0].h_min_m * 1e6, b.gaps[0].h_min_m * 1e6, a.gaps[0].total_power_w, b.gaps[0].total_power_w,
              a.gaps[0].drain_leakage_m3_per_s * 6e4, b.gaps[0].drain_leakage_m3_per_s * 6e4);
  constexpr double kTol = 2e-2;  // of the refined run's value (the criterion)
  EXPECT_NEAR(a.gaps[0].total_power_w / b.gaps[0].total_power_w, 1.0, kTol);
  EXPECT_NEAR(a.gaps[0].h_avg_m / b.gaps[0].h_avg_m, 1.0, kTol);
  // h_min with the film's boundary (film_thickness_range): measured 0.4 %; the
  // cell-centre minimum it replaced was 2.3 % off (first order: half a cell
  // inside the boundary where the tilted, bent bushing is closest)
  EXPECT_NEAR(a.gaps[0].h_min_m / b.gaps[0].h_min_m, 1.0, kTol);
  EXPECT_NEAR(a.gaps[0].drain_leakage_m3_per_s / b.gaps[0].drain_leakage_m3_per_s, 1.0, 6e-2);  // measured 2.0 % (4.8 % before): see above
  EXPECT_NEAR(coarse.snapshot_state.h0_m / fine.snapshot_state.h0_m, 1.0, 4e-2);  // measured 0.7 % (2.9 % before)
}

// The asymmetric machine's two gaps both deform (issue 10: "two gaps ... each with its own film,
// contact and deformation"): gap A with the floating block and the gears' A
// faces, gap B with the solid bearing (held over its back) and the gears' B
// faces, iterated with the march's EHD updates. Case 2 at 0.3 p_ref, 0.78
// n_ref, inlet 0.05 p_ref; checked at the last step of a short march (a
// coarse FE mesh, 2 mm x 3 layers; 8 steps, one period after the settling):
//  - the block's and the gears' equilibria hold at the step's final state;
//  - gap B is no longer uniform, and its film thickness less its rigid part
//    is the displacement of its own pressures (film + contact) through
//    DeformationModel::displacement_gap_b, to the EHD tolerance (the fixed
//    point), up to a uniform offset: the last accepted Newton correction of
//    h_B, < 1e-3 of the gap;
//  - gap B opens everywhere (the solid bearing's compression, ehd_test's
//    column, and the gears' faces).
TEST(Tehd, AsymmetricMachineDeformsBothGapsAtTheirOwnPressures) {
  const Design d = load_design(std::string(EGM_SOURCE_DIR) + "/designs/case2_asymmetric.toml");
  auto model = coarse_structure_of(d);
  ASSERT_TRUE(model->ok()) << model->report();
  ASSERT_NE(model->solid_bearing(), nullptr);
  ModelOptions o;
  // JFO: without a cavitation model gap B closed in the settling, its
  // sub-ambient pressures (down to -28 MPa) pulling its faces in
  o.film.cavitation = CavitationModel::MassConserving;
  o.thermal = false;
  o.steps_per_period = 8;
  o.max_periods = 1;
  o.deformation = model;
  o.verify_step_equilibrium = true;
  const OperatingCondition op = case2_op();
  const Result r = evaluate(d, op, o);
  ASSERT_NE(r.status, EvalStatus::Failed) << r.message;
  ASSERT_FALSE(r.last_period.empty());
  const StepRecord& last = r.last_period.back();
  EXPECT_LE(last.block_residual, o.step_tolerance);
  EXPECT_LE(last.gear_residual, o.step_tolerance);
  const Metrics& m = r.metrics;
  EXPECT_GT(m.gaps[1].elastic_deformation_min_m, 0);  // opens everywhere
  EXPECT_GT(m.gaps[1].elastic_deformation_max_m, m.gaps[1].elastic_deformation_min_m + 0.1e-6);
  EXPECT_GT(last.gaps[1].h_max_m, last.gaps[1].h_min_m + 0.1e-6);
  // the fixed point of gap B's deformation at the last step
  const FixedGapResult& b = r.snapshot_b;
  std::array<std::vector<double>, 2> load, u;
  for (int g = 0; g < 2; ++g) {
    load[g] = b.gears[g].film.p_pa;
    for (std::size_t c = 0; c < load[g].size(); ++c) load[g][c] += r.snapshot_contact_b_pa[g][c];
  }
  model->displacement_gap_b(d, GearPair(d.gears), {b.gears[0].gap.get(), b.gears[1].gap.get()}, {&load[0], &load[1]},
                            op, u);
  double lo = 1, hi = -1, umean = 0, n = 0;
  for (int g = 0; g < 2; ++g)
    for (std::size_t c = 0; c < u[g].size(); ++c) {
      if (b.gears[g].problem.cell_patch[c] != kFilmCell) continue;
      const double off = b.gears[g].problem.h_m[c] - u[g][c];  // the rigid h_B (no shaping in Case 2)
      lo = std::min(lo, off);
      hi = std::max(hi, off);
      EXPECT_NEAR(r.snapshot_elastic_deformation_b_m[g][c], u[g][c], 10 * o.ehd_tolerance_m);
      umean += u[g][c];
      n += 1;
    }
  EXPECT_LT(hi - lo, 10 * o.ehd_tolerance_m) << "gap B less its deformation is not uniform";
  EXPECT_NEAR(0.5 * (hi + lo), last.hb_m, 1e-3 * last.hb_m);
  umean /= n;
  std::printf("gap B: deformation %.3f .. %.3f um (mean %.3f um), h_B %.3f um, h_min/max %.3f / %.3f um\n",
              m.gaps[1].elastic_deformation_min_m * 1e6, m.gaps[1].elastic_deformation_max_m * 1e6, umean * 1e6,
              last.hb_m * 1e6, last.gaps[1].h_min_m * 1e6, last.gaps[1].h_max_m * 1e6);
}

// With the thermal model gap B's films have their own temperatures: the
// solid bearing's films heat up from their own shear and asperity friction.
// Checks, at the converged state (Case 2 at 0.3 p_ref, 0.78 n_ref, JFO, 8
// steps, rigid):
// - each gap-B film is solved at the temperatures of its own energy equation
//   (the field its Reynolds problem used against the energy equation
//   re-solved at the snapshot: within the thermal tolerance, the fixed point);
// - each gap-B thermal solution's energy balance is exact and the heat it
//   generates is gap B's mechanical power (shear + asperity friction +
//   leakage power of the same step, computed from the film's pressure and
//   flow fields) to 5 %, as for gap A (thermal_test);
// - gap B runs hotter than the inlet.
TEST(Tehd, AsymmetricGapBFilmsHaveTheirOwnTemperatures) {
  const Design d = load_design(std::string(EGM_SOURCE_DIR) + "/designs/case2_asymmetric.toml");
  ModelOptions o;  // thermal, JFO
  ASSERT_TRUE(o.thermal);
  o.film.cavitation = CavitationModel::MassConserving;
  o.steps_per_period = 8;
  o.max_periods = 20;  // converges in 14 (the temperatures and h_B settle together)
  const OperatingCondition op = case2_op();
  const Result r = evaluate(d, op, o);
  ASSERT_EQ(r.status, EvalStatus::Converged) << r.message;
  const Metrics& m = r.metrics;
  ASSERT_TRUE(m.asymmetric());
  const StepRecord& last = r.last_period.back();
  double generated = 0;
  for (int g = 0; g < 2; ++g) {
    const GearGapResult& G = r.snapshot_b.gears[g];
    const ThermalSolution& T = G.thermal;
    ASSERT_TRUE(T.ok()) << T.message;
    ASSERT_EQ(G.problem.temperature_k_cell.size(), G.problem.h_m.size()) << "gap B's film solved isothermal";
    EXPECT_LT(T.balance_error, 1e-12);  // round-off (measured 2e-15, 3.9e-15)
    generated += T.generated_w();
    double worst = 0;
    for (std::size_t c = 0; c < G.problem.h_m.size(); ++c)
      if (G.problem.cell_patch[c] == kFilmCell)
        worst = std::max(worst, std::abs(T.temperature_k[c] - G.problem.temperature_k_cell[c]));
    EXPECT_LE(worst, o.thermal_tolerance_k) << "gear " << g;
  }
  const double mech = last.gaps[1].shear_power_w + last.gaps[1].leakage_power_w;
  // flow-factor dissipation vs the mechanical power, mixed film (as gap A's; measured 2e-4)
  constexpr double kPowerTol = 1e-3;
  EXPECT_NEAR(generated, mech, kPowerTol * mech);
  EXPECT_GT(m.gaps[1].mean_film_temperature_k, op.temperature_k + 2);
  EXPECT_GT(m.gaps[1].max_film_temperature_k, m.gaps[1].mean_film_temperature_k);
  EXPECT_GT(last.gaps[1].max_film_temperature_k, op.temperature_k);
  std::printf("gap B: %.2f / %.2f C max / mean (gap A %.2f / %.2f C); heat %.1f W against %.1f W of power; h_B %.3f um\n",
              m.gaps[1].max_film_temperature_k - 273.15, m.gaps[1].mean_film_temperature_k - 273.15,
              m.gaps[0].max_film_temperature_k - 273.15, m.gaps[0].mean_film_temperature_k - 273.15, generated, mech,
              last.hb_m * 1e6);
}

// The thermal deformation of an asymmetric machine (elastically rigid, coarse
// FE): gap B's films heat the solid bearing's face and the gears' B faces,
// which grow into gap B as the block's and the A faces grow into gap A. Case
// 2 at 0.3 p_ref, 0.78 n_ref, JFO, 8 steps. Checks:
// - both gaps' thermal deformation closes them where the film is hottest
//   (min < -0.2 um) and stays small beside the elastic opening (< +0.5 um);
// - gap B is no longer uniform (Case 2's gears have no shaping: rigid, it is);
// - the crown of gap B's faces takes up part of the gap, so the gears settle
//   with gap B's rigid plane further out than without the thermal deformation.
TEST(Tehd, AsymmetricThermalDeformationOfBothGaps) {
  const Design d = load_design(std::string(EGM_SOURCE_DIR) + "/designs/case2_asymmetric.toml");
  auto model = coarse_structure_of(d);
  ASSERT_TRUE(model->ok()) << model->report();
  ModelOptions o;  // thermal, JFO
  o.film.cavitation = CavitationModel::MassConserving;
  o.steps_per_period = 8;
  o.max_periods = 30;
  const OperatingCondition op = case2_op();
  const Result rigid = evaluate(d, op, o);
  o.deformation = model;
  o.elastic = false;
  o.thermal_deformation = true;
  const Result r = evaluate(d, op, o);
  ASSERT_EQ(rigid.status, EvalStatus::Converged) << rigid.message;
  ASSERT_EQ(r.status, EvalStatus::Converged) << r.message;
  const Metrics& m = r.metrics;
  EXPECT_LT(m.gaps[0].thermal_deformation_min_m, -0.2e-6);
  EXPECT_LT(m.gaps[1].thermal_deformation_min_m, -0.2e-6);
  EXPECT_LT(m.gaps[0].thermal_deformation_max_m, 0.5e-6);
  EXPECT_LT(m.gaps[1].thermal_deformation_max_m, 0.5e-6);
  const StepRecord& last = r.last_period.back();
  EXPECT_GT(last.gaps[1].h_max_m - last.gaps[1].h_min_m, 0.2e-6);  // no longer uniform
  const StepRecord& last_rigid = rigid.last_period.back();
  EXPECT_GT(last.hb_m, last_rigid.hb_m + 0.2e-6);
  std::printf("thermal deformation: gap A %.3f .. %.3f um, gap B %.3f .. %.3f um; h_B %.3f um (rigid %.3f um), "
              "%d periods\n",
              m.gaps[0].thermal_deformation_min_m * 1e6, m.gaps[0].thermal_deformation_max_m * 1e6,
              m.gaps[1].thermal_deformation_min_m * 1e6, m.gaps[1].thermal_deformation_max_m * 1e6, last.hb_m * 1e6,
              last_rigid.hb_m * 1e6, r.periods);
}

// The fixed-gap what-if of gap B with its elastic deformation (coarse FE),
// Case 2 at 0.3 p_ref, 0.78 n_ref, uniform gap 1.5 um, isothermal:
// - the EHD loop converges and its films are those of the deformation it
//   reports: h - h_B re-derived from the films' own pressures (film + contact)
//   through displacement_gap_b, within 10x the EHD tolerance;
// - the solid bearing, held on its cover, deforms less than the floating
//   block at the same uniform gap (which bends open on its HP side against
//   its balance), and opens gap B everywhere (compressed by the film).
TEST(Tehd, FixedGapBDeformsTheSolidBearing) {
  const Design d = load_design(std::string(EGM_SOURCE_DIR) + "/designs/case2_asymmetric.toml");
  auto model = coarse_structure_of(d);
  ASSERT_TRUE(model->ok()) << model->report();
  FixedGapOptions o;
  o.film.cavitation = CavitationModel::MassConserving;
  o.deformation = model;
  BushingState s;
  s.h0_m = s.h1_m = s.h2_m = 1.5e-6;
  const OperatingCondition op = case2_op();
  const FixedGapResult ra = evaluate_fixed_gap(d, op, s, 0.0, o);
  o.solid_bearing_gap = true;
  const FixedGapResult rb = evaluate_fixed_gap(d, op, s, 0.0, o);
  ASSERT_TRUE(ra.ok) << ra.message;
  ASSERT_TRUE(rb.ok) << rb.message;
  EXPECT_TRUE(rb.ehd_converged);
  std::array<std::vector<double>, 2> load, u;
  for (int g = 0; g < 2; ++g) {
    load[g] = rb.gears[g].film.p_pa;
    const std::vector<double>& pc = rb.gears[g].contact.pressure_pa;
    for (std::size_t c = 0; c < load[g].size() && c < pc.size(); ++c) load[g][c] += pc[c];
  }
  model->displacement_gap_b(d, GearPair(d.gears), {rb.gears[0].gap.get(), rb.gears[1].gap.get()},
                            {&load[0], &load[1]}, op, u);
  double worst = 0;
  for (int g = 0; g < 2; ++g)
    for (std::size_t c = 0; c < u[g].size(); ++c)
      if (rb.gears[g].problem.cell_patch[c] == kFilmCell)
        worst = std::max(worst, std::abs(rb.gears[g].problem.h_m[c] - s.h0_m - u[g][c]));
  EXPECT_LT(worst, 10 * o.ehd_tolerance_m);
  EXPECT_GT(rb.min_deformation_m, 0);
  EXPECT_LT(rb.max_deformation_m, 0.8 * ra.max_deformation_m);
  std::printf("uniform 1.5 um: gap A deforms %.3f .. %.3f um, gap B %.3f .. %.3f um (%d / %d EHD iterations)\n",
              ra.min_deformation_m * 1e6, ra.max_deformation_m * 1e6, rb.min_deformation_m * 1e6,
              rb.max_deformation_m * 1e6, ra.ehd_iterations, rb.ehd_iterations);
}
