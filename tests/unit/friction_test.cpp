// Casing friction of a bearing block (issue 10): the Stribeck law of seed
// Eqs. 3.41-3.42 (egm/friction.hpp), its design-file table and its effect on
// the march (egm/evaluate.hpp).
#include <gtest/gtest.h>

#include "test_support.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "egm/design_io.hpp"
#include "egm/evaluate.hpp"
#include "egm/friction.hpp"

using namespace egm;
namespace fs = std::filesystem;

namespace {

const std::string kDesigns = std::string(EGM_SOURCE_DIR) + "/designs/";

// designs/case2.toml with one textual replacement, in a scratch file.
std::string variant(const std::string& name, const std::string& from, const std::string& to) {
  return egm_test::design_variant("case2", "egm_friction_test", name, from, to);
}
using egm_test::line_of;
std::string error_of(const std::string& path) { return egm_test::design_error(path); }

StribeckFriction law(double fc, double vbrk, double f) {
  StribeckFriction s;
  s.coulomb_force_n = fc;
  s.breakaway_velocity_m_per_s = vbrk;
  s.viscous_n_s_per_m = f;
  return s;
}





OperatingCondition op_at(double p_bar, double rpm) {
  OperatingCondition op;
  op.outlet_pressure_pa = kAtmosphere_Pa + p_bar * 1e5;
  op.speed_rad_per_s = rpm * kPi / 30;
  return op;
}

ModelOptions fast() {
  ModelOptions o;
  o.film.cavitation = CavitationModel::None;
  o.thermal = false;
  return o;
}

// Case 1B (a machine whose march converges cheaply) as a bearing block with
// casing friction coefficient mu (0: no [bushing.friction]).
Design case1b_block(double mu) {
  Design d = load_design(kDesigns + "case1b.toml");
  d.bushing.type = BushingType::BearingBlock;
  if (mu > 0) {
    FrictionSpec f;
    f.coefficient = mu;
    f.breakaway_velocity_m_per_s = 1.6e-3;  // the seed's 0.32 v_ref
    f.radial_area_m2 = 800e-6;
    d.bushing.friction = f;
  }
  return d;
}

double max_abs_rate0(const Result& r) {
  double m = 0;
  for (const StepRecord& s : r.last_period) m = std::max(m, std::abs(s.dh_m_per_s[0]));
  return m;
}

}  // namespace

// ---- the law (seed Eq. 3.41) ----------------------------------------------

TEST(StribeckLaw, ZeroAtRestAndOdd) {
  const StribeckFriction s = law(300, 1.6e-3, 50);
  EXPECT_EQ(s.force_n(0.0), 0.0);
  for (double v : {1e-6, 1.6e-4, 1e-3, 1.6e-3, 5e-3, 0.1}) EXPECT_EQ(s.force_n(-v), -s.force_n(v)) << v;
  EXPECT_GT(s.force_n(1e-4), 0) << "resists the motion: same sign as v";
}

// Table 3.2: F_brk = 2.5 F_C, v_St = sqrt(2) v_brk, v_Coul = v_brk / 10.
TEST(StribeckLaw, DerivedParameters) {
  const StribeckFriction s = law(400, 2e-3, 0);
  EXPECT_DOUBLE_EQ(s.breakaway_force_n(), 1000.0);
  EXPECT_DOUBLE_EQ(s.stribeck_velocity_m_per_s(), 2e-3 * std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(s.coulomb_velocity_m_per_s(), 2e-4);
}

// The breakaway peak. Analytically the Stribeck term x exp(-x^2) (x = v/v_St)
// peaks at x = 1/sqrt 2, i.e. v = v_brk, where it is F_brk - F_C; there the
// Coulomb term is F_C tanh(10) = F_C (1 - 4e-9), so F(v_brk) = F_brk to 1e-8.
// The true maximum of the whole formula, found on a fine grid, sits there too
// (the tanh term has no slope left at v_brk: F_C sech^2(10)/v_Coul).
TEST(StribeckLaw, BreakawayPeakAtBreakawayVelocity) {
  const double fc = 300, vb = 1.6e-3;
  const StribeckFriction s = law(fc, vb, 0);
  EXPECT_NEAR(s.force_n(vb) / s.breakaway_force_n(), 1.0, 1e-8);
  double best_v = 0, best_f = -1;
  const int n = 200000;
  for (int k = 1; k <= n; ++k) {
    const double v = 10 * vb * k / n;  // grid step 5e-5 v_brk
    if (s.force_n(v) > best_f) { best_f = s.force_n(v); best_v = v; }
  }
  constexpr double kLocTol = 2e-3;  // of v_brk: the peak is flat, F'' ~ F_brk / v_brk^2
  EXPECT_NEAR(best_v / vb, 1.0, kLocTol);
  EXPECT_NEAR(best_f / s.breakaway_force_n(), 1.0, 1e-8);
  // and the maximum is where the analytic derivative vanishes
  EXPECT_NEAR(s.derivative_n_s_per_m(vb) * vb / fc, 0.0, 1e-6);
}

// Coulomb plateau: with f = 0, F -> F_C for v >> v_brk (the Stribeck term
// decays as exp(-(v/v_St)^2), the tanh saturates).
TEST(StribeckLaw, CoulombPlateau) {
  const double fc = 250;
  const StribeckFriction s = law(fc, 1.6e-3, 0);
  EXPECT_NEAR(s.force_n(10 * 1.6e-3) / fc, 1.0, 1e-12);   // exp(-50) x 23 ~ 4e-21
  EXPECT_NEAR(s.force_n(100 * 1.6e-3) / fc, 1.0, 1e-15);
  EXPECT_NEAR(s.force_n(-10 * 1.6e-3) / fc, -1.0, 1e-12);
  // between v_Coul and v_brk it is above the plateau (the hump), below v_Coul below it
  EXPECT_GT(s.force_n(0.5 * 1.6e-3), fc);
  EXPECT_LT(s.force_n(0.02 * 1.6e-3), fc);
}

// Viscous branch: for v >> v_brk the slope is f.
TEST(StribeckLaw, ViscousSlopeAtLargeVelocity) {
  const double f = 2.0e4;
  const StribeckFriction s = law(250, 1.6e-3, f);
  const double v1 = 0.02, v2 = 0.03;
  EXPECT_NEAR((s.force_n(v2) - s.force_n(v1)) / (v2 - v1) / f, 1.0, 1e-10);
  EXPECT_NEAR(s.derivative_n_s_per_m(0.05) / f, 1.0, 1e-10);
}

// dF/dv against central differences, across every regime and both signs.
TEST(StribeckLaw, DerivativeMatchesFiniteDifferences) {
  const StribeckFriction s = law(300, 1.6e-3, 120);
  // the analytic slope at rest
  const double f0 = std::sqrt(2 * std::exp(1.0)) * 1.5 * 300 / s.stribeck_velocity_m_per_s() +
                    300 / s.coulomb_velocity_m_per_s() + 120;
  EXPECT_NEAR(s.derivative_n_s_per_m(0) / f0, 1.0, 1e-12);
  for (double v : {0.0, 1e-5, 1.6e-4, 5e-4, 1.6e-3, 2.3e-3, 8e-3, 3e-2, -2e-4, -1.6e-3}) {
    const double dv = 1e-9;  // << v_Coul = 1.6e-4
    const double fd = (s.force_n(v + dv) - s.force_n(v - dv)) / (2 * dv);
    constexpr double kRelTol = 1e-6;  // of the larger of |F'| and F'(0)/1000 (FD rounding ~ eps F / dv)
    EXPECT_NEAR(s.derivative_n_s_per_m(v), fd, kRelTol * std::max(std::abs(fd), 1e-3 * f0)) << "v = " << v;
  }
}

// Eq. 3.42 from a design's table at an operating condition.
TEST(StribeckLaw, CoulombForceFromDesign) {
  FrictionSpec f;
  f.coefficient = 0.025;
  f.breakaway_velocity_m_per_s = 1.6e-3;
  f.radial_area_m2 = 3e-3;
  f.journal_load_drive_n_per_pa = 80e-5;   // 80 N/bar
  f.journal_load_driven_n_per_pa = 70e-5;
  OperatingCondition op;
  op.outlet_pressure_pa = 80e5;
  op.inlet_pressure_pa = 5e5;
  const StribeckFriction s = friction_law(f, op);
  const double dp = 75e5;
  EXPECT_NEAR(s.coulomb_force_n, 0.025 * (dp * 3e-3 + 75 * 80 + 75 * 70), 1e-9);
  EXPECT_EQ(s.breakaway_velocity_m_per_s, 1.6e-3);
}

// ---- the design file ------------------------------------------------------

TEST(FrictionDesign, Case2HasTheSeedsParameters) {
  const Design d = load_design(kDesigns + "case2.toml");
  ASSERT_TRUE(d.bushing.friction.has_value());
  EXPECT_EQ(d.bushing.friction->coefficient, 0.025);
  EXPECT_NEAR(d.bushing.friction->breakaway_velocity_m_per_s, 0.32 * 5e-3, 1e-15);
  // Area_LP default: thickness x outline extent along x
  double xmin = 1e9, xmax = -1e9;
  for (Vec2 v : d.bushing.outline_m.pts) { xmin = std::min(xmin, v.x); xmax = std::max(xmax, v.x); }
  EXPECT_NEAR(d.bushing.friction->radial_area_m2, d.bushing.thickness_m * (xmax - xmin), 1e-12);
  EXPECT_NEAR(d.bushing.friction->radial_area_m2, 30e-3 * 108.5e-3, 1e-6);
  EXPECT_NEAR(d.bushing.friction->journal_load_drive_n_per_pa, 82e-5, 1e-15);
  // the pressure-plate machines have none
  EXPECT_FALSE(load_design(kDesigns + "case1b.toml").bushing.friction.has_value());
}

TEST(FrictionDesign, OnlyForBearingBlocks) {
  const auto p = variant("plate", "type = \"bearing_block\"", "type = \"pressure_plate\"");
  const std::string e = error_of(p);
  EXPECT_NE(e.find(p + ":"), std::string::npos) << e;
  EXPECT_NE(e.find("bushing.friction"), std::string::npos) << e;
  EXPECT_NE(e.find("only valid for type = \"bearing_block\""), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << "one line";
}

TEST(FrictionDesign, BadValuesNameFileLineKey) {
  {
    const auto p = variant("negmu", "coefficient = 0.025", "coefficient = -0.1");
    const std::string e = error_of(p);
    EXPECT_NE(e.find(p + ":" + std::to_string(line_of(p, "coefficient = -0.1")) + ": bushing.friction.coefficient"),
              std::string::npos) << e;
    EXPECT_NE(e.find("expected a number in [0, 1]"), std::string::npos) << e;
  }
  {
    const auto p = variant("zerov", "breakaway_velocity_mm_per_s = 1.6", "breakaway_velocity_mm_per_s = 0");
    const std::string e = error_of(p);
    EXPECT_NE(e.find(p + ":" + std::to_string(line_of(p, "breakaway_velocity_mm_per_s = 0")) +
                     ": bushing.friction.breakaway_velocity_mm_per_s"), std::string::npos) << e;
  }
  {
    const auto p = variant("missingmu", "coefficient = 0.025", "");
    const std::string e = error_of(p);
    EXPECT_NE(e.find("bushing.friction.coefficient: missing required key"), std::string::npos) << e;
  }
  {
    const auto p = variant("unknownkey", "viscous_n_s_per_m = 0.0", "viscous_n_s_per_m = 0.0\nstatic_coefficient = 0.1");
    const std::string e = error_of(p);
    EXPECT_NE(e.find(p + ":" + std::to_string(line_of(p, "static_coefficient")) + ": bushing.friction.static_coefficient: unknown key"),
              std::string::npos) << e;
  }
  {
    const auto p = variant("negload", "journal_load_drive_n_per_bar = 82.0", "journal_load_drive_n_per_bar = -1.0");
    const std::string e = error_of(p);
    EXPECT_NE(e.find("bushing.friction.journal_load_drive_n_per_bar"), std::string::npos) << e;
  }
}

// ---- in the march ---------------------------------------------------------

// A bearing block without [bushing.friction] marches exactly like the same
// machine as a pressure plate: the type alone changes nothing (bit-identical).
TEST(FrictionMarch, NoFrictionTableChangesNothing) {
  const Design plate = load_design(kDesigns + "case1b.toml");
  const Design block = case1b_block(0.0);
  const Result a = evaluate(plate, op_at(100, 1000), fast());
  const Result b = evaluate(block, op_at(100, 1000), fast());
  ASSERT_EQ(a.status, EvalStatus::Converged) << a.message;
  ASSERT_EQ(a.history.size(), b.history.size());
  for (std::size_t k = 0; k < a.history.size(); ++k)
    for (int i = 0; i < 3; ++i) EXPECT_EQ(a.history[k].h_m[i], b.history[k].h_m[i]);
  EXPECT_EQ(a.metrics.gaps[0].total_power_w, b.metrics.gaps[0].total_power_w);
  for (const StepRecord& s : b.history) EXPECT_EQ(s.friction.force_n, 0.0);
}

// With casing friction the Newton march still reaches the periodic state,
// every step in equilibrium (friction included in the residual), without
// step-to-step chatter: the rate at T0 changes sign no more often over the
// period than without friction (the stiff law's slope is in the step's
// Jacobian; an explicit treatment would flip it every step).
TEST(FrictionMarch, ConvergesToPeriodicStateWithoutChatter) {
  // Sign changes of dh0/dt over the period, of the rates beyond 5 % of the
  // period's largest: where the rate only grazes zero (Case 1B: +-0.003 to
  // 0.01 um/s against a peak of 0.35 um/s, with and without friction) its
  // sign is noise, and counting it made the test depend on the last digits of
  // the film force; chatter flips the rate at full amplitude.
  auto sign_changes = [](const Result& r) {
    double peak = 0;
    for (const StepRecord& s : r.last_period) peak = std::max(peak, std::abs(s.dh_m_per_s[0]));
    int n = 0;
    double last = 0;
    for (const StepRecord& s : r.last_period) {
      const double v = s.dh_m_per_s[0];
      if (std::abs(v) <= 0.05 * peak) continue;
      if (last * v < 0) ++n;
      last = v;
    }
    return n;
  };
  const Result free = evaluate(case1b_block(0.0), op_at(100, 1000), fast());
  ASSERT_EQ(free.status, EvalStatus::Converged) << free.message;
  for (double mu : {0.025, 0.5}) {
    const Result r = evaluate(case1b_block(mu), op_at(100, 1000), fast());
    ASSERT_EQ(r.status, EvalStatus::Converged) << "mu " << mu << ": " << r.message;
    EXPECT_LE(r.periodic_error, fast().periodic_tolerance);
    double fmax = 0;
    for (const StepRecord& s : r.last_period) {
      EXPECT_LT(s.residual, 1e-2) << "mu " << mu;
      EXPECT_LE(s.iterations, 3) << "mu " << mu << ": the step's Newton converges quickly";
      fmax = std::max(fmax, std::abs(s.friction.force_n));
    }
    EXPECT_GT(fmax, 0) << "friction acts";
    EXPECT_LE(sign_changes(r), sign_changes(free)) << "mu " << mu;
    // the law is odd and smooth: over a periodic motion it mostly damps, so
    // the mean gap stays that of the frictionless machine (to 1 %)
    EXPECT_NEAR(r.metrics.gaps[0].h_avg_m / free.metrics.gaps[0].h_avg_m, 1.0, 1e-2) << "mu " << mu;
  }
}

// Large casing friction holds the block back: its micro-motion over the
// period is smaller than without friction, both |dh0/dt| and the axial
// velocity of the face centroid, which the friction resists.
TEST(FrictionMarch, LargeFrictionMovesLess) {
  const Design d0 = case1b_block(0.0);
  const Result a = evaluate(d0, op_at(100, 1000), fast());
  const Result b = evaluate(case1b_block(0.5), op_at(100, 1000), fast());
  ASSERT_EQ(a.status, EvalStatus::Converged) << a.message;
  ASSERT_EQ(b.status, EvalStatus::Converged) << b.message;
  EXPECT_LT(max_abs_rate0(b), 0.95 * max_abs_rate0(a));
  // centroid velocity: plane weights of egm/gap (Eq. 2.14) at the outline's centroid
  const GearPair pair(d0.gears);
  const Vec2 c = d0.bushing.outline_m.centroid();
  const double ax = c.x / (2 * (pair.centre_distance() + pair.gear().tip_radius())), ay = c.y / (2 * pair.gear().tip_radius());
  const double N[3] = {0.5 - ax - ay, 0.5 - ax + ay, 2 * ax};
  auto vmax = [&](const Result& r) {
    double m = 0;
    for (const StepRecord& s : r.last_period)
      m = std::max(m, std::abs(N[0] * s.dh_m_per_s[0] + N[1] * s.dh_m_per_s[1] + N[2] * s.dh_m_per_s[2]));
    return m;
  };
  EXPECT_LT(vmax(b), 0.8 * vmax(a));
}

// The plain march (the block's motion in time, no settling, no Newton jump)
// from a gap 3 um away from equilibrium: with large friction the face
// centroid creeps towards the equilibrium more slowly than without, and
// monotonically (no overshoot, no oscillation of the period-end states).
TEST(FrictionMarch, PlainMarchCreepsMonotonicallyAndSlower) {
  ModelOptions o = fast();
  BushingState st;
  st.h0_m = st.h1_m = st.h2_m = 3e-6;
  o.initial_state = st;
  o.quasi_static_start = false;
  o.periodic_solver = ModelOptions::PeriodicSolver::PlainMarch;
  o.max_periods = 10;
  const Design d0 = case1b_block(0.0);
  const GearPair pair(d0.gears);
  const Vec2 c = d0.bushing.outline_m.centroid();
  const double ax = c.x / (2 * (pair.centre_distance() + pair.gear().tip_radius())), ay = c.y / (2 * pair.gear().tip_radius());
  const double N[3] = {0.5 - ax - ay, 0.5 - ax + ay, 2 * ax};
  auto centroid_path = [&](const Result& r) {
    std::vector<double> h;
    for (std::size_t k = o.steps_per_period - 1; k < r.history.size(); k += o.steps_per_period)
      h.push_back(N[0] * r.history[k].h_m[0] + N[1] * r.history[k].h_m[1] + N[2] * r.history[k].h_m[2]);
    return h;
  };
  const Result a = evaluate(d0, op_at(100, 1000), o);
  const Result b = evaluate(case1b_block(0.5), op_at(100, 1000), o);
  ASSERT_NE(a.status, EvalStatus::Failed) << a.message;
  ASSERT_NE(b.status, EvalStatus::Failed) << b.message;
  EXPECT_EQ(a.start_state.h0_m, 3e-6) << "no settling: the march starts at the initial state";
  const std::vector<double> pa = centroid_path(a), pb = centroid_path(b);
  ASSERT_EQ(pa.size(), 10u);
  ASSERT_EQ(pb.size(), 10u);
  for (std::size_t k = 1; k < pb.size(); ++k) {
    EXPECT_LT(pb[k], pb[k - 1]) << "period " << k << ": closes monotonically";
    EXPECT_LT(pa[k], pa[k - 1]) << "period " << k;
  }
  EXPECT_LT(3e-6 - pb.back(), 0.8 * (3e-6 - pa.back())) << "friction slows the settling";
}
