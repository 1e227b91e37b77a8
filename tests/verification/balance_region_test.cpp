// Balance areas drawn as seal regions on the bushing's back
// (egm/balance_region.hpp): the clipping that loads the FE back panels is
// exact against closed-form areas, the back panels carry exactly the
// region's area, and a pressure on a face region with the same pressure on
// the mirroring back region (a self-equilibrated pair) does not bend the plate.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "egm/balance_region.hpp"
#include "egm/design_io.hpp"
#include "egm/structure.hpp"
#include "test_support.hpp"

using namespace egm;

namespace {

Polygon rect_mm(double x0, double y0, double x1, double y1) {
  return Polygon{{{x0 * 1e-3, y0 * 1e-3}, {x1 * 1e-3, y0 * 1e-3}, {x1 * 1e-3, y1 * 1e-3}, {x0 * 1e-3, y1 * 1e-3}}};
}

StructureOptions coarse() {
  StructureOptions o;
  o.element_size_m = 1.5e-3;
  o.layers = 4;
  return o;
}

// A region on Case 1B's HP side, between the bores: 12 x 8 mm, centroid (15, -6) mm.
const Polygon kHpRect = rect_mm(9, -10, 21, -2);

}  // namespace

// Clipping by a box against closed forms: a box inside, a box across an
// L-shaped (non-convex) polygon, a box outside.
TEST(BalanceRegion, ClippingToABoxIsExact) {
  const Polygon L{{{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}};  // area 3, the notch at [1,2]x[1,2]
  const ClippedArea all = clipped_to_box(L, {-1, 3, -1, 3});
  EXPECT_NEAR(all.area_m2, 3.0, 1e-15);
  EXPECT_NEAR(all.moment_x_m3 / all.area_m2, L.centroid().x, 1e-15);
  const ClippedArea across = clipped_to_box(L, {0.5, 1.5, 0.5, 1.5});  // three quarters of it in L
  EXPECT_NEAR(across.area_m2, 0.75, 1e-15);
  EXPECT_NEAR(across.moment_x_m3, 0.25 * 0.75 + 0.25 * 1.25 + 0.25 * 0.75, 1e-15);  // three quarter squares
  EXPECT_EQ(clipped_to_box(L, {3, 4, 3, 4}).area_m2, 0.0);
}

// The back panels' loads of a region sum (load x panel area) to the region's
// area, and their first moments to its centroid, on Case 1B's bushing.
TEST(BalanceRegion, BackPanelsCarryTheRegionsAreaAtItsCentroid) {
  const Design d = load_design(egm_test::kSrc + "/designs/case1b.toml");
  const BushingInfluence b = bushing_influence(d, coarse());
  ASSERT_TRUE(b.summary.ok) << b.summary.message;
  const Eigen::VectorXd load = region_panel_load(b.back, kHpRect);
  double area = 0, mx = 0, my = 0;
  for (int k = 0; k < b.back.panels(); ++k) {
    area += load[k] * b.back.area_m2[k];
    mx += load[k] * b.back.area_m2[k] * b.back.centre_m[k].x;
    my += load[k] * b.back.area_m2[k] * b.back.centre_m[k].y;
  }
  std::printf("  region 96 mm^2: panels carry %.15g mm^2, centroid (%.4f, %.4f) mm\n", area * 1e6, mx / area * 1e3,
              my / area * 1e3);
  EXPECT_NEAR(area / kHpRect.area() - 1, 0.0, 1e-12);  // (round-off: the clipped pieces add up to the polygon)
  // The panel centres stand for their pieces: the centroid to a fraction of a panel.
  EXPECT_NEAR(mx / area, 15e-3, 0.1 * b.back.panel_size_m);
  EXPECT_NEAR(my / area, -6e-3, 0.1 * b.back.panel_size_m);
}

// The same uniform pressure on a face region and on the back region that
// mirrors it: the plate is squeezed, not bent. Compared with the face load
// alone (which bends the plate open), the largest face displacement falls to
// the through-thickness compression: measured 0.49 t/E per Pa, 0.13 of the
// face load's alone (coarse mesh, Case 1B); bounds at about 2x.
TEST(BalanceRegion, MirroredFaceAndBackLoadsDoNotBend) {
  const Design d = load_design(egm_test::kSrc + "/designs/case1b.toml");
  const BushingInfluence b = bushing_influence(d, coarse());
  ASSERT_TRUE(b.summary.ok) << b.summary.message;
  const Eigen::VectorXd face = region_panel_load(b.face, kHpRect), back = region_panel_load(b.back, kHpRect);
  const Eigen::VectorXd u_face = b.K_face * face, u_both = u_face + b.K_back * back;
  const double bend = u_face.cwiseAbs().maxCoeff(), left = u_both.cwiseAbs().maxCoeff();
  // a uniform compression of the 12 mm plate under 1 Pa: t / E'
  const double t = d.bushing.thickness_m, E = d.bushing.materials.front().material.youngs_modulus_pa;
  std::printf("  per Pa: face load alone %.3e m, with the mirrored back load %.3e m (ratio %.2e; t/E = %.2e m)\n", bend,
              left, left / bend, t / E);
  EXPECT_GT(bend, 0);
  EXPECT_LT(left, 0.25 * bend);
  EXPECT_LT(left, 1.0 * t / E);
}
