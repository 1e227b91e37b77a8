// The asymmetric machine (issue 10, docs/model.md §11, seed Ch. 7): a floating
// bearing block on one side (gap A, 3 DOF, casing friction), a solid bearing
// on the other (gap B, uniform rigid gap h_B), the gears floating axially
// between the two; designs/case2_asymmetric.toml.
#include <gtest/gtest.h>

#include "test_support.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "egm/design_io.hpp"
#include "egm/evaluate.hpp"
#include "egm/fixed_gap.hpp"

using namespace egm;
namespace fs = std::filesystem;

namespace {
const std::string kDesigns = std::string(EGM_SOURCE_DIR) + "/designs/";

// designs/case2_asymmetric.toml with one textual replacement, in a scratch file.
std::string variant(const std::string& name, const std::string& from, const std::string& to) {
  return egm_test::design_variant("case2_asymmetric", "egm_asymmetric_test", name, from, to);
}
using egm_test::line_of;
std::string error_of(const std::string& path) { return egm_test::design_error(path); }

using egm_test::case2_op;

// Cheap: no cavitation, isothermal, rigid, 8 steps per pitch.
ModelOptions fast() {
  ModelOptions o;
  o.film.cavitation = CavitationModel::None;
  o.thermal = false;
  o.steps_per_period = 8;
  return o;
}





double mean_hb(const Result& r) {
  double s = 0;
  for (const StepRecord& x : r.last_period) s += x.hb_m;
  return s / static_cast<double>(r.last_period.size());
}
}  // namespace

TEST(AsymmetricDesign, ReadsBalance) {
  EXPECT_TRUE(load_design(kDesigns + "case2_asymmetric.toml").asymmetric());
  EXPECT_FALSE(load_design(kDesigns + "case2.toml").asymmetric());  // default symmetric
  EXPECT_FALSE(load_design(kDesigns + "case1b.toml").asymmetric());
}

TEST(AsymmetricDesign, BadInputNamesFileLineKey) {
  {
    const auto p = variant("bad_choice", "balance = \"asymmetric\"       #", "balance = \"lopsided\" #");
    const std::string e = error_of(p);
    EXPECT_NE(e.find(p + ":" + std::to_string(line_of(p, "balance = \"lopsided\"")) + ": machine.balance"),
              std::string::npos) << e;
    EXPECT_NE(e.find("asymmetric"), std::string::npos) << e;  // says what is expected
    EXPECT_EQ(e.find('\n'), std::string::npos) << "one line";
  }
  {
    const auto p = variant("bad_type", "balance = \"asymmetric\"       #", "balance = 1 #");
    const std::string e = error_of(p);
    EXPECT_NE(e.find(p + ":" + std::to_string(line_of(p, "balance = 1")) + ": machine.balance"), std::string::npos) << e;
  }
  {
    const auto p = variant("bad_interfaces", "interfaces = 2 ", "interfaces = 1 ");
    const std::string e = error_of(p);
    EXPECT_NE(e.find(p + ":" + std::to_string(line_of(p, "interfaces = 1")) + ": machine.interfaces"),
              std::string::npos) << e;
    EXPECT_NE(e.find("expected interfaces = 2"), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << "one line";
  }
}

// (1) At the converged periodic state every step of the last period is in
// equilibrium: the block's three equations and the gears' axial one, and the
// gears' balance holds in the recorded forces: gap A's film + contact force
// on the gears equals gap B's.
TEST(Asymmetric, Case2ConvergesWithBothGapsInBalance) {
  // the design as it is, with the floating block's casing friction
  const Design d = load_design(kDesigns + "case2_asymmetric.toml");
  ASSERT_TRUE(d.bushing.friction.has_value());
  ModelOptions o = fast();
  o.verify_step_equilibrium = true;  // residuals at each step's final state
  const Result r = evaluate(d, case2_op(), o);
  ASSERT_EQ(r.status, EvalStatus::Converged) << r.message;
  ASSERT_EQ(r.last_period.size(), static_cast<std::size_t>(o.steps_per_period));
  ASSERT_TRUE(r.metrics.asymmetric());
  double worst_block = 0, worst_gear = 0;
  for (const StepRecord& s : r.last_period) {
    worst_block = std::max(worst_block, s.block_residual);
    worst_gear = std::max(worst_gear, s.gear_residual);
    // the block's three and the gears' equilibrium at the step's final
    // state: within the step tolerance
    EXPECT_GE(s.block_residual, 0);
    EXPECT_LE(s.block_residual, o.step_tolerance);
    EXPECT_LE(s.gear_residual, o.step_tolerance);
    EXPECT_EQ(s.verified_residual, std::max(s.block_residual, s.gear_residual));
    // the gears' balance from the recorded loads (the verifying evaluation's):
    // F_A - F_B within the step tolerance of the balance force
    const double fa = s.film.force_n + s.contact.force_n, fb = s.gaps[1].film_force_n + s.gaps[1].contact_force_n;
    EXPECT_LE(std::abs(fa - fb) / s.balance.force_n, o.step_tolerance);
    EXPECT_GT(s.hb_m, 0);
    EXPECT_GT(s.gaps[1].h_min_m, 0);
    // gap B is uniform (nominal gears: no shaping): h_B everywhere, h_B the
    // step's final state, h_min/max at its last evaluation (they differ by
    // the last accepted correction, < 1e-3 of the gap)
    EXPECT_EQ(s.gaps[1].h_min_m, s.gaps[1].h_max_m);
    EXPECT_NEAR(s.gaps[1].h_min_m, s.hb_m, 1e-3 * s.hb_m);
  }
  std::printf("last period: largest block residual %.2e, gears' %.2e (step tolerance %.0e)\n", worst_block, worst_gear,
              o.step_tolerance);
  // periodic in all four states and every step in equilibrium, from outside the solver
  egm_test::expect_periodic_equilibrium(d, case2_op(), o, r);
  EXPECT_EQ(r.snapshot_state.hb_m, r.last_period.back().hb_m);
  // gap B has losses of its own (the machine's are gap A's + gap B's: the
  // command line's test holds summary.json to this result)
  const Metrics& m = r.metrics;
  EXPECT_GT(m.gaps[1].drain_leakage_m3_per_s, 0);
  EXPECT_GT(m.gaps[1].shear_power_w, 0);
  EXPECT_NEAR(m.gaps[0].film_force_n + m.gaps[0].contact_force_n, m.gaps[1].film_force_n + m.gaps[1].contact_force_n,
              1e-2 * m.gaps[1].film_force_n);
}

// (2) The solid side responds to the balance: a uniform gap B carries, apart
// from squeeze, only the pressure its boundaries impose (no wedge) until the
// asperities touch, so the gears settle where gap B's contact takes up the
// difference between gap A's load and that hydrostatic force. A larger HP
// balance area presses the block, and through gap A the gears, harder towards
// the solid bearing: gap B closes and carries the larger load (both states
// periodic; without casing friction, which would take up part of the added
// force).
TEST(Asymmetric, LargerBalanceAreaClosesTheSolidSideGap) {
  Design d = load_design(kDesigns + "case2_asymmetric.toml");
  d.bushing.friction.reset();
  const ModelOptions o = fast();
  const Result r0 = evaluate(d, case2_op(), o);
  d.bushing.balance.hp_area_m2 *= 1.05;
  const Result r1 = evaluate(d, case2_op(), o);
  ASSERT_EQ(r0.status, EvalStatus::Converged) << r0.message;
  ASSERT_EQ(r1.status, EvalStatus::Converged) << r1.message;
  std::printf("h_B %.4f -> %.4f um, gap B contact %.1f -> %.1f N, film %.1f -> %.1f N\n", mean_hb(r0) * 1e6,
              mean_hb(r1) * 1e6, r0.metrics.gaps[1].contact_force_n, r1.metrics.gaps[1].contact_force_n,
              r0.metrics.gaps[1].film_force_n, r1.metrics.gaps[1].film_force_n);
  EXPECT_GT(r1.metrics.gaps[1].contact_force_n, r0.metrics.gaps[1].contact_force_n);
  // closed form: without friction the block's axial balance gives F_A =
  // balance - face loads (unchanged), the gears' F_B = F_A, so gap B's load
  // grows by exactly the added balance force 0.05 A_HP (p_out - p_case)
  const double dbal = 0.05 / 1.05 * d.bushing.balance.hp_area_m2 * (case2_op().outlet_pressure_pa - kAtmosphere_Pa);
  const double dfb = (r1.metrics.gaps[1].film_force_n + r1.metrics.gaps[1].contact_force_n) -
                     (r0.metrics.gaps[1].film_force_n + r0.metrics.gaps[1].contact_force_n);
  // measured 9.5e-6 (both states' equilibria hold to the step tolerance, 1e-4 of the balance force)
  EXPECT_NEAR(dfb / dbal, 1.0, 3e-5) << dfb << " N against " << dbal << " N";
  EXPECT_LT(mean_hb(r1), mean_hb(r0));
  EXPECT_GT(r1.metrics.gaps[1].film_force_n + r1.metrics.gaps[1].contact_force_n,
            r0.metrics.gaps[1].film_force_n + r0.metrics.gaps[1].contact_force_n);
}

// (4) Symmetric designs take the symmetric path: no gap B anywhere.
TEST(Asymmetric, SymmetricDesignHasNoGapB) {
  const Design d = load_design(kDesigns + "case1b.toml");
  OperatingCondition op;
  op.outlet_pressure_pa = kAtmosphere_Pa + 100e5;
  op.speed_rad_per_s = 1000 * kPi / 30;
  ModelOptions o = fast();
  o.max_periods = 2;
  const Result r = evaluate(d, op, o);
  ASSERT_NE(r.status, EvalStatus::Failed) << r.message;
  EXPECT_FALSE(r.metrics.asymmetric());
  EXPECT_EQ(r.metrics.gaps.size(), 1u);  // the interface only, counted d.interfaces times
  EXPECT_EQ(r.metrics.gaps[0].count, d.interfaces);
  for (const StepRecord& s : r.history) {
    EXPECT_EQ(s.hb_m, 0);
    EXPECT_EQ(s.gaps.size(), 1u);
  }
}

// (5) The fixed-gap what-if of gap B (FixedGapOptions::solid_bearing_gap)
// needs an asymmetric machine and a uniform gap; anything else is refused
// with a reason, and the result says which gap it is (its deformation is
// tehd_test's FixedGapBDeformsTheSolidBearing).
TEST(Asymmetric, FixedGapBChecksItsInputs) {
  const Design d = load_design(kDesigns + "case2_asymmetric.toml");
  FixedGapOptions o;
  o.film.cavitation = CavitationModel::MassConserving;
  o.solid_bearing_gap = true;
  BushingState s;
  s.h0_m = s.h1_m = s.h2_m = 1.5e-6;
  const FixedGapResult rb = evaluate_fixed_gap(d, case2_op(), s, 0.1, o);
  ASSERT_TRUE(rb.ok) << rb.message;
  EXPECT_TRUE(rb.asymmetric && rb.solid_bearing_gap);
  EXPECT_GT(rb.film_force_n, 0);

  BushingState tilted = s;
  tilted.h1_m = 2e-6;
  const FixedGapResult bad = evaluate_fixed_gap(d, case2_op(), tilted, 0.1, o);
  EXPECT_FALSE(bad.ok);
  EXPECT_NE(bad.message.find("uniform"), std::string::npos) << bad.message;
  const FixedGapResult sym = evaluate_fixed_gap(load_design(kDesigns + "case1b.toml"), case2_op(), s, 0.1, o);
  EXPECT_FALSE(sym.ok);
  EXPECT_NE(sym.message.find("of a symmetric machine"), std::string::npos) << sym.message;
}

// (6) `egmopt evaluate --fixed-gap-um h0,h1,h2,h_B` on an asymmetric machine
// writes both gaps (gap B in DIR/gap_b) and the gears' axial balance; on a
// symmetric machine a fourth value is an input error naming the flag.
TEST(Asymmetric, FixedGapCommandEvaluatesBothGaps) {
  const fs::path out = fs::temp_directory_path() / "egm_asymmetric_fixed_gap";
  fs::remove_all(out);
  const std::string base = std::string(EGM_BINARY_DIR) + "/egmopt evaluate ";
  const std::string op = " --op pressure_bar=62.1,speed_rpm=7800,inlet_bar=10.35 --isothermal --no-deformation ";
  const std::string txt = out.string() + ".txt";
  int rc = std::system((base + kDesigns + "case2_asymmetric.toml" + op + "--fixed-gap-um 1.2,2.3,1.8,1.5 --out " +
                        out.string() + " > " + txt + " 2>&1").c_str());
  ASSERT_EQ(WEXITSTATUS(rc), 0);
  for (const fs::path& f : {out / "summary.json", out / "gap_b" / "summary.json", out / "gap_b" / "p.png"})
    EXPECT_TRUE(fs::exists(f)) << f;
  std::ifstream in(out / "gap_b" / "summary.json");
  std::stringstream js;
  js << in.rdbuf();
  EXPECT_NE(js.str().find("\"gap\": \"B (solid bearing)\""), std::string::npos);
  EXPECT_EQ(js.str().find("\"machine\""), std::string::npos);  // the machine is A + B, printed
  std::ifstream t(txt);
  std::stringstream printed;
  printed << t.rdbuf();
  EXPECT_NE(printed.str().find("gears' axial balance"), std::string::npos) << printed.str();
  EXPECT_NE(printed.str().find("machine (gap A + gap B)"), std::string::npos) << printed.str();
  EXPECT_NE(printed.str().find("fixed uniform gap h_B = 1.5 um"), std::string::npos) << printed.str();

  rc = std::system((base + kDesigns + "case1b.toml" + op + "--fixed-gap-um 1.2,2.3,1.8,1.5 --out " + out.string() +
                    " > " + txt + " 2>&1").c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 2);
  std::ifstream t2(txt);
  std::stringstream err;
  err << t2.rdbuf();
  EXPECT_NE(err.str().find("--fixed-gap-um"), std::string::npos) << err.str();
  EXPECT_NE(err.str().find(" is symmetric"), std::string::npos) << err.str();
}
