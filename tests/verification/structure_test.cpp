// Structure (docs/model.md §9): the 3D finite-element model behind the
// influence matrices, verified against closed-form elasticity, and the
// influence matrices themselves (reciprocity, supports, materials, panels,
// cache). Meshes are coarse here; the default-resolution Case 1B build is in
// bench/structure_bench.cpp.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <functional>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "../solver/src/structure/fe.hpp"
#include "egm/design_io.hpp"
#include "egm/gear.hpp"
#include "egm/structure.hpp"

using namespace egm;
using namespace egm::fe;

namespace {

const std::string kDesigns = std::string(EGM_SOURCE_DIR) + "/designs/";
Design load(const char* c) { return load_design(kDesigns + c + ".toml"); }
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Solve K u = f (+ lift) on a mesh with the given prescribed DOFs; returns the
// full DOF vector (prescribed values included).
Eigen::VectorXd solve_full(const ExtrudedMesh& m, const std::vector<IsoMaterial>& mats, const std::vector<double>& pre,
                           const Eigen::VectorXd& f, ElementKind kind = ElementKind::IncompatibleModes) {
  const DofMap dm = make_dof_map(pre);
  const Assembly as = assemble(m, mats, kind, dm, pre);
  Cholesky ch;
  std::string err;
  EXPECT_TRUE(ch.factorize(as.K, &err)) << err;
  Eigen::MatrixXd b = as.lift;
  for (std::size_t d = 0; d < pre.size(); ++d)
    if (dm.free_index[d] >= 0) b(dm.free_index[d], 0) += f[static_cast<Eigen::Index>(d)];
  EXPECT_TRUE(ch.solve(b));
  Eigen::VectorXd u(static_cast<Eigen::Index>(pre.size()));
  for (std::size_t d = 0; d < pre.size(); ++d) u[static_cast<Eigen::Index>(d)] = dm.free_index[d] >= 0 ? b(dm.free_index[d], 0) : pre[d];
  return u;
}

// ------------------------------------------------------------ circular plates
// Quarter of a circular plate, radius a, thickness t, symmetry on x = 0 and
// y = 0, uniform pressure p on the face z = 0; returns the deflection of the
// mid-plane centre.
struct PlateResult { double w; int dofs; };
PlateResult quarter_plate(double a, double t, int cells_per_radius, int layers, bool clamped, ElementKind kind,
                          double E, double nu, double p, std::vector<IsoMaterial> mats = {},
                          std::vector<int> layer_mat = {}) {
  if (mats.empty()) mats = {{E, nu}};
  if (layer_mat.empty()) layer_mat.assign(layers, 0);
  Footprint fp;
  Polygon q;
  q.pts.push_back({0, 0});
  const int n_arc = 360;
  for (int i = 0; i <= n_arc; ++i) q.pts.push_back({a * std::cos(0.5 * kPi * i / n_arc), a * std::sin(0.5 * kPi * i / n_arc)});
  fp.outer.push_back(q);
  const double h = a / cells_per_radius;
  const ExtrudedMesh m = build_extruded_mesh(fp, aligned_lines(0, a, h, h), aligned_lines(0, a, h, h),
                                             graded_layers(t, layers, 1.0), layer_mat);
  std::vector<double> pre(3 * static_cast<std::size_t>(m.nodes()), kNaN);
  const int mid = layers / 2;
  int centre = -1;
  for (int pn = 0; pn < m.plane_nodes(); ++pn) {
    const Vec2 x = m.plane_xy[pn];
    if (x.norm() < 1e-12 * a) centre = pn;
    const bool rim = m.plane_on_boundary[pn] && std::abs(x.norm() - a) < 1e-4 * a;
    for (int k = 0; k <= layers; ++k) {
      const int id = m.node(pn, k);
      if (std::abs(x.x) < 1e-12 * a) pre[3 * id + 0] = 0;  // symmetry
      if (std::abs(x.y) < 1e-12 * a) pre[3 * id + 1] = 0;
      if (rim && clamped) pre[3 * id] = pre[3 * id + 1] = pre[3 * id + 2] = 0;
      if (rim && !clamped && k == mid) pre[3 * id + 2] = 0;  // supported along the mid-plane rim
    }
  }
  EXPECT_GE(centre, 0);
  const Eigen::VectorXd f = pressure_load(m, false, [&](Vec2) { return p; }, 2);
  const Eigen::VectorXd u = solve_full(m, mats, pre, f, kind);
  return {u[3 * m.node(centre, mid) + 2], make_dof_map(pre).free};
}

struct PlateCase {
  double E = 70e9, nu = 0.3, p = 1e5, a = 0.05, t = 0.005;  // t / a = 0.1
  double D() const { return E * t * t * t / (12 * (1 - nu * nu)); }
  // Kirchhoff (Timoshenko & Woinowsky-Krieger, Eqs. 62 and 68).
  double kirchhoff(bool clamped) const {
    return clamped ? p * std::pow(a, 4) / (64 * D()) : p * std::pow(a, 4) * (5 + nu) / (64 * D() * (1 + nu));
  }
  // Transverse-shear (Mindlin, kappa = 5/6) addition at the centre, the same
  // for both supports under uniform load: w_M - w_K = (M(0) - M(a)) / (kappa G t)
  // with the moment sum M = -D lap w_K, M(0) - M(a) = p a^2 / 4 (Wang, Reddy &
  // Lee, "Shear Deformable Beams and Plates", 2000, ch. 5).
  double shear_addition() const {
    const double G = E / (2 * (1 + nu));
    return p * a * a / (4 * (5.0 / 6.0) * G * t);
  }
};

// Clamped plate (all rim nodes fixed through the thickness), t/a = 0.1.
// Kirchhoff: w = p a^4 / (64 D). A 3D solid adds transverse shear: Mindlin's
// addition is 16/(5(1-nu)) (t/a)^2 = +4.6 % here; 3D elasticity (Timoshenko
// & Woinowsky-Krieger §16) puts the correction near 4/(1-nu) (t/a)^2 = +5.7 %
// for an edge clamped on its middle surface, while our fully fixed rim is a
// little stiffer. Tolerance 2 % of the Mindlin value covers that spread plus
// the discretization at 32 cells per radius; convergence must be observed.
TEST(StructureVerification, ClampedCircularPlate) {
  const PlateCase c;
  const double w_ref = c.kirchhoff(true) + c.shear_addition();
  double w[3];
  const int n[3] = {8, 16, 32};
  for (int i = 0; i < 3; ++i) w[i] = quarter_plate(c.a, c.t, n[i], 4, true, ElementKind::IncompatibleModes, c.E, c.nu, c.p).w;
  for (int i = 0; i < 3; ++i)
    std::printf("  clamped plate, %2d cells/radius: w / w_Kirchhoff = %.4f, w / w_Mindlin = %.4f\n", n[i],
                w[i] / c.kirchhoff(true), w[i] / w_ref);
  const double order = std::log2(std::abs(w[1] - w[0]) / std::abs(w[2] - w[1]));
  std::printf("  clamped plate: observed order %.2f\n", order);
  constexpr double kRelTol = 0.02;  // of the Mindlin-corrected deflection
  EXPECT_NEAR(w[2] / w_ref, 1.0, kRelTol);
  EXPECT_GT(order, 1.0);            // converging (about 2 for this element)
  EXPECT_GT(w[2], c.kirchhoff(true));  // a 3D solid is softer than Kirchhoff's plate
}

// Simply supported plate (rim held in z along the mid-plane only),
// t/a = 0.1: Kirchhoff w = p a^4 (5 + nu) / (64 D (1 + nu)); the Mindlin
// addition is +1.1 % here. Tolerance 1 % of the corrected value.
TEST(StructureVerification, SimplySupportedCircularPlate) {
  const PlateCase c;
  const double w_ref = c.kirchhoff(false) + c.shear_addition();
  double w[3];
  const int n[3] = {8, 16, 32};
  for (int i = 0; i < 3; ++i) w[i] = quarter_plate(c.a, c.t, n[i], 4, false, ElementKind::IncompatibleModes, c.E, c.nu, c.p).w;
  for (int i = 0; i < 3; ++i)
    std::printf("  simply supported plate, %2d cells/radius: w / w_Kirchhoff = %.4f, w / w_Mindlin = %.4f\n", n[i],
                w[i] / c.kirchhoff(false), w[i] / w_ref);
  const double order = std::log2(std::abs(w[1] - w[0]) / std::abs(w[2] - w[1]));
  std::printf("  simply supported plate: observed order %.2f\n", order);
  constexpr double kRelTol = 0.01;  // of the Mindlin-corrected deflection
  EXPECT_NEAR(w[2] / w_ref, 1.0, kRelTol);
  EXPECT_GT(order, 1.0);
}

// Why the element has incompatible modes: the plain trilinear hexahedron
// locks in bending (shear locking) and is far too stiff on the same mesh.
TEST(StructureVerification, TrilinearHexahedronLocksIncompatibleModesDoNot) {
  PlateCase c;
  c.t = 0.0025;  // t / a = 0.05, two layers
  const double w_ref = c.kirchhoff(true) + c.shear_addition();
  const double w_h8 = quarter_plate(c.a, c.t, 16, 2, true, ElementKind::Trilinear, c.E, c.nu, c.p).w;
  const double w_h8i = quarter_plate(c.a, c.t, 16, 2, true, ElementKind::IncompatibleModes, c.E, c.nu, c.p).w;
  std::printf("  t/a = 0.05, 16 cells/radius, 2 layers: trilinear w/w_ref = %.3f, incompatible modes %.3f\n",
              w_h8 / w_ref, w_h8i / w_ref);
  EXPECT_LT(w_h8 / w_ref, 0.75);
  EXPECT_NEAR(w_h8i / w_ref, 1.0, 0.06);
}

// Two bonded layers (the multi-material path in bending): t/2 of E1 under
// t/2 of E2 = 3 E1, equal nu, simply supported, t/a = 0.05. With equal nu the
// laminate bends about its neutral surface z_n = sum E_k int z / sum E_k int 1
// with D = sum E_k / (1 - nu^2) int (z - z_n)^2 dz (classical lamination
// theory, e.g. Reddy, "Mechanics of Laminated Composite Plates", ch. 3), and
// Kirchhoff's w = p a^4 (5 + nu) / (64 D (1 + nu)) applies. Transverse
// shear adds ~0.3 % here; tolerance 1.5 %.
TEST(StructureVerification, BilayerPlateBending) {
  const double a = 0.05, t = 0.0025, nu = 0.3, p = 1e5, E1 = 70e9, E2 = 210e9;
  const double z[3] = {0, t / 2, t}, E[2] = {E1, E2};
  double num = 0, den = 0;
  for (int k = 0; k < 2; ++k) { num += E[k] * (z[k + 1] * z[k + 1] - z[k] * z[k]) / 2; den += E[k] * (z[k + 1] - z[k]); }
  const double zn = num / den;
  double D = 0;
  for (int k = 0; k < 2; ++k) D += E[k] / (1 - nu * nu) * (std::pow(z[k + 1] - zn, 3) - std::pow(z[k] - zn, 3)) / 3;
  const double w_k = p * std::pow(a, 4) * (5 + nu) / (64 * D * (1 + nu));
  const double w = quarter_plate(a, t, 32, 4, false, ElementKind::IncompatibleModes, E1, nu, p, {{E1, nu}, {E2, nu}},
                                 {0, 0, 1, 1}).w;
  std::printf("  bilayer plate (E2 = 3 E1), 32 cells/radius: w / w_laminate = %.4f\n", w / w_k);
  constexpr double kRelTol = 0.015;  // of the lamination-theory deflection
  EXPECT_NEAR(w / w_k, 1.0, kRelTol);
  // and it is not the single-material answer of either layer
  const double D1 = E1 * t * t * t / (12 * (1 - nu * nu));
  EXPECT_GT(std::abs(D / D1 - 1), 0.5);
}

// ---------------------------------------------------------------- thermal
// Consistent thermal loads of a box plate [0, a] x [0, a] x [0, t] (its own
// layer thicknesses zs and materials), temperature rise dT(z) at every node.
struct ThermalPlate {
  ExtrudedMesh m;
  std::vector<IsoMaterial> mats;
  Eigen::VectorXd f;  // all DOFs
};
ThermalPlate thermal_plate(double a, int cells, std::vector<double> zs, std::vector<int> layer_mat,
                           std::vector<IsoMaterial> mats, const std::function<double(double)>& dT) {
  Footprint fp;
  Polygon q;
  q.pts = {{0, 0}, {a, 0}, {a, a}, {0, a}};
  fp.outer.push_back(q);
  const double h = a / cells;
  ThermalPlate p{build_extruded_mesh(fp, aligned_lines(0, a, h, h), aligned_lines(0, a, h, h), zs, layer_mat, false),
                 mats, {}};
  p.f = Eigen::VectorXd::Zero(3 * p.m.nodes());
  for (int c = 0; c < p.m.cells(); ++c)
    for (int k = 0; k < p.m.layers(); ++k) {
      const auto nodes = p.m.element_nodes(c, k);
      std::array<Eigen::Vector3d, 8> x;
      std::array<double, 8> t;
      for (int i = 0; i < 8; ++i) { x[i] = p.m.position(nodes[i]); t[i] = dT(x[i](2)); }
      const auto fe = hex_thermal_load(x, mats[layer_mat[k]], t, ElementKind::IncompatibleModes);
      for (int i = 0; i < 8; ++i)
        for (int q3 = 0; q3 < 3; ++q3) p.f[3 * nodes[i] + q3] += fe(3 * i + q3);
    }
  return p;
}
// Rigid motion removed by 6 prescribed DOFs at three face corners with the values of `exact`.
std::vector<double> corner_supports(const ExtrudedMesh& m, double a,
                                    const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& exact) {
  std::vector<double> pre(3 * static_cast<std::size_t>(m.nodes()), kNaN);
  for (int pn = 0; pn < m.plane_nodes(); ++pn) {
    const Vec2 x = m.plane_xy[pn];
    const int id = m.node(pn, 0);
    const Eigen::Vector3d u = exact(m.position(id));
    const bool o = x.norm() < 1e-9 * a, ax = std::abs(x.x - a) < 1e-9 * a && std::abs(x.y) < 1e-9 * a,
               ay = std::abs(x.x) < 1e-9 * a && std::abs(x.y - a) < 1e-9 * a;
    if (o) { pre[3 * id] = u(0); pre[3 * id + 1] = u(1); pre[3 * id + 2] = u(2); }
    if (ax) { pre[3 * id + 1] = u(1); pre[3 * id + 2] = u(2); }
    if (ay) pre[3 * id + 2] = u(2);
  }
  return pre;
}

// A free plate whose temperature rise falls linearly through the thickness,
// dT = dT0 (1 - z/t): a linear temperature field in a free body is stress
// free, and the displacement is the compatible field of the thermal strain
// alpha dT (1, 1, 1, 0, 0, 0) (Boley & Weiner, Theory of Thermal Stresses,
// 1960, §1.13):
//   u_x = alpha dT0 (1 - z/t) x,  u_y = alpha dT0 (1 - z/t) y,
//   u_z = alpha dT0 ((x^2 + y^2) / (2t) + z - z^2 / (2t))
// (+ rigid motion). The hot face becomes convex and its thickness grows by
// alpha dT0 t / 2. Quadratic displacements are in the incompatible-mode
// element's space on boxes, so the FE solution must be exact to rounding.
TEST(StructureVerification, FreePlateWithLinearTemperatureIsExact) {
  const double a = 0.03, t = 0.004, alpha = 2.3e-5, dT0 = 40;
  const std::vector<double> zs = graded_layers(t, 4, 1.3);
  const ThermalPlate p = thermal_plate(a, 12, zs, std::vector<int>(4, 0), {{70e9, 0.33, alpha}},
                                       [&](double z) { return dT0 * (1 - z / t); });
  auto exact = [&](const Eigen::Vector3d& x) {
    const double e = alpha * dT0;
    return Eigen::Vector3d(e * (1 - x(2) / t) * x(0), e * (1 - x(2) / t) * x(1),
                           e * ((x(0) * x(0) + x(1) * x(1)) / (2 * t) + x(2) - x(2) * x(2) / (2 * t)));
  };
  const std::vector<double> pre = corner_supports(p.m, a, exact);
  const Eigen::VectorXd u = solve_full(p.m, p.mats, pre, p.f);
  double err = 0, scale = 0;
  for (int n = 0; n < p.m.nodes(); ++n) {
    const Eigen::Vector3d ue = exact(p.m.position(n));
    err = std::max(err, (u.segment<3>(3 * n) - ue).lpNorm<Eigen::Infinity>());
    scale = std::max(scale, ue.lpNorm<Eigen::Infinity>());
  }
  std::printf("  free plate, linear dT: max nodal error %.2e of max displacement %.3g um\n", err / scale, scale * 1e6);
  EXPECT_LT(err, 1e-9 * scale);
  // the plain trilinear element cannot represent the bending (it locks): the
  // comparison can fail
  ThermalPlate q = p;
  q.f.setZero();
  for (int c = 0; c < q.m.cells(); ++c)
    for (int k = 0; k < q.m.layers(); ++k) {
      const auto nodes = q.m.element_nodes(c, k);
      std::array<Eigen::Vector3d, 8> x;
      std::array<double, 8> tt;
      for (int i = 0; i < 8; ++i) { x[i] = q.m.position(nodes[i]); tt[i] = dT0 * (1 - x[i](2) / t); }
      const auto fe = hex_thermal_load(x, q.mats[0], tt, ElementKind::Trilinear);
      for (int i = 0; i < 8; ++i)
        for (int q3 = 0; q3 < 3; ++q3) q.f[3 * nodes[i] + q3] += fe(3 * i + q3);
    }
  const Eigen::VectorXd ut = solve_full(q.m, q.mats, pre, q.f, ElementKind::Trilinear);
  double err_t = 0;
  for (int n = 0; n < q.m.nodes(); ++n)
    err_t = std::max(err_t, (ut.segment<3>(3 * n) - exact(q.m.position(n))).lpNorm<Eigen::Infinity>());
  std::printf("  (trilinear element: %.2e)\n", err_t / scale);
  EXPECT_GT(err_t, 1e-3 * scale);
}

// The same plate held flat on its whole back (u_z = 0 at z = t, the
// "back_face" constraint of the bushing model) cannot bend: plate theory
// gives a uniform in-plane strain alpha mean(dT) and, with sigma_zz = 0, a
// thickness change of exactly alpha int dT dz = alpha dT0 t / 2, whatever nu,
// away from the free edges (where the support's reactions concentrate).
// Checked on the face's central quarter of a plate 30 thicknesses wide: 1 %.
TEST(StructureVerification, PlateHeldFlatGrowsByTheMeanExpansion) {
  const double a = 0.045, t = 0.0015, alpha = 2.3e-5, dT0 = 20;
  const ThermalPlate p = thermal_plate(a, 45, graded_layers(t, 3, 1.0), std::vector<int>(3, 0), {{70e9, 0.33, alpha}},
                                       [&](double z) { return dT0 * (1 - z / t); });
  std::vector<double> pre(3 * static_cast<std::size_t>(p.m.nodes()), kNaN);
  const int kb = p.m.layers();
  int o = -1, ax = -1;
  for (int pn = 0; pn < p.m.plane_nodes(); ++pn) {
    pre[3 * p.m.node(pn, kb) + 2] = 0;
    const Vec2 x = p.m.plane_xy[pn];
    if (x.norm() < 1e-9) o = pn;
    if (std::abs(x.x - a) < 1e-9 && std::abs(x.y) < 1e-9) ax = pn;
  }
  ASSERT_GE(o, 0);
  ASSERT_GE(ax, 0);
  pre[3 * p.m.node(o, kb)] = pre[3 * p.m.node(o, kb) + 1] = pre[3 * p.m.node(ax, kb) + 1] = 0;
  const Eigen::VectorXd u = solve_full(p.m, p.mats, pre, p.f);
  double lo = 1e9, hi = -1e9;
  for (int pn = 0; pn < p.m.plane_nodes(); ++pn) {
    const Vec2 x = p.m.plane_xy[pn];
    if (std::abs(x.x - a / 2) > a / 4 || std::abs(x.y - a / 2) > a / 4) continue;
    lo = std::min(lo, u[3 * p.m.node(pn, 0) + 2]);
    hi = std::max(hi, u[3 * p.m.node(pn, 0) + 2]);
  }
  const double exact = -alpha * dT0 * t / 2;
  std::printf("  plate held flat: face u_z %.5f .. %.5f um against -alpha dT0 t / 2 = %.5f um\n", lo * 1e6, hi * 1e6,
              exact * 1e6);
  // measured 1.7e-6 and 9.5e-7 (the element reproduces the linear field exactly; the rest is the solve)
  EXPECT_NEAR(lo / exact, 1.0, 5e-6);
  EXPECT_NEAR(hi / exact, 1.0, 5e-6);
}

// A bimetal plate under a uniform temperature rise bends with Timoshenko's
// curvature (J. Opt. Soc. Am. 11, 1925, Eq. 4):
//   1/rho = 6 (a2 - a1) dT (1 + m)^2 / (t (3 (1 + m)^2 + (1 + m n)(m^2 + 1/(m n)))),
// m = t1/t2, n = E1/E2 (equal Poisson ratios: the plate's biaxial moduli
// E/(1 - nu) keep the ratio n, so the strip's formula holds for the plate's
// spherical bending away from its free edges). Checked on the face's
// curvature fitted over the central half of a plate 20 thicknesses wide
// (the element represents the bending of a uniform rise exactly; what is left
// is the edge zone's influence, measured 1.3e-7).
TEST(StructureVerification, BimetalPlateCurvature) {
  const double a = 0.04, t1 = 0.001, t2 = 0.001, t = t1 + t2, dT = 50, nu = 0.33;
  const double E1 = 95e9, a1 = 1.8e-5, E2 = 71e9, a2 = 2.3e-5;  // Case 2's lead bronze on aluminium
  std::vector<double> zs = {0, t1 / 2, t1, t1 + t2 / 2, t};
  const ThermalPlate p = thermal_plate(a, 40, zs, {0, 0, 1, 1}, {{E1, nu, a1}, {E2, nu, a2}},
                                       [&](double) { return dT; });
  const std::vector<double> pre = corner_supports(p.m, a, [](const Eigen::Vector3d&) { return Eigen::Vector3d::Zero(); });
  const Eigen::VectorXd u = solve_full(p.m, p.mats, pre, p.f);
  // least-squares quadratic of the face's u_z over the central half
  Eigen::MatrixXd A(0, 6);
  Eigen::VectorXd b(0);
  std::vector<std::array<double, 7>> rows;
  for (int pn = 0; pn < p.m.plane_nodes(); ++pn) {
    const Vec2 x = p.m.plane_xy[pn];
    if (std::abs(x.x - a / 2) > a / 4 || std::abs(x.y - a / 2) > a / 4) continue;
    const double X = x.x - a / 2, Y = x.y - a / 2;
    rows.push_back({1, X, Y, X * X, Y * Y, X * Y, u[3 * p.m.node(pn, 0) + 2]});
  }
  A.resize(static_cast<Eigen::Index>(rows.size()), 6);
  b.resize(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    for (int k = 0; k < 6; ++k) A(static_cast<Eigen::Index>(r), k) = rows[r][k];
    b[static_cast<Eigen::Index>(r)] = rows[r][6];
  }
  const Eigen::VectorXd c = A.colPivHouseholderQr().solve(b);
  const double m = t1 / t2, n = E1 / E2;
  const double kappa = 6 * (a2 - a1) * dT * (1 + m) * (1 + m) /
                       (t * (3 * (1 + m) * (1 + m) + (1 + m * n) * (m * m + 1 / (m * n))));
  std::printf("  bimetal plate: curvature %.4g, %.4g 1/m (x, y) against Timoshenko %.4g\n", 2 * c[3], 2 * c[4], kappa);

  // the aluminium (back) expands more: the face becomes concave seen from the
  // face side, i.e. its edges move towards -z relative to the centre (u_z'' < 0)
  // measured 1.3e-7 in both directions: the central half is far enough from the free edges
  EXPECT_NEAR(-2 * c[3] / kappa, 1.0, 5e-7);
  EXPECT_NEAR(-2 * c[4] / kappa, 1.0, 5e-7);
}

// ------------------------------------------------------------- half-space
// Uniform pressure p on a circular patch of radius a on an elastic
// half-space: centre deflection 2 (1 - nu^2) p a / E (Johnson, Contact
// Mechanics, Eq. 3.41). Quarter of a block 5a x 5a x 6a, graded away from the
// patch, symmetry on x = 0 and y = 0, Boussinesq's point-force field
// (Johnson Eq. 3.21) prescribed on the far faces so the finite block stands
// for the half-space (its error is O((a/L)^2), well below the tolerance).
TEST(StructureVerification, BoussinesqHalfSpace) {
  const double a = 0.01, E = 200e9, nu = 0.3, p = 1e6;
  const double P = p * kPi * a * a;
  auto graded = [](double uniform_to, double h, double L, double g) {
    std::vector<double> v{0};
    double x = 0, dx = h;
    while (x + 1e-12 < uniform_to) { x += h; v.push_back(x); }
    while (x < L) { dx *= g; x += dx; v.push_back(x); }
    return v;
  };
  auto boussinesq = [&](const Eigen::Vector3d& x) {
    const double r = std::hypot(x[0], x[1]), z = x[2], R = std::sqrt(r * r + z * z);
    const double c = P * (1 + nu) / (2 * kPi * E * R);
    const double ur = c * (r * z / (R * R) - (1 - 2 * nu) * r / (R + z));
    const double uz = c * (2 * (1 - nu) + z * z / (R * R));
    return Eigen::Vector3d(r > 0 ? ur * x[0] / r : 0, r > 0 ? ur * x[1] / r : 0, uz);
  };
  const double w_exact = 2 * (1 - nu * nu) * p * a / E;
  double w[3];
  const int n[3] = {2, 4, 8};
  for (int i = 0; i < 3; ++i) {
    const std::vector<double> xs = graded(1.25 * a, a / n[i], 5 * a, 1.3), zs = graded(a, a / n[i], 6 * a, 1.3);
    const double L = xs.back(), H = zs.back();
    Footprint fp;
    Polygon r;
    r.pts = {{0, 0}, {L, 0}, {L, L}, {0, L}};
    fp.outer.push_back(r);
    const ExtrudedMesh m = build_extruded_mesh(fp, xs, xs, zs, std::vector<int>(zs.size() - 1, 0), false);
    std::vector<double> pre(3 * static_cast<std::size_t>(m.nodes()), kNaN);
    for (int id = 0; id < m.nodes(); ++id) {
      const Eigen::Vector3d x = m.position(id);
      if (x[0] == 0) pre[3 * id + 0] = 0;
      if (x[1] == 0) pre[3 * id + 1] = 0;
      if (x[0] == L || x[1] == L || x[2] == H) {
        const Eigen::Vector3d u = boussinesq(x);
        for (int c = 0; c < 3; ++c) pre[3 * id + c] = u[c];
      }
    }
    const Eigen::VectorXd f = pressure_load(m, false, [&](Vec2 q) { return q.norm() < a ? p : 0.0; }, 4, 4);
    EXPECT_NEAR(4 * f.sum() / P, 1.0, 2e-3);  // the patch's load is integrated accurately
    const Eigen::VectorXd u = solve_full(m, {{E, nu}}, pre, f);
    w[i] = u[3 * m.node(0, 0) + 2];
    std::printf("  Boussinesq, %d cells per patch radius (%d DOFs): w / w_exact = %.5f\n", n[i],
                make_dof_map(pre).free, w[i] / w_exact);
  }
  constexpr double kRelTol = 0.005;  // of 2 (1 - nu^2) p a / E, at 8 cells per patch radius
  EXPECT_NEAR(w[2] / w_exact, 1.0, kRelTol);
  EXPECT_LT(std::abs(w[2] / w_exact - 1), std::abs(w[0] / w_exact - 1));  // converging
  EXPECT_LT(std::abs(w[1] / w_exact - 1), std::abs(w[0] / w_exact - 1));
}

// Patch test through the whole design pipeline: uniform pressure on the
// whole face of a solid on a roller support (back face / mid-face held in z
// only) is uniaxial stress, so every face node moves by sum(t_k / E_k) p.
// Exact for any mesh that passes the patch test, buffer cells included.
TEST(StructureVerification, UniaxialCompressionThroughLayers) {
  StructureOptions o;
  o.element_size_m = 2e-3;
  o.layers = 4;
  o.layer_growth = 1.3;
  Design d = load("case2");
  d.bushing.constraint = "back_face";
  // Equal nu / E in both layers, so the bonded layers expand alike in-plane
  // and the state is exactly uniaxial (nu_face = 0.33 * 95 / 71 = 0.44).
  Material& face = d.bushing.materials[1].material;
  const Material& body = d.bushing.materials[0].material;
  face.poisson_ratio = body.poisson_ratio * face.youngs_modulus_pa / body.youngs_modulus_pa;
  const PanelModel pm = bushing_model(d, o);
  ASSERT_EQ(pm.materials.size(), 2u);  // aluminium body, lead-bronze face
  const double p = 1e7, t = d.bushing.thickness_m, tf = d.bushing.materials[1].thickness_m;
  const double expected = p * (tf / pm.materials[1].E + (t - tf) / pm.materials[0].E);
  const Eigen::VectorXd f = pressure_load(pm.mesh, false, [&](Vec2) { return p; }, 2);
  const Eigen::VectorXd u = solve_full(pm.mesh, pm.materials, pm.prescribed, f);
  double worst = 0;
  for (int n = 0; n < pm.mesh.plane_nodes(); ++n) worst = std::max(worst, std::abs(u[3 * pm.mesh.node(n, 0) + 2] / expected - 1));
  EXPECT_LT(worst, 1e-8) << "buffer cells: " << pm.mesh.buffer_cells;

  // The gear: mid-face held in z, compression p (b/2) / E.
  const Design g = load("case1b");
  o.gear_cells_per_module = 0;  // exact on any mesh: keep it coarse
  const PanelModel gm = gear_model(g, o);
  const Eigen::VectorXd fg = pressure_load(gm.mesh, false, [&](Vec2) { return p; }, 2);
  const Eigen::VectorXd ug = solve_full(gm.mesh, gm.materials, gm.prescribed, fg);
  const double eg = p * 0.5 * g.gears.face_width_m / g.gears.material.youngs_modulus_pa;
  worst = 0;
  for (int n = 0; n < gm.mesh.plane_nodes(); ++n) worst = std::max(worst, std::abs(ug[3 * gm.mesh.node(n, 0) + 2] / eg - 1));
  EXPECT_LT(worst, 1e-8);
}

// ------------------------------------------------------- influence matrices

StructureOptions coarse() {
  StructureOptions o;
  o.element_size_m = 1.5e-3;
  o.layers = 4;
  return o;
}

// ------------------------------------------------------------------ mesh
// The body-fitted mesh keeps the designs' areas: bushing face (outline minus
// the two bores) and gear outline (teeth included), every reference machine.
TEST(StructureMesh, BodyFittedAreasOfAllDesigns) {
  const StructureOptions o;  // default resolution
  for (const char* c : {"case1a", "case1b", "case2", "case3"}) {
    const Design d = load(c);
    StructureOptions oo = o;
    oo.layers = 1;  // the plane mesh does not depend on it
    const PanelModel b = bushing_model(d, oo), g = gear_model(d, oo);
    double ab = 0, ag = 0;
    for (int k = 0; k < b.mesh.cells(); ++k) ab += b.mesh.cell_area(k);
    for (int k = 0; k < g.mesh.cells(); ++k) ag += g.mesh.cell_area(k);
    const double rs = d.gears.bore_radius_m;
    const double exact_b = d.bushing.outline_m.area() - 2 * kPi * rs * rs;
    const double exact_g = Gear(d.gears).outline_polygon(24).area();
    EXPECT_NEAR(ab / exact_b, 1.0, 1e-3) << c;  // of the exact area
    EXPECT_NEAR(ag / exact_g, 1.0, 5e-3) << c;
    // the panels tile the face: their areas add up to the meshed face
    double ap = 0;
    for (double a : b.face.area_m2) ap += a;
    EXPECT_NEAR(ap / ab, 1.0, 1e-12) << c;
    for (int k = 0; k < b.mesh.cells(); ++k) EXPECT_GT(b.mesh.cell_area(k), 0);
  }
}

// The Eigen supernodal kernels and cholmod_solve give the same columns.
TEST(StructureMesh, SolveKernelsAgree) {
  const PanelModel pm = bushing_model(load("case1b"), coarse());
  const Assembly as = assemble(pm.mesh, pm.materials, ElementKind::IncompatibleModes, pm.dofs, pm.prescribed);
  Cholesky ch;
  std::string err;
  ASSERT_TRUE(ch.factorize(as.K, &err)) << err;
  Eigen::MatrixXd a = Eigen::MatrixXd(pm.F_face.leftCols(7)), b = a;
  ASSERT_TRUE(ch.solve(a, Cholesky::SolveKernel::Eigen));
  ASSERT_TRUE(ch.solve(b, Cholesky::SolveKernel::Cholmod));
  EXPECT_LT((a - b).norm(), 1e-12 * b.norm());
  // and they solve the system
  const Eigen::SparseMatrix<double> full = as.K.selfadjointView<Eigen::Lower>();
  EXPECT_LT((full * a - Eigen::MatrixXd(pm.F_face.leftCols(7))).norm(), 1e-9 * Eigen::MatrixXd(pm.F_face.leftCols(7)).norm());
}


// Maxwell-Betti: the work of panel j's load (A_j p) on the displacement it
// causes at panel i equals the converse, so A_i K(i, j) = A_j K(j, i)
// (exact in the FE model since K = A^-1 F^T Kfe^-1 F; only rounding differs).
// K_back against a direct solve of a back-panel load; the influence columns
// against a direct solve of a face-panel load.
TEST(StructureInfluence, ReciprocityAndDirectSolves) {
  const Design d = load("case1b");
  const StructureOptions o = coarse();
  const BushingInfluence b = bushing_influence(d, o);
  ASSERT_TRUE(b.summary.ok) << b.summary.message;
  const int n = b.face.panels();
  ASSERT_EQ(b.K_face.rows(), n);
  ASSERT_EQ(b.K_back.cols(), b.back.panels());
  Eigen::MatrixXd S = b.K_face;
  for (int i = 0; i < n; ++i) S.row(i) *= b.face.area_m2[i];
  const double asym = (S - S.transpose()).norm() / S.norm();
  std::printf("  reciprocity: ||A K - (A K)^T|| / ||A K|| = %.2e\n", asym);
  EXPECT_LT(asym, 1e-9);
  // The face moves away from the gears under face pressure: diagonal > 0,
  // and the own panel moves most.
  for (int i = 0; i < n; ++i) EXPECT_GT(b.K_face(i, i), 0) << i;

  const PanelModel pm = bushing_model(d, o);
  const Assembly as = assemble(pm.mesh, pm.materials, ElementKind::IncompatibleModes, pm.dofs, pm.prescribed);
  Cholesky ch;
  std::string err;
  ASSERT_TRUE(ch.factorize(as.K, &err)) << err;
  for (int j : {0, n / 3, n - 1}) {
    Eigen::MatrixXd x = Eigen::MatrixXd(pm.F_face.col(j));
    ASSERT_TRUE(ch.solve(x));
    const Eigen::VectorXd u = pm.face_panel_average(x.col(0));
    EXPECT_LT((u - b.K_face.col(j)).norm(), 1e-9 * u.norm()) << "face column " << j;
  }
  for (int j : {0, b.back.panels() / 2, b.back.panels() - 1}) {
    Eigen::MatrixXd x = Eigen::MatrixXd(pm.F_back.col(j));
    ASSERT_TRUE(ch.solve(x));
    const Eigen::VectorXd u = pm.face_panel_average(x.col(0));
    EXPECT_LT((u - b.K_back.col(j)).norm(), 1e-9 * std::max(u.norm(), 1e-30)) << "back column " << j;
  }
}

// The seed's LP-side support (bushing pressed on the casing on its LP side):
// a uniform face pressure bends the unsupported HP side away from the gears
// more; with the drive gear turning the other way the LP side is y < 0 and
// the result is the mirror image. Back pressure on the LP side goes into the
// support and hardly moves the face; on the HP side it closes the gap.
TEST(StructureInfluence, LpSideSupportAndMirrorImage) {
  Design d = load("case1b");
  const StructureOptions o = coarse();
  const BushingInfluence b = bushing_influence(d, o);
  ASSERT_TRUE(b.summary.ok) << b.summary.message;
  const Eigen::VectorXd u = b.K_face * Eigen::VectorXd::Ones(b.face.panels());  // 1 Pa everywhere
  double hp = 0, lp = 0;
  int nhp = 0, nlp = 0;
  for (int i = 0; i < b.face.panels(); ++i) {
    if (b.face.centre_m[i].y < -5e-3) { hp += u[i]; ++nhp; }
    if (b.face.centre_m[i].y > 5e-3) { lp += u[i]; ++nlp; }
  }
  hp /= nhp;
  lp /= nlp;
  std::printf("  uniform 1 Pa on the face: mean u HP side %.3e m, LP side %.3e m\n", hp, lp);
  EXPECT_GT(hp, 2 * lp);
  EXPECT_GT(lp, 0);
  // Back pressure on the HP side (y < 0): face closes (u < 0) on the HP side.
  Eigen::VectorXd pb = Eigen::VectorXd::Zero(b.back.panels());
  for (int j = 0; j < b.back.panels(); ++j) pb[j] = b.back.centre_m[j].y < 0 ? 1.0 : 0.0;
  const Eigen::VectorXd ub = b.K_back * pb;
  const int probe = b.face.locate({15e-3, -12e-3});
  ASSERT_GE(probe, 0);
  EXPECT_LT(ub[probe], 0);

  d.gears.rotation_sign = -1;
  const BushingInfluence m = bushing_influence(d, o);
  ASSERT_TRUE(m.summary.ok);
  const Eigen::VectorXd um = m.K_face * Eigen::VectorXd::Ones(m.face.panels());
  double worst = 0;
  for (int i = 0; i < b.face.panels(); ++i) {
    const Vec2 c = b.face.centre_m[i];
    const int j = m.face.locate({c.x, -c.y});
    ASSERT_GE(j, 0);
    worst = std::max(worst, std::abs(um[j] - u[i]) / u.cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst, 1e-6);
}

// Case 2's floating bearing block: a lead-bronze face (E = 95 GPa) on an
// aluminium body (71 GPa). Under the same load it deflects less than an
// all-aluminium block and more than an all-bronze one.
TEST(StructureInfluence, TwoMaterialBushingBetweenItsMaterials) {
  StructureOptions o;
  o.element_size_m = 3e-3;
  o.layers = 4;
  o.panel_cells = 2;
  const Design two = load("case2");
  ASSERT_EQ(two.bushing.materials.size(), 2u);
  Design al = two, br = two;
  al.bushing.materials.resize(1);
  br.bushing.materials.resize(1);
  br.bushing.materials[0].material = two.bushing.materials[1].material;
  auto compliance = [&](const Design& d) {
    const BushingInfluence b = bushing_influence(d, o);
    EXPECT_TRUE(b.summary.ok) << b.summary.message;
    const Eigen::VectorXd area = Eigen::Map<const Eigen::VectorXd>(b.face.area_m2.data(), b.face.panels());
    return area.dot(b.K_face * Eigen::VectorXd::Ones(b.face.panels())) / area.sum();
  };
  const double c2 = compliance(two), ca = compliance(al), cb = compliance(br);
  std::printf("  Case 2 mean face compliance (m/Pa): aluminium %.4e, bronze face + aluminium %.4e, bronze %.4e\n", ca, c2, cb);
  EXPECT_LT(c2, ca);
  EXPECT_GT(c2, cb);
}

// Panels coarser than the film grid: the film's pressure is averaged over
// each panel, u = K p_panel, and read back anywhere by PanelGrid::interpolate.
// Against a direct FE solve with the consistent load of the full field, at
// every face node. Fields: a smooth HP-LP transition over 8 mm across the
// line of centres, and a step (a groove edge) at y = 0.
TEST(StructureInfluence, PanelsReproduceDirectSolveOfAFilmPressure) {
  const Design d = load("case1b");
  StructureOptions o = coarse();
  for (int pc : {1, 2}) {
    o.panel_cells = pc;
    const BushingInfluence b = bushing_influence(d, o);
    ASSERT_TRUE(b.summary.ok);
    const PanelModel pm = bushing_model(d, o);
    const Assembly as = assemble(pm.mesh, pm.materials, ElementKind::IncompatibleModes, pm.dofs, pm.prescribed);
    Cholesky ch;
    std::string err;
    ASSERT_TRUE(ch.factorize(as.K, &err));
    const double p_hp = 200e5, p_lp = 1e5;
    // tooth-space-like pattern: 12 lobes round the drive gear between root and tip
    const Gear gear(d.gears);
    auto lobes = [&](Vec2 x) {
      const double r = x.norm();
      if (r < gear.root_radius() || r > gear.tip_radius()) return p_lp;
      return p_lp + (p_hp - p_lp) * 0.5 * (1 + std::cos(gear.teeth() * std::atan2(x.y, x.x)));
    };
    const std::function<double(Vec2)> fields[3] = {
        [&](Vec2 x) { return p_lp + (p_hp - p_lp) * std::clamp(0.5 - x.y / 8e-3, 0.0, 1.0); },
        [&](Vec2 x) { return x.y < -0.4e-3 ? p_hp : p_lp; }, lobes};
    const char* names[3] = {"smooth", "step", "lobes"};
    for (int f = 0; f < 3; ++f) {
      Eigen::MatrixXd x = pm.restrict_to_free(pressure_load(pm.mesh, false, fields[f], 4, 4));
      ASSERT_TRUE(ch.solve(x));
      // panel averages of the pressure (what the coupling hands over)
      Eigen::VectorXd pbar = Eigen::VectorXd::Zero(b.face.panels());
      {
        // each panel's force, integrated over its cells
        std::vector<double> force(b.face.panels(), 0.0);
        for (int c = 0; c < pm.mesh.cells(); ++c) {
          const int pid = pm.face_cell_panel[c];
          if (pid < 0) continue;
          // midpoint rule on 16 x 16 parts of the cell
          const auto& q = pm.mesh.cell_nodes[c];
          std::array<Vec2, 4> X{pm.mesh.plane_xy[q[0]], pm.mesh.plane_xy[q[1]], pm.mesh.plane_xy[q[2]], pm.mesh.plane_xy[q[3]]};
          const int ns = 16;
          for (int si = 0; si < ns; ++si)
            for (int sj = 0; sj < ns; ++sj) {
              const double xi = -1 + (2 * si + 1.0) / ns, eta = -1 + (2 * sj + 1.0) / ns;
              constexpr double s[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
              Vec2 pos{0, 0}, dxi{0, 0}, deta{0, 0};
              for (int a = 0; a < 4; ++a) {
                pos = pos + X[a] * (0.25 * (1 + s[a][0] * xi) * (1 + s[a][1] * eta));
                dxi = dxi + X[a] * (0.25 * s[a][0] * (1 + s[a][1] * eta));
                deta = deta + X[a] * (0.25 * s[a][1] * (1 + s[a][0] * xi));
              }
              force[pid] += fields[f](pos) * (dxi.x * deta.y - dxi.y * deta.x) * 4.0 / (ns * ns);
            }
        }
        for (int i = 0; i < b.face.panels(); ++i) pbar[i] = force[i] / b.face.area_m2[i];
      }
      const Eigen::VectorXd u_panel = b.K_face * pbar;
      const Eigen::VectorXd u_ref_panel = pm.face_panel_average(x.col(0));
      double umax = 0, err_node = 0, rms = 0;
      int nn = 0;
      for (int pn = 0; pn < pm.mesh.plane_nodes(); ++pn) {
        const int dz = pm.face_node_z_dof(pn);
        if (dz < 0) continue;
        const double ur = x(dz, 0), uk = b.face.interpolate(u_panel, pm.mesh.plane_xy[pn]);
        umax = std::max(umax, std::abs(ur));
        err_node = std::max(err_node, std::abs(uk - ur));
        rms += (uk - ur) * (uk - ur);
        ++nn;
      }
      rms = std::sqrt(rms / nn);
      const double err_panel = (u_panel - u_ref_panel).cwiseAbs().maxCoeff();
      std::printf("  %s field, panel = %d x %d cells (%d panels): panel-average error %.2f %%, node error max %.2f %% "
                  "rms %.2f %% of max |u| = %.3f um\n",
                  names[f], pc, pc, b.face.panels(), 100 * err_panel / umax, 100 * err_node / umax, 100 * rms / umax,
                  umax * 1e6);
      EXPECT_LT(err_panel / umax, 0.01);
      EXPECT_LT(rms / umax, 0.01);
      EXPECT_LT(err_node / umax, 0.03);
    }
  }
}

TEST(StructureInfluence, GearFaceWithMidFaceSymmetry) {
  const Design d = load("case1b");
  const GearInfluence g = gear_influence(d, coarse());
  ASSERT_TRUE(g.summary.ok) << g.summary.message;
  const int n = g.face.panels();
  EXPECT_EQ(g.K_face.rows(), n);
  Eigen::MatrixXd S = g.K_face;
  for (int i = 0; i < n; ++i) S.row(i) *= g.face.area_m2[i];
  EXPECT_LT((S - S.transpose()).norm() / S.norm(), 1e-9);
  // panels only on the lateral face r > r_s, inside the tip circle
  const Gear gear(d.gears);
  for (Vec2 c : g.face.centre_m) {
    EXPECT_GT(c.norm(), gear.bore_radius() - 1.5e-3);
    EXPECT_LT(c.norm(), gear.tip_radius());
  }
  // A uniform pressure on every face panel against the half-width in
  // uniaxial compression, p (b/2) / E: measured 0.598 .. 1.054 of it on this
  // coarse mesh (the spread, from the teeth's edges to the middle of the
  // face, is not traced further); pinned, so that a change of the gear
  // model shows.
  const Eigen::VectorXd u = g.K_face * Eigen::VectorXd::Ones(n);
  const double uniaxial = 0.5 * d.gears.face_width_m / d.gears.material.youngs_modulus_pa;
  EXPECT_NEAR(u.minCoeff() / uniaxial, 0.598, 0.02);
  EXPECT_NEAR(u.maxCoeff() / uniaxial, 1.054, 0.02);
}

// Thermal influence columns (K_thermal = A^-1 F_face^T K^-1 F_thermal, from
// the face solves) against direct solves of the thermal loads, and against
// what a uniform face temperature rise must do. Gear: a rise dT falling
// linearly to 0 at depth L (one module) under the whole lateral face; the
// heated layer's free expansion alpha dT L / 2 moves the face towards the
// bushing, more where the cold body holds the layer's in-plane expansion,
// up to (1 + nu) / (1 - nu) times that for full in-plane restraint.
// Bushing: the face moves towards the gears (closes the gap) on average.
TEST(StructureInfluence, ThermalColumnsAgreeWithDirectSolves) {
  const Design d = load("case1b");
  const StructureOptions o = coarse();
  const GearInfluence g = gear_influence(d, o);
  ASSERT_TRUE(g.summary.ok) << g.summary.message;
  const PanelModel gm = gear_model(d, o);
  ASSERT_EQ(g.K_thermal.rows(), gm.face.panels());
  ASSERT_EQ(g.K_thermal.cols(), gm.face.panels());
  {
    const Assembly as = assemble(gm.mesh, gm.materials, ElementKind::IncompatibleModes, gm.dofs, gm.prescribed);
    Cholesky ch;
    std::string err;
    ASSERT_TRUE(ch.factorize(as.K, &err)) << err;
    const int n = gm.face.panels();
    for (int j : {0, n / 2, n - 1}) {
      Eigen::MatrixXd x = Eigen::MatrixXd(gm.F_thermal.col(j));
      ASSERT_TRUE(ch.solve(x));
      const Eigen::VectorXd u = gm.face_panel_average(x.col(0));
      EXPECT_LT((u - g.K_thermal.col(j)).norm(), 1e-9 * u.norm()) << "gear thermal column " << j;
    }
  }
  const double dT = 10, L = d.gears.module_m, nu = d.gears.material.poisson_ratio;
  const double free_layer = d.gears.material.thermal_expansion_per_k * dT * L / 2;
  const Eigen::VectorXd ug = g.K_thermal * Eigen::VectorXd::Constant(gm.face.panels(), dT);
  double mean = 0, area = 0;
  for (int k = 0; k < gm.face.panels(); ++k) { mean += ug[k] * gm.face.area_m2[k]; area += gm.face.area_m2[k]; }
  mean /= area;
  std::printf("  gear, uniform face rise: mean face displacement %.4f um; free layer %.4f um, restrained %.4f um\n",
              mean * 1e6, -free_layer * 1e6, -free_layer * (1 + nu) / (1 - nu) * 1e6);
  double towards = 0;  // area share of the face moving towards the bushing (the edges of a heated layer curl)
  for (int k = 0; k < gm.face.panels(); ++k) towards += ug[k] < 0 ? gm.face.area_m2[k] / area : 0.0;
  EXPECT_GT(towards, 0.8);
  EXPECT_LT(mean, -free_layer);
  EXPECT_GT(mean, -free_layer * (1 + nu) / (1 - nu));

  const BushingInfluence b = bushing_influence(d, o);
  ASSERT_TRUE(b.summary.ok) << b.summary.message;
  const PanelModel bm = bushing_model(d, o);
  ASSERT_EQ(b.K_thermal.cols(), bm.face.panels());
  {
    const Assembly as = assemble(bm.mesh, bm.materials, ElementKind::IncompatibleModes, bm.dofs, bm.prescribed);
    Cholesky ch;
    std::string err;
    ASSERT_TRUE(ch.factorize(as.K, &err)) << err;
    const int n = bm.face.panels();
    for (int j : {0, n / 3, n - 1}) {
      Eigen::MatrixXd x = Eigen::MatrixXd(bm.F_thermal.col(j));
      ASSERT_TRUE(ch.solve(x));
      const Eigen::VectorXd u = bm.face_panel_average(x.col(0));
      EXPECT_LT((u - b.K_thermal.col(j)).norm(), 1e-9 * u.norm()) << "bushing thermal column " << j;
    }
  }
  const Eigen::VectorXd ub = b.K_thermal * Eigen::VectorXd::Constant(bm.face.panels(), dT);
  double mb = 0, ab = 0;
  for (int k = 0; k < bm.face.panels(); ++k) { mb += ub[k] * bm.face.area_m2[k]; ab += bm.face.area_m2[k]; }
  mb /= ab;
  // the linear profile to the back: thickness growth alpha dT t / 2 (the free
  // plate's), held on the LP half of the back
  const double grow = d.bushing.materials.front().material.thermal_expansion_per_k * dT * d.bushing.thickness_m / 2;
  std::printf("  bushing, uniform face rise: face displacement %.4f .. %.4f um, mean %.4f um (thickness growth %.4f um)\n",
              ub.minCoeff() * 1e6, ub.maxCoeff() * 1e6, mb * 1e6, grow * 1e6);
  EXPECT_LT(mb, 0);
}

TEST(StructureInfluence, PanelGridLocateAndInterpolate) {
  const Design d = load("case1b");
  const BushingInfluence b = bushing_influence(d, coarse());
  ASSERT_TRUE(b.summary.ok);
  const PanelGrid& g = b.face;
  // locate: the slot containing a panel's centre holds that panel (full interior panels)
  int checked = 0;
  for (int i = 0; i < g.panels(); ++i) {
    if (std::abs(g.area_m2[i] - g.panel_size_m * g.panel_size_m) > 1e-9 * g.area_m2[i]) continue;
    EXPECT_EQ(g.locate(g.centre_m[i]), i);
    ++checked;
  }
  EXPECT_GT(checked, g.panels() / 2);
  EXPECT_EQ(g.locate({-1, -1}), -1);
  EXPECT_EQ(g.locate({0, 0}), -1);  // in the drive gear's bore
  // interpolate: a linear field given at the panel centres is reproduced
  // everywhere (moving least squares with a linear basis), edges included.
  Eigen::VectorXd v(g.panels());
  auto lin = [](Vec2 p) { return 3.0 + 100 * p.x - 50 * p.y; };
  for (int i = 0; i < g.panels(); ++i) v[i] = lin(g.centre_m[i]);
  for (Vec2 p : {Vec2{30e-3 + 0.37e-3, 12e-3 - 0.61e-3}, Vec2{0, -18.5e-3}, Vec2{-18.6e-3, 0.1e-3}, Vec2{8.6e-3, 0},
                 Vec2{15e-3, 11.2e-3}})
    EXPECT_NEAR(g.interpolate(v, p), lin(p), 1e-9) << p.x << " " << p.y;
  std::vector<int> ids;
  std::vector<double> w;
  g.interpolation_weights({20e-3, 5e-3}, &ids, &w);
  double wsum = 0;
  for (double x : w) wsum += x;
  EXPECT_NEAR(wsum, 1.0, 1e-12);  // a partition of unity
  const Vec2 p{30e-3 + 0.37e-3, 12e-3 - 0.61e-3};
  EXPECT_TRUE(std::isfinite(g.interpolate(v, {0, 0})));
  EXPECT_TRUE(std::isnan(g.interpolate(Eigen::VectorXd::Zero(3), p)));  // wrong size
}

// ------------------------------------------------------------------ cache
TEST(StructureCache, LoadsRebuildsAndNeverUsesStaleOrDamagedFiles) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("egm_structure_cache_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  StructureOptions o;
  o.element_size_m = 2.5e-3;
  o.layers = 3;
  o.gear_cells_per_module = 0;
  o.cache_dir = dir.string();
  Design d = load("case1b");

  const BushingInfluence first = bushing_influence(d, o);
  ASSERT_TRUE(first.summary.ok) << first.summary.message;
  EXPECT_FALSE(first.summary.from_cache);
  ASSERT_FALSE(first.summary.cache_file.empty());
  EXPECT_TRUE(std::filesystem::exists(first.summary.cache_file));

  const BushingInfluence second = bushing_influence(d, o);
  EXPECT_TRUE(second.summary.from_cache);
  EXPECT_EQ(second.summary.cache_file, first.summary.cache_file);
  EXPECT_TRUE(second.K_face == first.K_face);  // bit for bit
  EXPECT_TRUE(second.K_back == first.K_back);
  EXPECT_EQ(second.face.index, first.face.index);
  EXPECT_EQ(second.summary.dofs, first.summary.dofs);

  // A changed material (or option) is another key: a new file, built afresh.
  Design d2 = d;
  d2.bushing.materials[0].material.youngs_modulus_pa *= 1.1;
  const BushingInfluence stiffer = bushing_influence(d2, o);
  EXPECT_FALSE(stiffer.summary.from_cache);
  EXPECT_NE(stiffer.summary.cache_file, first.summary.cache_file);
  EXPECT_NEAR(stiffer.K_face(0, 0) * 1.1, first.K_face(0, 0), 1e-9 * first.K_face(0, 0));  // linear in 1/E
  StructureOptions o2 = o;
  o2.layers = 4;
  EXPECT_FALSE(bushing_influence(d, o2).summary.from_cache);
  // A stale file under the right name (another key inside) is not used.
  std::filesystem::copy_file(stiffer.summary.cache_file, first.summary.cache_file,
                             std::filesystem::copy_options::overwrite_existing);
  const BushingInfluence after_stale = bushing_influence(d, o);
  EXPECT_FALSE(after_stale.summary.from_cache);
  EXPECT_TRUE(after_stale.K_face == first.K_face);

  // Truncated file: detected, rebuilt, rewritten.
  const auto full = std::filesystem::file_size(first.summary.cache_file);
  std::filesystem::resize_file(first.summary.cache_file, full / 2);
  const BushingInfluence after_trunc = bushing_influence(d, o);
  EXPECT_FALSE(after_trunc.summary.from_cache);
  EXPECT_TRUE(after_trunc.K_face == first.K_face);
  EXPECT_EQ(std::filesystem::file_size(first.summary.cache_file), full);
  EXPECT_TRUE(bushing_influence(d, o).summary.from_cache);

  // One flipped byte in the matrices: bad checksum, rebuilt.
  {
    std::fstream f(first.summary.cache_file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(full / 2));
    char c = 0;
    f.read(&c, 1);
    f.seekp(static_cast<std::streamoff>(full / 2));
    c = static_cast<char>(c ^ 0x10);
    f.write(&c, 1);
  }
  const BushingInfluence after_flip = bushing_influence(d, o);
  EXPECT_FALSE(after_flip.summary.from_cache);
  EXPECT_TRUE(after_flip.K_face == first.K_face);

  // The gear has its own file and key.
  const GearInfluence g1 = gear_influence(d, o), g2 = gear_influence(d, o);
  EXPECT_FALSE(g1.summary.from_cache);
  EXPECT_TRUE(g2.summary.from_cache);
  EXPECT_TRUE(g1.K_face == g2.K_face);
  EXPECT_NE(g1.summary.cache_file, first.summary.cache_file);
  std::filesystem::remove_all(dir);
}

TEST(StructureOptionsTest, InvalidOptionsAndDesignsFailWithAMessage) {
  const Design d = load("case1b");
  StructureOptions o;
  o.layers = 0;
  std::string err;
  EXPECT_FALSE(o.IsValid(&err));
  EXPECT_NE(err.find("layers"), std::string::npos);
  const BushingInfluence b = bushing_influence(d, o);
  EXPECT_FALSE(b.summary.ok);
  EXPECT_NE(b.summary.message.find("layers"), std::string::npos);
  o = StructureOptions{};
  o.element_size_m = -1;
  EXPECT_FALSE(gear_influence(d, o).summary.ok);
  Design bad = d;
  bad.bushing.constraint = "glued";
  const BushingInfluence c = bushing_influence(bad, coarse());
  EXPECT_FALSE(c.summary.ok);
  EXPECT_NE(c.summary.message.find("lp_side back_face"), std::string::npos) << c.summary.message;
}

}  // namespace
