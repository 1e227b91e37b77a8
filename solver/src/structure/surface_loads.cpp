// Consistent nodal loads of pressures on a mesh's face or back (fe.hpp,
// docs/model.md §9).
#include <algorithm>
#include <cmath>

#include "structure/fe.hpp"

namespace egm::fe {

namespace {

// Gauss-Legendre points and weights on [-1, 1] (Newton on P_q).
void gauss_legendre(int q, std::vector<double>& x, std::vector<double>& w) {
  x.assign(q, 0);
  w.assign(q, 0);
  for (int i = 0; i < q; ++i) {
    double z = std::cos(kPi * (i + 0.75) / (q + 0.5)), dp = 1;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1, p1 = z;
      for (int k = 2; k <= q; ++k) {
        const double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      if (q == 1) { p1 = z; p0 = 1; }
      dp = q * (z * p1 - p0) / (z * z - 1);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-15) break;
    }
    x[i] = z;
    w[i] = 2 / ((1 - z * z) * dp * dp);
  }
}

}  // namespace

std::array<double, 4> cell_load_weights(const ExtrudedMesh& m, int c) {
  static const double g = 1.0 / std::sqrt(3.0);
  constexpr double s[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  std::array<Vec2, 4> x;
  for (int a = 0; a < 4; ++a) x[a] = m.plane_xy[m.cell_nodes[c][a]];
  std::array<double, 4> w{0, 0, 0, 0};
  for (double xi : {-g, g})
    for (double eta : {-g, g}) {
      Vec2 dxi{0, 0}, deta{0, 0};
      double N[4];
      for (int a = 0; a < 4; ++a) {
        N[a] = 0.25 * (1 + s[a][0] * xi) * (1 + s[a][1] * eta);
        dxi = dxi + x[a] * (0.25 * s[a][0] * (1 + s[a][1] * eta));
        deta = deta + x[a] * (0.25 * s[a][1] * (1 + s[a][0] * xi));
      }
      const double det = dxi.x * deta.y - dxi.y * deta.x;
      for (int a = 0; a < 4; ++a) w[a] += N[a] * det;
    }
  return w;
}

Eigen::VectorXd pressure_load(const ExtrudedMesh& m, bool on_back, const std::function<double(Vec2)>& p, int q,
                              int sub) {
  sub = std::max(1, sub);
  std::vector<double> gx, gw;
  gauss_legendre(std::max(1, q), gx, gw);
  constexpr double s[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  const int k = on_back ? m.layers() : 0;
  const double sign = on_back ? -1.0 : 1.0;
  Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * static_cast<Eigen::Index>(m.nodes()));
  for (int c = 0; c < m.cells(); ++c) {
    std::array<Vec2, 4> x;
    for (int a = 0; a < 4; ++a) x[a] = m.plane_xy[m.cell_nodes[c][a]];
    for (int si = 0; si < sub; ++si)
    for (int sj = 0; sj < sub; ++sj)
    for (std::size_t i = 0; i < gx.size(); ++i)
      for (std::size_t j = 0; j < gx.size(); ++j) {
        const double xi = -1 + (2 * si + 1 + gx[i]) / sub, eta = -1 + (2 * sj + 1 + gx[j]) / sub;
        Vec2 dxi{0, 0}, deta{0, 0}, pos{0, 0};
        double N[4];
        for (int a = 0; a < 4; ++a) {
          N[a] = 0.25 * (1 + s[a][0] * xi) * (1 + s[a][1] * eta);
          pos = pos + x[a] * N[a];
          dxi = dxi + x[a] * (0.25 * s[a][0] * (1 + s[a][1] * eta));
          deta = deta + x[a] * (0.25 * s[a][1] * (1 + s[a][0] * xi));
        }
        const double det = dxi.x * deta.y - dxi.y * deta.x;
        const double pv = p(pos) * det * gw[i] * gw[j] * sign / (sub * sub);
        if (pv == 0) continue;
        for (int a = 0; a < 4; ++a) f[3 * m.node(m.cell_nodes[c][a], k) + 2] += N[a] * pv;
      }
  }
  return f;
}

}  // namespace egm::fe
