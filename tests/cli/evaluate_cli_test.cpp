// `egmopt evaluate` and `egmopt geometry` as a user runs them: every switch
// reaches the model (summary.json says so, and the result moves the way the
// switch means), the statuses and exit codes (0 done, 1 failed, 2 bad input),
// a failed evaluation prints and writes no results, and bad values of every
// option give one line naming it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "egm/design_io.hpp"
#include "egm/evaluate.hpp"
#include "egm/gear.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using egm_test::fresh_dir;
using egm_test::kEgmopt;
using egm_test::kSrc;
using egm_test::read_json;
using egm_test::sh;

namespace {
int quick(const fs::path& dir, const std::string& name, const std::string& extra,
          const std::string& design = kSrc + "/designs/case1b.toml") {
  return egm_test::quick_evaluate(dir, name, extra, design);
}
std::string text_of(const fs::path& p) { return egm_test::read_text(p.string()); }
}  // namespace

// A failed evaluation (the bushing lifts off: a fifth of the nominal HP
// balance area) exits 1; its summary carries the status and the reason and
// no metrics, the printed report none of a failed state's numbers, and no
// maps are left that would pass for its results.
TEST(EvaluateCli, FailedEvaluationExitsOneAndReportsNoResults) {
  const fs::path dir = fresh_dir("evaluate_cli_failed");
  const std::string design = egm_test::design_variant("case1b", "egm_evaluate_cli", "lift_off", "hp_area_mm2 = 615.0",
                                                      "hp_area_mm2 = 100.0");
  fs::create_directories(dir / "run");
  std::ofstream(dir / "run" / "h.png") << "a map of an earlier run";
  ASSERT_EQ(quick(dir, "run", "", design), 1);
  const auto j = read_json(dir / "run" / "summary.json");
  EXPECT_EQ(j.at("status"), "failed");
  EXPECT_NE(j.at("message").get<std::string>().find("lifts off"), std::string::npos) << j.at("message");
  for (const char* k : {"interface", "machine", "gap", "thermal", "end_state_um"}) EXPECT_FALSE(j.contains(k)) << k;
  const std::string out = text_of(dir / "run.txt");
  EXPECT_NE(out.find("no results"), std::string::npos) << out;
  for (const char* k : {"shear power", "total power", "film temperature", "-273.15"})
    EXPECT_EQ(out.find(k), std::string::npos) << k << " printed for a failed evaluation:\n" << out;
  EXPECT_FALSE(fs::exists(dir / "run" / "h.png"));
  EXPECT_TRUE(fs::exists(dir / "run" / "history.csv"));
}

// No periodic state within the periods allowed: status "not periodic", exit
// 0 (the last period's metrics are reported as such), the hint printed.
TEST(EvaluateCli, NotPeriodicSaysSoAndHowToGoOn) {
  const fs::path dir = fresh_dir("evaluate_cli_not_periodic");
  ASSERT_EQ(quick(dir, "run", "--max-periods 1"), 0);
  const auto j = read_json(dir / "run" / "summary.json");
  EXPECT_EQ(j.at("status"), "not periodic");
  EXPECT_EQ(j.at("periods"), 1);
  EXPECT_GT(j.at("periodic_error").get<double>(), 2e-3);
  EXPECT_NE(j.at("message").get<std::string>().find("no periodic steady state after 1 periods"), std::string::npos);
  EXPECT_NE(text_of(dir / "run.txt").find("--max-periods 2"), std::string::npos);
}

// Bad values of every option: exit 2, nothing run, one line naming the
// option and what it expects.
TEST(EvaluateCli, BadValuesExitTwoNamingTheOption) {
  const fs::path dir = fresh_dir("evaluate_cli_bad");
  const std::string d = kSrc + "/designs/case1b.toml";
  const std::pair<std::string, std::string> cases[] = {
      {"--op pressure_bar=abc,speed_rpm=1000", "--op: pressure_bar: expected a number"},
      {"--op speed_rpm=1000", "--op: missing pressure_bar"},
      {"--op pressure_bar=100", "--op: missing speed_rpm"},
      {"--op pressure_bar=100,speed_rpm=1000,flow=3", "--op: unknown key 'flow'"},
      {"--op pressure_bar=100,speed_rpm=-5", "--op: speed_rpm: expected a shaft speed"},
      {"--op pressure_bar=100,speed_rpm=1000,inlet_bar=200", "pump mode"},
      {"--op pressure_bar=100,speed_rpm=1000 --cavitation elrod", "--cavitation: unknown 'elrod'; valid: jfo, swift-stieber, none"},
      {"--op pressure_bar=100,speed_rpm=1000 --linear-solver lapack", "--linear-solver: unknown 'lapack'; valid: cholmod, umfpack, cg"},
      {"--op pressure_bar=100,speed_rpm=1000 --refine 9", "--refine: expected an integer in [0, 3]"},
      {"--op pressure_bar=100,speed_rpm=1000 --steps-per-period 7", "steps_per_period must divide"},
      {"--op pressure_bar=100,speed_rpm=1000 --max-step-iterations 0", "max_step_iterations must be >= 1"},
      {"--op pressure_bar=100,speed_rpm=1000 --zoom-min-cell-um 0", "--zoom-min-cell-um"},
      {"--op pressure_bar=100,speed_rpm=1000 --fixed-gap-um 2,x,3", "--fixed-gap-um"},
  };
  int k = 0;
  for (const auto& [args, expect] : cases) {
    const fs::path out = dir / ("run" + std::to_string(k)), log = dir / ("run" + std::to_string(k) + ".txt");
    ++k;
    EXPECT_EQ(sh(kEgmopt + " evaluate " + d + " " + args + " --quiet --out " + out.string() + " > " + log.string() + " 2>&1"), 2)
        << args;
    const std::string e = text_of(log);
    EXPECT_NE(e.find(expect), std::string::npos) << args << ": " << e;
    EXPECT_EQ(e.find("egmopt: error:"), 0u) << args << ": " << e;
    EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 1) << args << ": one line: " << e;
    EXPECT_FALSE(fs::exists(out / "summary.json")) << args << ": nothing is run";
  }
}

// `egmopt geometry`: the picture, the VTK grid, the tooth-space table over
// one pitch and the printed check of the design, against the geometry
// computed here.
TEST(GeometryCli, WritesPictureGridTableAndCheck) {
  const fs::path dir = fresh_dir("geometry_cli");
  ASSERT_EQ(sh(kEgmopt + " geometry " + kSrc + "/designs/case1b.toml --angle 5 --out " + (dir / "g").string() + " > " +
               (dir / "g.txt").string() + " 2>&1"),
            0);
  const egm::Design d = egm::load_design(kSrc + "/designs/case1b.toml");
  const egm::GearPair pair(d.gears);
  const int z = pair.gear().teeth();
  // the picture: a PNG of a size a person can read
  std::ifstream png(dir / "g" / "geometry.png", std::ios::binary);
  char sig[8] = {};
  png.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  EXPECT_GT(fs::file_size(dir / "g" / "geometry.png"), 10000u);
  // the grid: both gears' cells (legacy VTK, one cell per grid cell)
  const std::string vtk = text_of(dir / "g" / "geometry.vtk");
  const egm::GridOptions go;
  const std::size_t cells = 2 * static_cast<std::size_t>(go.n_theta(z)) * go.n_r();
  EXPECT_NE(vtk.find("CELLS " + std::to_string(cells) + " "), std::string::npos) << vtk.substr(0, 400);
  // the table: 61 angles over a pitch from 5 deg, both gears, every space;
  // at 5 deg the areas are those of GearPair::tooth_space_areas
  std::ifstream csv(dir / "g" / "tooth_spaces.csv");
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "shaft_angle_deg,gear,space,area_mm2,centroid_x_mm,centroid_y_mm");
  const auto at5 = pair.tooth_space_areas(0, 5 * egm::kPi / 180);
  int rows = 0;
  while (std::getline(csv, line)) {
    double ang, gear, space, area, cx, cy;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf", &ang, &gear, &space, &area, &cx, &cy), 6) << line;
    if (rows < z) {
      EXPECT_EQ(ang, 5.0);
      EXPECT_NEAR(area, at5[static_cast<std::size_t>(space)].area_m2 * 1e6, 1e-4);
    }
    EXPECT_GE(area, 0) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 61 * 2 * z);
  // the printed check: the displacement from the geometry against the stated one
  const std::string out = text_of(dir / "g.txt");
  char expect[80];
  std::snprintf(expect, sizeof expect, "displacement  %.3f cc/rev from the geometry, %.3f stated", pair.displacement_m3() * 1e6,
                d.stated_displacement_m3 * 1e6);
  EXPECT_NE(out.find(expect), std::string::npos) << out;
  // the nominal balance, printed as the design file's lines: they load, and
  // carry the face load (its own test: face_load_test) at the stated 3 %
  const std::size_t at = out.find("hp_area_mm2 = ");
  ASSERT_NE(at, std::string::npos) << out;
  const std::string area = out.substr(at, out.find('\n', at) - at);
  const std::size_t pt = out.find("hp_force_point_mm = ");
  const std::string point = out.substr(pt, out.find('\n', pt) - pt);
  const egm::Design nominal = egm::load_design(egm_test::design_variant(
      "case1b", "geometry_cli", "nominal", "hp_area_mm2 = 615.0\nhp_force_point_mm = [15.0, -6.47]", area + "\n" + point));
  EXPECT_NEAR(nominal.bushing.balance.hp_area_m2 * 1e6, 1.03 * 595.79, 0.1) << area;
  EXPECT_NEAR(nominal.bushing.balance.hp_point_m.y * 1e3, -6.51, 0.01) << point;
  EXPECT_EQ(sh(kEgmopt + " geometry " + kSrc + "/designs/case1b.toml --refine 7 --out " + (dir / "bad").string() +
               " > /dev/null 2>&1"),
            2);
}

// A new design without [bushing.balance]: `egmopt geometry` runs and prints
// a nominal balance for it, a fixed-gap evaluation runs (it needs none), and
// a full evaluation is refused with exit 2, saying where to get one.
TEST(GeometryCli, DesignWithoutBalanceIsToldHowToGetOne) {
  const fs::path dir = fresh_dir("geometry_cli_no_balance");
  const std::string design = egm_test::design_variant(
      "case1b", "geometry_cli", "no_balance",
      "[bushing.balance]            # ours: see designs/README.md, \"The nominal balance\"\nhp_area_mm2 = 615.0\n"
      "hp_force_point_mm = [15.0, -6.47]\nlp_area_mm2 = 300.0\nlp_centroid_mm = [15.0, 8.0]\n",
      "");
  ASSERT_EQ(sh(kEgmopt + " geometry " + design + " --out " + (dir / "g").string() + " > " + (dir / "g.txt").string() +
               " 2>&1"),
            0)
      << text_of(dir / "g.txt");
  EXPECT_NE(text_of(dir / "g.txt").find("hp_area_mm2 = 613.7"), std::string::npos) << text_of(dir / "g.txt");
  EXPECT_EQ(sh(kEgmopt + " evaluate " + design + " --op pressure_bar=100,speed_rpm=1000 --fixed-gap-um 2,4,3 --out " +
               (dir / "f").string() + " > /dev/null 2>&1"),
            0);
  EXPECT_EQ(sh(kEgmopt + " evaluate " + design + " --op pressure_bar=100,speed_rpm=1000 --out " + (dir / "e").string() +
               " > " + (dir / "e.txt").string() + " 2>&1"),
            2);
  const std::string e = text_of(dir / "e.txt");
  EXPECT_NE(e.find("bushing.balance: missing"), std::string::npos) << e;
  EXPECT_NE(e.find("`egmopt geometry " + design + "` prints a nominal [bushing.balance]"), std::string::npos) << e;
  EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 1) << e;  // one line
}

// The asymmetric machine through the command line: both gaps in the
// summary, the machine as their sum, gap B's film forces against gap A's
// on the gears (their axial balance).
TEST(EvaluateCli, AsymmetricMachineReportsBothGaps) {
  const fs::path dir = fresh_dir("evaluate_cli_asymmetric");
  ASSERT_EQ(sh(kEgmopt + " evaluate " + kSrc + "/designs/case2_asymmetric.toml " +
               "--op pressure_bar=62.1,inlet_bar=10.35,speed_rpm=7800 --isothermal --cavitation none " +
               "--steps-per-period 8 --quiet --out " + (dir / "run").string() + " > " + (dir / "run.txt").string() + " 2>&1"),
            0) << text_of(dir / "run.txt");
  const auto j = read_json(dir / "run" / "summary.json");
  ASSERT_EQ(j.at("status"), "converged");
  EXPECT_EQ(j.at("balance"), "asymmetric");
  const auto& a = j.at("gap_a");
  const auto& b = j.at("gap_b");
  // both gaps as the same evaluation gives them in process (the machine is
  // gap A + gap B, not the interfaces x one gap)
  egm::OperatingCondition op = egm_test::case2_op();
  egm::ModelOptions o;
  o.thermal = false;
  o.steps_per_period = 8;
  const egm::Result r = egm::evaluate(egm::load_design(kSrc + "/designs/case2_asymmetric.toml"), op, o);
  ASSERT_EQ(r.status, egm::EvalStatus::Converged) << r.message;
  constexpr double kRelTol = 1e-12;
  EXPECT_NEAR(b["shear_power_w"].get<double>() / r.metrics.gaps[1].shear_power_w, 1.0, kRelTol);
  EXPECT_NEAR(b["leakage_power_w"].get<double>() / r.metrics.gaps[1].leakage_power_w, 1.0, kRelTol);
  EXPECT_NEAR(b["drain_leakage_l_per_min"].get<double>() / (r.metrics.gaps[1].drain_leakage_m3_per_s * 6e4), 1.0, kRelTol);
  EXPECT_NEAR(a["total_power_w"].get<double>() / r.metrics.gaps[0].total_power_w, 1.0, kRelTol);
  EXPECT_NEAR(j["machine"]["total_power_w"].get<double>() / r.metrics.machine_total_power_w, 1.0, kRelTol);
  EXPECT_NEAR(j["end_state_hb_um"].get<double>() / (r.snapshot_state.hb_m * 1e6), 1.0, kRelTol);
  // the gears float between the gaps: over the period their loads balance
  // (each step to the step tolerance, 1e-4 of the balance force; measured 4.4e-5)
  const double fa = a["film_force_n"].get<double>() + a["contact_force_n"].get<double>();
  const double fb = b["film_force_n"].get<double>() + b["contact_force_n"].get<double>();
  EXPECT_NEAR(fa / fb, 1.0, 1.5e-4);
  EXPECT_NE(text_of(dir / "run.txt").find("gap B (solid bearing)"), std::string::npos);
}
