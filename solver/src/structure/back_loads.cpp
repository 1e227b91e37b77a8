// The balance areas' loads on the bushing's back panels (egm/structure.hpp).
#include <cmath>
#include <limits>

#include "egm/balance_region.hpp"
#include "egm/structure.hpp"

namespace egm {

namespace {

int nearest_panel(const PanelGrid& B, Vec2 p) {
  int best = 0;
  double d = std::numeric_limits<double>::infinity();
  for (int k = 0; k < B.panels(); ++k)
    if ((B.centre_m[k] - p).norm() < d) {
      d = (B.centre_m[k] - p).norm();
      best = k;
    }
  return best;
}

}  // namespace

Eigen::VectorXd region_panel_load(const PanelGrid& B, const Polygon& region) {
  Eigen::VectorXd load = Eigen::VectorXd::Zero(B.panels());
  if (B.panels() == 0) return load;
  const double s = B.panel_size_m;
  for (int j = 0; j < B.ny; ++j)
    for (int i = 0; i < B.nx; ++i) {
      const Bounds slot{B.origin_m.x + i * s, B.origin_m.x + (i + 1) * s, B.origin_m.y + j * s, B.origin_m.y + (j + 1) * s};
      const ClippedArea c = clipped_to_box(region, slot);
      if (!(c.area_m2 > 0)) continue;
      int id = B.index[static_cast<std::size_t>(j) * B.nx + i];
      if (id < 0) id = nearest_panel(B, {c.moment_x_m3 / c.area_m2, c.moment_y_m3 / c.area_m2});  // (a sliver of the mesh's edge)
      load[id] += c.area_m2;
    }
  for (int k = 0; k < B.panels(); ++k) load[k] /= B.area_m2[k];
  return load;
}

Eigen::VectorXd disk_panel_load(const PanelGrid& B, double area_m2, Vec2 point_m) {
  Eigen::VectorXd load = Eigen::VectorXd::Zero(B.panels());
  if (!(area_m2 > 0)) return load;
  const double r = std::sqrt(area_m2 / kPi);
  double a = 0;
  for (int k = 0; k < B.panels(); ++k)
    if ((B.centre_m[k] - point_m).norm() <= r) {
      load[k] = 1;
      a += B.area_m2[k];
    }
  if (a > 0) load *= area_m2 / a;  // the loaded panels' area is A exactly
  return load;
}

}  // namespace egm
