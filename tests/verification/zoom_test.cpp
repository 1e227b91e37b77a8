// The mesh zones' local refinement of the leakage power (egm/zoom.hpp):
// the local form of the leakage power is the boundary sum exactly; a zone
// refined by 2 gives what the face grid refined by 2 everywhere gives; with
// the cut-off cell the leakage power no longer depends on the face grid.
// Case 1B at a fixed gap (0.79 / 4.16 / 2.47 um, its equilibrium at 100 bar
// 1000 rpm), rigid, isothermal, JFO, shaft angle 0: the driven gear has a
// tooth space on the line of centres reaching into both relief grooves.
#include <gtest/gtest.h>

#include <cmath>

#include "egm/design_io.hpp"
#include "egm/fixed_gap.hpp"
#include "egm/zoom.hpp"

using namespace egm;

namespace {
const std::string kDesigns = std::string(EGM_SOURCE_DIR) + "/designs/";

OperatingCondition op_100bar_1000rpm() {
  OperatingCondition op;
  op.outlet_pressure_pa = kAtmosphere_Pa + 100e5;
  op.speed_rad_per_s = 1000 * kPi / 30;
  return op;
}

BushingState equilibrium_gap() {
  BushingState s;
  s.h0_m = 0.79e-6;
  s.h1_m = 4.16e-6;
  s.h2_m = 2.47e-6;
  return s;
}

FixedGapResult run(const Design& d, int refine, const ZoomOptions& zo) {
  FixedGapOptions o;
  o.grid.refine = refine;
  o.film.cavitation = CavitationModel::MassConserving;
  o.zoom = zo;
  return evaluate_fixed_gap(d, op_100bar_1000rpm(), equilibrium_gap(), 0.0, o);
}
}  // namespace

TEST(ZoomOptions, RejectsOutOfRangeSettings) {
  std::string err;
  EXPECT_TRUE(ZoomOptions{}.IsValid(&err)) << err;
  ZoomOptions z;
  z.factor = 1;
  EXPECT_FALSE(z.IsValid(&err));
  EXPECT_NE(err.find("factor"), std::string::npos);
  z = ZoomOptions{};
  z.min_cell_m = 0;
  EXPECT_FALSE(z.IsValid(&err));
  EXPECT_NE(err.find("min_cell_m"), std::string::npos);
  z = ZoomOptions{};
  z.margin = 0;
  EXPECT_FALSE(z.IsValid(&err));
  z = ZoomOptions{};
  z.max_levels = 0;
  EXPECT_FALSE(z.IsValid(&err));
}

// The local terms (the discrete mass balance of every cell weighted by its
// p/rho) sum to the boundary sum -sum p_face Q_face: an identity of the
// scheme, exact to the solver's tolerance.
TEST(Zoom, LocalTermsSumToTheBoundarySum) {
  const Design d = load_design(kDesigns + "case1b.toml");
  ZoomOptions off;
  off.enabled = false;
  const FixedGapResult r = run(d, 0, off);
  ASSERT_TRUE(r.ok) << r.message;
  for (const GearGapResult& G : r.gears) {
    double scale = 0;  // sum of the patches' |p Q|: the boundary sum is a net 8-16x smaller
    for (double w : G.film.patch_pressure_flow_w) scale += std::abs(w);
    ASSERT_GT(scale, 0);
    EXPECT_NEAR(leakage_power_terms(G.problem, G.film, nullptr), G.face_grid_leakage_power_w, 1e-7 * scale);
    EXPECT_EQ(G.leakage_power_w, G.face_grid_leakage_power_w);  // zoom off: the face grid's
  }
}

// One level of refinement (factor 2) in the zones against the whole face
// grid refined once (4x cells): the driven gear's leakage power, 45 % off on
// the face grid alone, agrees (measured 1.1 %: the zones' edges take the face
// grid's pressures, and outside them it is the face grid's); so does the
// drive gear's (0.3 %).
TEST(Zoom, OneLevelMatchesTheRefinedFaceGrid) {
  const Design d = load_design(kDesigns + "case1b.toml");
  ZoomOptions one;
  one.max_levels = 1;
  one.min_cell_m = 1e-9;
  ZoomOptions off;
  off.enabled = false;
  const FixedGapResult z = run(d, 0, one);
  const FixedGapResult fine = run(d, 1, off);
  ASSERT_TRUE(z.ok) << z.message;
  ASSERT_TRUE(fine.ok) << fine.message;
  const double ref = fine.gears[1].leakage_power_w;
  ASSERT_TRUE(z.gears[1].zoom.ok) << z.gears[1].zoom.message;
  EXPECT_EQ(z.gears[1].zoom.levels, 1);
  EXPECT_GT(z.gears[1].zoom.zones.size(), 0u);
  EXPECT_GT(std::abs(z.gears[1].face_grid_leakage_power_w / ref - 1), 0.3);  // what the zones fix
  // of the refined grid's leakage power: measured 1.06e-2 (driven gear; the
  // face grid alone 0.446 off) and 3.1e-3 (drive gear)
  EXPECT_NEAR(z.gears[1].leakage_power_w / ref, 1.0, 2.5e-2);
  EXPECT_NEAR(z.gears[0].leakage_power_w / fine.gears[0].leakage_power_w, 1.0, 8e-3);
}

// With the default cut-off (cells down to 5 um) the default grid and the one
// refined once give the same leakage power (measured 0.53 %; the face grid
// alone: 19 %), and both reach the same smallest cells.
TEST(Zoom, LeakagePowerIndependentOfTheFaceGridAtTheCutOff) {
  const Design d = load_design(kDesigns + "case1b.toml");
  const FixedGapResult r0 = run(d, 0, ZoomOptions{});
  const FixedGapResult r1 = run(d, 1, ZoomOptions{});
  ASSERT_TRUE(r0.ok) << r0.message;
  ASSERT_TRUE(r1.ok) << r1.message;
  for (int g = 0; g < 2; ++g) {
    ASSERT_TRUE(r0.gears[g].zoom.ok) << r0.gears[g].zoom.message;
    ASSERT_TRUE(r1.gears[g].zoom.ok) << r1.gears[g].zoom.message;
  }
  EXPECT_EQ(r0.gears[1].zoom.levels, r1.gears[1].zoom.levels + 1);  // the same smallest cells
  double face0 = 0, face1 = 0;
  for (int g = 0; g < 2; ++g) {
    face0 += r0.gears[g].face_grid_leakage_power_w;
    face1 += r1.gears[g].face_grid_leakage_power_w;
  }
  EXPECT_GT(std::abs(face0 / face1 - 1), 0.1);  // the face grid alone is not converged
  // of the refined run's leakage power: measured 5.3e-3 (the face grid alone 0.19)
  constexpr double kRelTol = 1.5e-2;
  EXPECT_NEAR(r0.leakage_power_w / r1.leakage_power_w, 1.0, kRelTol);
}

// Without the relief grooves no two patches of different pressure come
// close: no zone, the leakage power is the face grid's.
TEST(Zoom, NoZoneWhereNoPatchesOfDifferentPressureMeet) {
  Design d = load_design(kDesigns + "case1b.toml");
  d.bushing.grooves.clear();
  const FixedGapResult r = run(d, 0, ZoomOptions{});
  ASSERT_TRUE(r.ok) << r.message;
  for (const GearGapResult& G : r.gears) {
    EXPECT_TRUE(G.zoom.ok) << G.zoom.message;
    EXPECT_TRUE(G.zoom.zones.empty());
    EXPECT_EQ(G.leakage_power_w, G.face_grid_leakage_power_w);
  }
}

// Swift-Stieber's clamped cells are Dirichlet cells of its last solve but
// film cells of the problem: the local terms would not sum to the boundary
// sum, so the zones are not refined and the face grid's value stays.
TEST(Zoom, RefusesSwiftStieberAndKeepsTheFaceGridValue) {
  const Design d = load_design(kDesigns + "case1b.toml");
  FixedGapOptions o;
  o.film.cavitation = CavitationModel::SwiftStieber;
  const FixedGapResult r = evaluate_fixed_gap(d, op_100bar_1000rpm(), equilibrium_gap(), 0.0, o);
  ASSERT_TRUE(r.ok) << r.message;
  for (const GearGapResult& G : r.gears) {
    EXPECT_FALSE(G.zoom.ok);
    EXPECT_NE(G.zoom.message.find("Swift-Stieber"), std::string::npos) << G.zoom.message;
    EXPECT_EQ(G.leakage_power_w, G.face_grid_leakage_power_w);
  }
}
