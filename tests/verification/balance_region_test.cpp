// Balance areas drawn as seal regions on the bushing's back
// (egm/balance_region.hpp): the clipping that loads the FE back panels is
// exact against closed-form areas, the back panels carry exactly the
// region's area, and a pressure on a face region with the same pressure on
// the mirroring back region (a self-equilibrated pair) does not bend the plate.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "../solver/src/structure/fe.hpp"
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

// The face's z-displacement of a direct FE solve under a back load, at every
// face node, against the influence matrices' (K_back x the panel loads,
// interpolated to the node): the largest and the rms difference over max |u|.
struct NodeError {
  double max = 0, rms = 0, umax = 0;
};
NodeError against_direct_solve(const Design& d, const Polygon& region, const Eigen::VectorXd& panel_load) {
  const BushingInfluence b = bushing_influence(d, coarse());
  const fe::PanelModel pm = fe::bushing_model(d, coarse());
  const fe::Assembly as = fe::assemble(pm.mesh, pm.materials, fe::ElementKind::IncompatibleModes, pm.dofs, pm.prescribed);
  fe::Cholesky ch;
  std::string err;
  EXPECT_TRUE(ch.factorize(as.K, &err)) << err;
  // the region's indicator, integrated on 32 x 32 parts of each cell (the
  // cut cells' error: a part in 1024 of a cell along the region's edge)
  Eigen::MatrixXd x = pm.restrict_to_free(
      fe::pressure_load(pm.mesh, true, [&](Vec2 p) { return region.contains(p) ? 1.0 : 0.0; }, 1, 32));
  EXPECT_TRUE(ch.solve(x));
  const Eigen::VectorXd u_panel = b.K_back * panel_load;
  NodeError e;
  int n = 0;
  for (int pn = 0; pn < pm.mesh.plane_nodes(); ++pn) {
    const int dz = pm.face_node_z_dof(pn);
    if (dz < 0) continue;
    const double ur = x(dz, 0), uk = b.face.interpolate(u_panel, pm.mesh.plane_xy[pn]);
    e.umax = std::max(e.umax, std::abs(ur));
    e.max = std::max(e.max, std::abs(uk - ur));
    e.rms += (uk - ur) * (uk - ur);
    ++n;
  }
  e.rms = std::sqrt(e.rms / n) / e.umax;
  e.max /= e.umax;
  return e;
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

// The influence matrices' deformation under a region's back load against a
// direct FE solve of the plate with the region's pressure integrated on the
// elements themselves (not through the panels). The disk of the same area
// about the same point, as a design without a drawn region is loaded, is
// another load: its difference from the region's solve is printed beside.
// Measured (coarse mesh): max 1.59 %, rms 0.44 % of max |u| (a disk of the
// same area and point: 1.97 %, 0.49 %); bounds at ~2x.
TEST(BalanceRegion, BackLoadMatchesADirectSolveOfThePlate) {
  const Design d = load_design(egm_test::kSrc + "/designs/case1b.toml");
  const BushingInfluence b = bushing_influence(d, coarse());
  ASSERT_TRUE(b.summary.ok) << b.summary.message;
  const NodeError region = against_direct_solve(d, kHpRect, region_panel_load(b.back, kHpRect));
  const NodeError disk = against_direct_solve(d, kHpRect, disk_panel_load(b.back, kHpRect.area(), kHpRect.centroid()));
  std::printf("  region's panels vs direct: max %.2f %%, rms %.2f %% of max |u| = %.3e m/Pa; a disk of its area: max %.2f %%, rms %.2f %%\n",
              100 * region.max, 100 * region.rms, region.umax, 100 * disk.max, 100 * disk.rms);
  EXPECT_LT(region.max, 0.03);
  EXPECT_LT(region.rms, 0.01);
}
