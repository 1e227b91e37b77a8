// `egmopt evaluate`'s model switches as a user runs them: each reaches the
// model (summary.json says so) and moves the result the way it means.
// Whole evaluations through the command line (tens of seconds; minutes under
// the sanitizers, which leave this file out: label sanitizer_slow -- the
// paths behind the switches are held there by the in-process tests).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "test_support.hpp"

namespace fs = std::filesystem;
using egm_test::fresh_dir;
using egm_test::kEgmopt;
using egm_test::kSrc;
using egm_test::quick_evaluate;
using egm_test::read_json;
using egm_test::sh;

namespace {
int quick(const fs::path& dir, const std::string& name, const std::string& extra) {
  return quick_evaluate(dir, name, extra, kSrc + "/designs/case1b.toml");
}
std::string text_of(const fs::path& p) { return egm_test::read_text(p.string()); }
// The FE influence matrices of the deformation runs, cached for this test file.
std::string cache_env() {
  const char* given = std::getenv("EGMOPT_CACHE_DIR");
  return std::string("EGMOPT_CACHE_DIR=") +
         (given ? given : (fs::temp_directory_path() / "egm_evaluate_cli_test_cache").string()) + " ";
}
}  // namespace

// Each switch reaches the model, and its result moves the way it means.
TEST(EvaluateCli, ModelSwitchesReachTheModel) {
  const fs::path dir = fresh_dir("evaluate_cli_switches");
  ASSERT_EQ(quick(dir, "base", ""), 0);
  const auto base = read_json(dir / "base" / "summary.json");
  ASSERT_EQ(base.at("status"), "converged");
  EXPECT_EQ(base["model"]["cavitation"], "none");
  EXPECT_EQ(base["model"]["thermal"], false);
  EXPECT_EQ(base["model"]["steps_per_period"], 8);
  EXPECT_GT(base["interface"]["contact_friction_power_w"].get<double>(), 0);  // (in contact at this condition)
  {  // --full-film: smooth surfaces, no contact
    ASSERT_EQ(quick(dir, "full_film", "--full-film"), 0);
    const auto j = read_json(dir / "full_film" / "summary.json");
    EXPECT_EQ(j["model"]["mixed_lubrication"], false);
    EXPECT_EQ(j["model"]["contact"], false);
    EXPECT_EQ(j["interface"]["contact_friction_power_w"].get<double>(), 0.0);
    EXPECT_EQ(j["gap"]["contact_area_percent"].get<double>(), 0.0);
  }
  {  // --no-contact: flow factors kept, no asperity load: the bushing sits closer
    ASSERT_EQ(quick(dir, "no_contact", "--no-contact"), 0);
    const auto j = read_json(dir / "no_contact" / "summary.json");
    EXPECT_EQ(j["model"]["mixed_lubrication"], true);
    EXPECT_EQ(j["model"]["contact"], false);
    EXPECT_EQ(j["interface"]["contact_friction_power_w"].get<double>(), 0.0);
    EXPECT_LT(j["gap"]["h_min_um"].get<double>(), base["gap"]["h_min_um"].get<double>());
  }
  {  // --no-zoom: the face grid's leakage power, and no refinement run
    ASSERT_EQ(quick(dir, "no_zoom", "--no-zoom"), 0);
    const auto j = read_json(dir / "no_zoom" / "summary.json");
    EXPECT_EQ(j["leakage_power_zoom"]["enabled"], false);
    EXPECT_EQ(j["leakage_power_zoom"]["fine_solves"], 0);
    EXPECT_EQ(j["interface"]["leakage_power_w"], j["interface"]["leakage_power_face_grid_w"]);
    EXPECT_EQ(j["interface"]["leakage_power_face_grid_w"], base["interface"]["leakage_power_face_grid_w"]);
  }
  {  // --linear-solver: the same film to the solvers' round-off (CG, 17x slower here:
     // film_verification_test's LinearSolversAgree)
    ASSERT_EQ(quick(dir, "umfpack", "--linear-solver umfpack"), 0);
    const auto j = read_json(dir / "umfpack" / "summary.json");
    EXPECT_EQ(j["model"]["linear_solver"], "umfpack");
    const double p = j["interface"]["total_power_w"], p0 = base["interface"]["total_power_w"];
    EXPECT_NEAR(p / p0, 1.0, 1e-9);
  }
  {  // --max-step-iterations reaches the march
    ASSERT_EQ(quick(dir, "iterations", "--max-step-iterations 20"), 0);
    EXPECT_EQ(read_json(dir / "iterations" / "summary.json")["model"]["max_step_iterations"], 20);
  }
  {  // --refine 1: 4x the cells, the same state to the grid's convergence (0.5 % on h_avg)
    ASSERT_EQ(quick(dir, "refine", "--refine 1"), 0);
    const auto j = read_json(dir / "refine" / "summary.json");
    EXPECT_EQ(j["model"]["grid_refine"], 1);
    EXPECT_NEAR(j["gap"]["h_avg_um"].get<double>() / base["gap"]["h_avg_um"].get<double>(), 1.0, 0.01);
  }
}

// --deformation and --thermal-deformation (FE influence matrices, cached):
// the elastic run bends the gap open somewhere and says so; the thermal one
// needs the thermal model (--isothermal with it is bad input).
TEST(EvaluateCli, DeformationSwitchesReachTheModel) {
  const fs::path dir = fresh_dir("evaluate_cli_deformation");
  const std::string env = cache_env();
  // (the JFO: without a cavitation model the bent plate's sub-ambient film pulls a corner shut)
  ASSERT_EQ(sh(env + kEgmopt + " evaluate " + kSrc + "/designs/case1b.toml --op pressure_bar=100,speed_rpm=1000 " +
               "--isothermal --steps-per-period 8 --deformation --quiet --out " +
               (dir / "elastic").string() + " > " + (dir / "elastic.txt").string() + " 2>&1"),
            0) << text_of(dir / "elastic.txt");
  const auto e = read_json(dir / "elastic" / "summary.json");
  EXPECT_EQ(e["model"]["elastic_deformation"], true);
  EXPECT_EQ(e["model"]["thermal_deformation"], false);
  EXPECT_TRUE(e["elastic_deformation"]["on"].get<bool>());
  EXPECT_GT(e["elastic_deformation"]["max_um"].get<double>(), 1.0);  // the HP side bends open by microns
  EXPECT_TRUE(fs::exists(dir / "elastic" / "elastic_deformation.png"));
  ASSERT_EQ(sh(env + kEgmopt + " evaluate " + kSrc + "/designs/case1b.toml --op pressure_bar=100,speed_rpm=1000 " +
               "--cavitation none --steps-per-period 8 --thermal-deformation --quiet --out " +
               (dir / "thermal").string() + " > " + (dir / "thermal.txt").string() + " 2>&1"),
            0) << text_of(dir / "thermal.txt");
  const auto t = read_json(dir / "thermal" / "summary.json");
  EXPECT_EQ(t["model"]["elastic_deformation"], false);
  EXPECT_EQ(t["model"]["thermal_deformation"], true);
  EXPECT_LT(t["thermal"]["thermal_deformation"]["min_um"].get<double>(), 0);  // the hot faces grow into the gap
  EXPECT_EQ(quick(dir, "bad", "--thermal-deformation"), 2);  // (quick is isothermal)
}

