#include "egm/structured_grid.hpp"

#include <cmath>

namespace egm {

StructuredGrid StructuredGrid::cartesian(double x0, double x1, int nx, double y0, double y1, int ny,
                                         bool periodic_y) {
  StructuredGrid g;
  g.coords = Coords::Cartesian;
  g.xi_faces.resize(nx + 1);
  for (int i = 0; i <= nx; ++i) g.xi_faces[i] = x0 + (x1 - x0) * i / nx;
  g.eta0 = y0;
  g.eta1 = y1;
  g.n_eta = ny;
  g.periodic_eta = periodic_y;
  return g;
}

StructuredGrid StructuredGrid::polar(double r0, double r1, int nr, double t0, double t1, int nt,
                                     bool periodic_theta) {
  StructuredGrid g = cartesian(r0, r1, nr, t0, t1, nt, periodic_theta);
  g.coords = Coords::Polar;
  return g;
}

double cut_strip_area(const StructuredGrid& g, int c, int side, double f) {
  const int i = c % g.n_xi();
  if (side < 2) {
    const int in = side == 0 ? i - 1 : i + 1;
    const double dist = (in >= 0 && in < g.n_xi()) ? std::abs(g.xi_c(in) - g.xi_c(i)) : 0.5 * g.d_xi(i);
    const double face = 0.5 * g.d_xi(i) / dist;
    return (f - face) * dist * g.xi_face_length(side == 0 ? i : i + 1);
  }
  return (f - 0.5) * g.eta_spacing(i) * g.eta_face_length(i);
}

}  // namespace egm
