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

// Case 1B at 100 bar, 1000 rpm: converges to a periodic state in which every
// step is in equilibrium (PHYSICS.md §11-§12).
TEST(Evaluate, Case1BConvergesToPeriodicEquilibrium) {
  const Design d = load_design(kDesigns + "case1b.toml");
  const ModelOptions o = fast();
  const Result r = evaluate(d, op_at(100, 1000), o);
  ASSERT_EQ(r.status, EvalStatus::Converged) << r.message;
  EXPECT_LE(r.periodic_error, o.periodic_tolerance);
  ASSERT_EQ(r.last_period.size(), static_cast<std::size_t>(o.steps_per_period));
  for (const StepRecord& s : r.last_period) {
    // equilibrium residual of the accepted step (before its last small
    // correction): far below the forces involved
    EXPECT_LT(s.residual, 1e-2);
    EXPECT_GT(s.h_min_m, 0);
    EXPECT_GE(s.gni, 0);
    EXPECT_LT(s.gni, 1);
    // forces balance: film + contact + face (tooth spaces, grooves) = balance, to 1 %
    EXPECT_NEAR((s.film_force_n + s.contact_force_n + s.face_force_n) / s.balance_force_n, 1.0, 1e-2);
  }
  // periodic: the period's end state equals its start within the tolerance
  const StepRecord& first = r.last_period.front();
  const StepRecord& last = r.last_period.back();
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(first.h_m[k], last.h_m[k], 0.01 * r.metrics.h_avg_m);
  // metrics are what they claim
  EXPECT_NEAR(r.metrics.total_power_w, r.metrics.shear_power_w + r.metrics.leakage_power_w, 1e-12);
  EXPECT_NEAR(r.metrics.machine_total_power_w, 2 * r.metrics.total_power_w, 1e-9);
  EXPECT_GT(r.metrics.drain_leakage_m3_per_s, 0);
  EXPECT_LE(r.metrics.h_min_m, r.metrics.h_avg_m);
  EXPECT_LE(r.metrics.h_avg_m, r.metrics.h_max_m);
  EXPECT_GT(r.metrics.eta_hm, 0.5);
  EXPECT_LT(r.metrics.eta_hm, 1.0);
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
  EXPECT_LT(b.metrics.h_avg_m, a.metrics.h_avg_m);
  EXPECT_LT(b.metrics.drain_leakage_m3_per_s, a.metrics.drain_leakage_m3_per_s);
  EXPECT_GT(b.metrics.shear_power_w, a.metrics.shear_power_w);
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
  EXPECT_GT(j["interface"]["shear_power_w"].get<double>(), 0);
  EXPECT_GT(j["gap"]["h_min_um"].get<double>(), 0);
  // the leakage power with the mesh zones refined, and the face grid's alone
  // (they differ: the zones hold the lands narrower than a cell)
  const auto& zoom = j["leakage_power_zoom"];
  EXPECT_TRUE(zoom["enabled"].get<bool>());
  EXPECT_EQ(zoom["failed_gear_steps"].get<int>(), 0);
  EXPECT_GT(zoom["levels"].get<int>(), 0);
  EXPECT_NE(j["interface"]["leakage_power_w"].get<double>(), j["interface"]["leakage_power_face_grid_w"].get<double>());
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
