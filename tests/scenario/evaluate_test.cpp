// The full evaluation (issue 7): force balance of the bushing, the implicit
// march and the periodic steady state, and what a user gets from it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "egm/design_io.hpp"
#include "egm/evaluate.hpp"
#include "egm/gear.hpp"
#include "test_support.hpp"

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
ModelOptions fast() {
  ModelOptions o;
  o.film.cavitation = CavitationModel::None;
  return o;
}
}  // namespace

// Case 1B at 100 bar, 1000 rpm, the command line's default model (mixed
// film, contact, JFO, thermal): a periodic state in which every step is in equilibrium, checked
// from outside the solver (egm_test::expect_periodic_equilibrium: the loads
// the records hold, and one more period marched from the reported end state).
TEST(Evaluate, Case1BPeriodicStateHoldsWhenCheckedIndependently) {
  const Design d = load_design(kDesigns + "case1b.toml");
  ModelOptions o;
  o.film.cavitation = CavitationModel::MassConserving;
  o.verify_step_equilibrium = true;
  const Result r = evaluate(d, op_at(100, 1000), o);
  ASSERT_EQ(r.status, EvalStatus::Converged) << r.message;
  double drift = 0;
  const Result again = egm_test::expect_periodic_equilibrium(d, op_at(100, 1000), o, r, &drift);
  // within the tolerance the drift is a few % of it (measured 4.4e-5 of the gap)
  EXPECT_LT(drift, 0.1 * o.periodic_tolerance);
  // The re-marched period's metrics: the same state, so the same numbers
  // (measured: total power 4.8e-4, drain leakage 1.4e-4 apart, peak film
  // temperature 0.051 K; the temperatures were updated once in between)
  std::printf("  re-marched period against the last: total power %.2e, drain leakage %.2e, peak film temperature %.3f K\n",
              again.metrics.gaps[0].total_power_w / r.metrics.gaps[0].total_power_w - 1,
              again.metrics.gaps[0].drain_leakage_m3_per_s / r.metrics.gaps[0].drain_leakage_m3_per_s - 1,
              again.metrics.gaps[0].max_film_temperature_k - r.metrics.gaps[0].max_film_temperature_k);
  EXPECT_NEAR(again.metrics.gaps[0].total_power_w / r.metrics.gaps[0].total_power_w, 1.0, 1e-3);
  EXPECT_NEAR(again.metrics.gaps[0].drain_leakage_m3_per_s / r.metrics.gaps[0].drain_leakage_m3_per_s, 1.0, 4e-4);
  EXPECT_NEAR(again.metrics.gaps[0].max_film_temperature_k, r.metrics.gaps[0].max_film_temperature_k, 0.15);
  EXPECT_GT(r.metrics.gaps[0].drain_leakage_m3_per_s, 0);
  EXPECT_LE(r.metrics.gaps[0].h_min_m, r.metrics.gaps[0].h_avg_m);
  EXPECT_LE(r.metrics.gaps[0].h_avg_m, r.metrics.gaps[0].h_max_m);
}

// The check above can fail: a state that is not periodic (the end state
// moved by 10 % of the gap) does not come back within the tolerance, and a
// record whose balance load is off by 1 % is not in equilibrium.
TEST(Evaluate, PeriodicityCheckRejectsAPerturbedState) {
  const Design d = load_design(kDesigns + "case1b.toml");
  ModelOptions o = fast();
  o.verify_step_equilibrium = true;
  const Result r = evaluate(d, op_at(100, 1000), o);
  ASSERT_EQ(r.status, EvalStatus::Converged) << r.message;
  auto moved = std::make_shared<MarchState>(*r.end_state);
  moved->bushing.h1_m *= 1.10;
  ModelOptions again = o;
  again.restart = moved;
  again.max_periods = 1;
  const Result p = evaluate(d, op_at(100, 1000), again);
  ASSERT_FALSE(p.last_period.empty()) << p.message;
  const double hbar = (moved->bushing.h0_m + moved->bushing.h1_m + moved->bushing.h2_m) / 3;
  EXPECT_GT(std::abs(p.last_period.back().h_m[1] - moved->bushing.h1_m), o.periodic_tolerance * hbar);
  for (const StepRecord& s : r.last_period) {
    const double rf = s.film.force_n + s.contact.force_n + s.face.force_n - 1.01 * s.balance.force_n;
    EXPECT_GT(std::abs(rf) / s.balance.force_n, 10 * o.step_tolerance);
  }
}

// The asperity friction's power (seed 3.26: tau_c = mu_f p_c against the
// sliding) at the period's last step, recomputed here from that step's
// contact pressure field: mu_f sum p_c |omega_g r| dA over the film cells.
// It is part of the shear power, and the period mean is the metric.
TEST(Evaluate, ContactFrictionPowerIsTheQuadratureOfTheContactField) {
  const Design d = load_design(kDesigns + "case1b.toml");
  const Result r = evaluate(d, op_at(100, 1000), fast());
  ASSERT_EQ(r.status, EvalStatus::Converged) << r.message;
  const GearPair pair(d.gears);
  double P = 0;
  for (int g = 0; g < 2; ++g) {
    const GearGapResult& G = r.snapshot.gears[g];
    const StructuredGrid& SG = G.gap->grid;
    const double w = std::abs(pair.angular_velocity(g, op_at(100, 1000).speed_rad_per_s));
    for (int c = 0; c < SG.cells(); ++c)
      if (G.problem.cell_patch[c] == kFilmCell)
        P += d.contact.friction_coefficient * r.snapshot_contact_pa[g][c] * w * SG.xi_c(c % SG.n_xi()) *
             G.problem.film_area(c);
  }
  const StepRecord& last = r.last_period.back();
  ASSERT_GT(P, 0);  // (the thin corner is in contact at this condition)
  EXPECT_NEAR(last.gaps[0].contact_friction_power_w / P, 1.0, 1e-12);
  EXPECT_LT(last.gaps[0].contact_friction_power_w, last.gaps[0].shear_power_w);
  double mean = 0;
  for (const StepRecord& s : r.last_period) mean += s.gaps[0].contact_friction_power_w / static_cast<double>(r.last_period.size());
  EXPECT_NEAR(r.metrics.gaps[0].contact_friction_power_w / mean, 1.0, 1e-12);
}

// More HP balance area presses the bushing harder: a thinner film, less
// leakage, more shear (the trade-off the optimizer explores, seed Ch. 8).
TEST(Evaluate, LargerBalanceAreaThinsTheGap) {
  Design d = load_design(kDesigns + "case1b.toml");
  const ModelOptions o = fast();
  const Result a = evaluate(d, op_at(100, 1000), o);
  d.bushing.balance.hp_area_m2 *= 1.03;
  const Result b = evaluate(d, op_at(100, 1000), o);
  ASSERT_EQ(a.status, EvalStatus::Converged) << a.message;
  ASSERT_EQ(b.status, EvalStatus::Converged) << b.message;
  EXPECT_LT(b.metrics.gaps[0].h_avg_m, a.metrics.gaps[0].h_avg_m);
  EXPECT_LT(b.metrics.gaps[0].drain_leakage_m3_per_s, a.metrics.gaps[0].drain_leakage_m3_per_s);
  EXPECT_GT(b.metrics.gaps[0].shear_power_w, a.metrics.gaps[0].shear_power_w);
}

// Bad settings come back as a failed result with the reason, not an exception.
TEST(Evaluate, BadOptionsAreAStatus) {
  const Design d = load_design(kDesigns + "case1b.toml");
  ModelOptions o = fast();
  o.steps_per_period = 7;  // does not divide 32 cells per pitch
  const Result r = evaluate(d, op_at(100, 1000), o);
  EXPECT_EQ(r.status, EvalStatus::Failed);
  EXPECT_NE(r.message.find("steps_per_period"), std::string::npos) << r.message;
  OperatingCondition stopped = op_at(100, 1000);
  stopped.speed_rad_per_s = 0;
  EXPECT_EQ(evaluate(d, stopped, fast()).status, EvalStatus::Failed);
}

TEST(Evaluate, CommandWritesSummaryHistoryAndMaps) {
  const fs::path out = fs::temp_directory_path() / "egm_evaluate_cli";
  fs::remove_all(out);
  const std::string cmd = std::string(EGM_BINARY_DIR) + "/egmopt evaluate " + kDesigns +
                          "case1b.toml --op pressure_bar=100,speed_rpm=1000 --cavitation none --quiet --out " +
                          out.string() + " > " + out.string() + ".txt";
  ASSERT_EQ(WEXITSTATUS(std::system(cmd.c_str())), 0);
  for (const char* f : {"summary.json", "history.csv", "fields.vtk", "h.png", "p.png", "theta.png", "contact.png",
                        "mean_h.png", "mean_p.png", "mean_theta.png", "mean_contact.png"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  std::ifstream in(out / "summary.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["status"], "converged");
  // summary.json holds what the same evaluation gives in process (the
  // command's switches map onto these options)
  ModelOptions o;
  o.film.cavitation = CavitationModel::None;
  const Result r = evaluate(load_design(kDesigns + "case1b.toml"), op_at(100, 1000), o);
  ASSERT_EQ(r.status, EvalStatus::Converged) << r.message;
  const auto& jf = j["interface"];
  constexpr double kRelTol = 1e-12;  // (JSON keeps 17 digits; the same computation)
  EXPECT_NEAR(jf["shear_power_w"].get<double>() / r.metrics.gaps[0].shear_power_w, 1.0, kRelTol);
  EXPECT_NEAR(jf["contact_friction_power_w"].get<double>() / r.metrics.gaps[0].contact_friction_power_w, 1.0, kRelTol);
  EXPECT_NEAR(jf["leakage_power_w"].get<double>() / r.metrics.gaps[0].leakage_power_w, 1.0, kRelTol);
  EXPECT_NEAR(jf["total_power_w"].get<double>() / r.metrics.gaps[0].total_power_w, 1.0, kRelTol);
  EXPECT_NEAR(jf["drain_leakage_l_per_min"].get<double>() / (r.metrics.gaps[0].drain_leakage_m3_per_s * 6e4), 1.0, kRelTol);
  EXPECT_NEAR(j["gap"]["h_min_um"].get<double>() / (r.metrics.gaps[0].h_min_m * 1e6), 1.0, kRelTol);
  EXPECT_NEAR(j["gap"]["gni_mean"].get<double>() / r.metrics.gaps[0].gni, 1.0, kRelTol);
  EXPECT_NEAR(j["machine"]["total_power_w"].get<double>() / r.metrics.machine_total_power_w, 1.0, kRelTol);
  // The leakage power with the mesh zones refined, and the face grid's alone:
  // the face grid misses the flow of the lands narrower than a cell, which
  // only adds dissipation, so the zones' value is larger (measured 1.56x here,
  // without a cavitation model; 1.35x with the JFO)
  const auto& zoom = j["leakage_power_zoom"];
  EXPECT_TRUE(zoom["enabled"].get<bool>());
  EXPECT_EQ(zoom["failed_gear_steps"].get<int>(), 0);
  EXPECT_GT(zoom["levels"].get<int>(), 0);
  EXPECT_NEAR(jf["leakage_power_w"].get<double>() / jf["leakage_power_face_grid_w"].get<double>(), 1.56, 0.05);
  // history: a header and one row per step of every period, the face grid's
  // leakage power in the last column
  std::ifstream h(out / "history.csv");
  std::string header;
  std::getline(h, header);
  EXPECT_EQ(header.substr(header.rfind(',') + 1), "leakage_power_face_grid_w");
  int rows = 0;
  for (std::string line; std::getline(h, line);) ++rows;
  EXPECT_EQ(rows % 16, 0);
  EXPECT_GE(rows, 16);
}
