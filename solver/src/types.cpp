#include "egm/types.hpp"

#include <algorithm>

namespace egm {

Bounds Polygon::bounds() const {
  Bounds b{1e300, -1e300, 1e300, -1e300};
  for (Vec2 v : pts) {
    b.xmin = std::min(b.xmin, v.x); b.xmax = std::max(b.xmax, v.x);
    b.ymin = std::min(b.ymin, v.y); b.ymax = std::max(b.ymax, v.y);
  }
  return b;
}

double Polygon::signed_area() const {
  double a = 0;
  const std::size_t n = pts.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& p = pts[i];
    const Vec2& q = pts[(i + 1) % n];
    a += p.x * q.y - q.x * p.y;
  }
  return 0.5 * a;
}

Vec2 Polygon::centroid() const {
  double a = 0, cx = 0, cy = 0;
  const std::size_t n = pts.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& p = pts[i];
    const Vec2& q = pts[(i + 1) % n];
    const double c = p.x * q.y - q.x * p.y;
    a += c;
    cx += (p.x + q.x) * c;
    cy += (p.y + q.y) * c;
  }
  if (a == 0) return n ? pts[0] : Vec2{};
  return {cx / (3 * a), cy / (3 * a)};
}

bool Polygon::contains(Vec2 p) const {
  bool in = false;
  const std::size_t n = pts.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const Vec2& a = pts[i];
    const Vec2& b = pts[j];
    if ((a.y > p.y) != (b.y > p.y) &&
        p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x)
      in = !in;
  }
  return in;
}

}  // namespace egm
