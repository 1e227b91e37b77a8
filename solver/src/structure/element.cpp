// 8-node hexahedron for isotropic linear elasticity, with or without the
// incompatible (bubble) modes of Wilson, Taylor, Doherty & Ghaboussi (1973)
// in the form of Taylor, Beresford & Wilson (1976): the modes' derivatives are
// taken with the Jacobian at the element centre, J0, and scaled by
// det J0 / det J, so the patch test is passed on any shape; the 9 internal
// DOFs are condensed statically. Exact in pure bending for a parallelepiped,
// so thin plates meshed with a few elements through the thickness do not
// lock (tests/structure_test.cpp measures both kinds).
#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "structure/fe.hpp"

namespace egm::fe {

namespace {

constexpr double kSign[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                                {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};

using Mat6 = Eigen::Matrix<double, 6, 6>;

Mat6 elasticity(const IsoMaterial& m) {
  const double lam = m.E * m.nu / ((1 + m.nu) * (1 - 2 * m.nu));
  const double mu = m.E / (2 * (1 + m.nu));
  Mat6 D = Mat6::Zero();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) D(i, j) = lam;
    D(i, i) = lam + 2 * mu;
    D(3 + i, 3 + i) = mu;
  }
  return D;
}

// Natural derivatives of the 8 shape functions at (xi, eta, zeta): 3 x 8.
Eigen::Matrix<double, 3, 8> dN_natural(double xi, double eta, double zeta) {
  Eigen::Matrix<double, 3, 8> d;
  for (int a = 0; a < 8; ++a) {
    const double sx = kSign[a][0], sy = kSign[a][1], sz = kSign[a][2];
    d(0, a) = 0.125 * sx * (1 + sy * eta) * (1 + sz * zeta);
    d(1, a) = 0.125 * sy * (1 + sx * xi) * (1 + sz * zeta);
    d(2, a) = 0.125 * sz * (1 + sx * xi) * (1 + sy * eta);
  }
  return d;
}

// Strain-displacement columns of one scalar field with Cartesian gradient g.
template <class Mat>
void put_gradient(Mat& B, int col, const Eigen::Vector3d& g) {
  // Voigt order xx, yy, zz, xy, yz, zx (engineering shear strains)
  B(0, col) = g(0);                   B(3, col) = g(1);     B(5, col) = g(2);
  B(1, col + 1) = g(1); B(3, col + 1) = g(0); B(4, col + 1) = g(2);
  B(2, col + 2) = g(2); B(4, col + 2) = g(1); B(5, col + 2) = g(0);
}

// The 2x2x2 Gauss points of a hexahedron with nodes x (unit weights):
// f(N, B, Ba, det) with N the 8 shape-function values, B the 6 x 24
// strain-displacement matrix, Ba the 6 x 9 one of the incompatible modes
// P = 1 - xi^2, 1 - eta^2, 1 - zeta^2 (their derivatives taken with J0 and
// scaled by det J0 / det J, Taylor's correction; left zero without them) and
// det the Jacobian determinant.
template <class F>
void for_each_gauss_point(const std::array<Eigen::Vector3d, 8>& x, bool incompatible, F&& f) {
  Eigen::Matrix<double, 8, 3> X;
  for (int a = 0; a < 8; ++a) X.row(a) = x[a].transpose();
  const Eigen::Matrix3d J0 = dN_natural(0, 0, 0) * X;  // J(i, j) = d x_j / d xi_i
  const double det0 = J0.determinant();
  const Eigen::Matrix3d J0inv = J0.inverse();
  const double g = 1.0 / std::sqrt(3.0);
  for (int iz = 0; iz < 2; ++iz)
    for (int iy = 0; iy < 2; ++iy)
      for (int ix = 0; ix < 2; ++ix) {
        const double xi = ix ? g : -g, eta = iy ? g : -g, zeta = iz ? g : -g;
        const Eigen::Matrix<double, 3, 8> dn = dN_natural(xi, eta, zeta);
        const Eigen::Matrix3d J = dn * X;
        const double det = J.determinant();
        const Eigen::Matrix<double, 3, 8> dx = J.inverse() * dn;  // Cartesian gradients
        Eigen::Matrix<double, 6, 24> B = Eigen::Matrix<double, 6, 24>::Zero();
        for (int a = 0; a < 8; ++a) put_gradient(B, 3 * a, dx.col(a));
        Eigen::Matrix<double, 8, 1> N;
        for (int a = 0; a < 8; ++a)
          N[a] = 0.125 * (1 + kSign[a][0] * xi) * (1 + kSign[a][1] * eta) * (1 + kSign[a][2] * zeta);
        Eigen::Matrix<double, 6, 9> Ba = Eigen::Matrix<double, 6, 9>::Zero();
        if (incompatible) {
          const Eigen::Vector3d dp_nat[3] = {{-2 * xi, 0, 0}, {0, -2 * eta, 0}, {0, 0, -2 * zeta}};
          for (int k = 0; k < 3; ++k) put_gradient(Ba, 3 * k, Eigen::Vector3d((det0 / det) * (J0inv * dp_nat[k])));
        }
        f(N, B, Ba, det);
      }
}

}  // namespace

Eigen::Matrix<double, 24, 24> hex_stiffness(const std::array<Eigen::Vector3d, 8>& x, const IsoMaterial& m,
                                            ElementKind kind) {
  const Mat6 D = elasticity(m);
  const bool incompatible = kind == ElementKind::IncompatibleModes;
  Eigen::Matrix<double, 24, 24> Kuu = Eigen::Matrix<double, 24, 24>::Zero();
  Eigen::Matrix<double, 24, 9> Kua = Eigen::Matrix<double, 24, 9>::Zero();
  Eigen::Matrix<double, 9, 9> Kaa = Eigen::Matrix<double, 9, 9>::Zero();
  for_each_gauss_point(x, incompatible, [&](const auto&, const auto& B, const auto& Ba, double det) {
    const Eigen::Matrix<double, 6, 24> DB = D * B;
    Kuu.noalias() += B.transpose() * DB * det;
    if (!incompatible) return;
    Kua.noalias() += DB.transpose() * Ba * det;
    Kaa.noalias() += Ba.transpose() * D * Ba * det;
  });
  if (incompatible) Kuu.noalias() -= Kua * Kaa.llt().solve(Kua.transpose());
  return Kuu;
}

Eigen::Matrix<double, 24, 1> hex_thermal_load(const std::array<Eigen::Vector3d, 8>& x, const IsoMaterial& m,
                                              const std::array<double, 8>& dT, ElementKind kind) {
  // f = int B^T D eps_th dV with eps_th = alpha dT (1, 1, 1, 0, 0, 0) and dT
  // interpolated by the nodal shape functions; with incompatible modes the
  // internal modes' share is condensed like the stiffness:
  // f = f_u - K_ua K_aa^-1 f_a (the same static condensation, so the load is
  // work-consistent with hex_stiffness).
  const Mat6 D = elasticity(m);
  Eigen::Matrix<double, 6, 1> unit;
  unit << 1, 1, 1, 0, 0, 0;
  const Eigen::Matrix<double, 6, 1> sigma_per_dT = D * unit * m.alpha;  // thermal stress per K (negated)
  const Eigen::Map<const Eigen::Matrix<double, 8, 1>> nodal_dT(dT.data());
  const bool incompatible = kind == ElementKind::IncompatibleModes;
  Eigen::Matrix<double, 24, 1> fu = Eigen::Matrix<double, 24, 1>::Zero();
  Eigen::Matrix<double, 9, 1> fa = Eigen::Matrix<double, 9, 1>::Zero();
  Eigen::Matrix<double, 24, 9> Kua = Eigen::Matrix<double, 24, 9>::Zero();
  Eigen::Matrix<double, 9, 9> Kaa = Eigen::Matrix<double, 9, 9>::Zero();
  for_each_gauss_point(x, incompatible, [&](const auto& N, const auto& B, const auto& Ba, double det) {
    const double t = N.dot(nodal_dT);  // dT at the Gauss point
    fu.noalias() += B.transpose() * sigma_per_dT * (t * det);
    if (!incompatible) return;
    Kua.noalias() += (D * B).transpose() * Ba * det;
    Kaa.noalias() += Ba.transpose() * D * Ba * det;
    fa.noalias() += Ba.transpose() * sigma_per_dT * (t * det);
  });
  if (incompatible) fu.noalias() -= Kua * Kaa.llt().solve(fa);
  return fu;
}

}  // namespace egm::fe
