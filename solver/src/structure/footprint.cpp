// A mesh's plane region (fe.hpp): inside, closest boundary point, convex corners.
#include <algorithm>
#include <cmath>
#include <limits>

#include "structure/fe.hpp"

namespace egm::fe {

namespace {

double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }

Vec2 closest_on_segment(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double l2 = dot(ab, ab);
  double t = l2 > 0 ? dot(p - a, ab) / l2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  return a + ab * t;
}

// Closest point so far, with exact-tie handling: equidistant candidates close
// to each other (a point on a symmetry axis facing a polygon vertex: the feet
// on the two edges) are averaged, so a symmetric footprint gives a symmetric
// mesh; distant ties (midway between two holes) keep the first.
struct Closest {
  double d2 = std::numeric_limits<double>::infinity();
  Vec2 sum{0, 0};
  int count = 0;
  void offer(Vec2 p, Vec2 q) {
    const double d = dot(q - p, q - p);
    const double tol = 1e-9 * d2;
    if (count == 0 || d < d2 - tol) { d2 = d; sum = q; count = 1; }
    else if (std::abs(d - d2) <= tol) {
      const double sep = (q - point()).norm();
      if (sep > 0 && sep < 0.2 * std::sqrt(d2)) { sum = sum + q; ++count; }  // near-coincident feet only
    }
  }
  Vec2 point() const { return sum * (1.0 / count); }
};

void closest_on_polygon(const Polygon& poly, Vec2 p, Closest& c) {
  const std::size_t n = poly.pts.size();
  for (std::size_t i = 0; i < n; ++i) c.offer(p, closest_on_segment(p, poly.pts[i], poly.pts[(i + 1) % n]));
}

void polygon_convex_corners(const Polygon& poly, bool hole, double min_turn, std::vector<Vec2>& out) {
  const std::size_t n = poly.pts.size();
  if (n < 3) return;
  const double orient = (poly.signed_area() > 0 ? 1.0 : -1.0) * (hole ? -1.0 : 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = poly.pts[(i + n - 1) % n], b = poly.pts[i], c = poly.pts[(i + 1) % n];
    const Vec2 e1 = b - a, e2 = c - b;
    if (e1.norm() == 0 || e2.norm() == 0) continue;
    const double cr = cross(e1, e2);
    const double turn = std::abs(std::atan2(cr, dot(e1, e2)));
    if (turn > min_turn && orient * cr > 0) out.push_back(b);
  }
}

}  // namespace

bool Footprint::contains(Vec2 p) const {
  for (const Polygon& o : outer)
    if (!o.contains(p)) return false;
  for (const Polygon& h : holes)
    if (h.contains(p)) return false;
  for (const Circle& c : hole_circles)
    if ((p - c.c).norm() < c.r) return false;
  return true;
}

namespace {
Closest closest(const Footprint& f, Vec2 p) {
  Closest c;
  for (const Polygon& o : f.outer) closest_on_polygon(o, p, c);
  for (const Polygon& h : f.holes) closest_on_polygon(h, p, c);
  for (const Circle& h : f.hole_circles) {
    const Vec2 v = p - h.c;
    const double l = v.norm();
    c.offer(p, l > 0 ? h.c + v * (h.r / l) : h.c + Vec2{h.r, 0});
  }
  return c;
}
}  // namespace

Vec2 Footprint::closest_boundary_point(Vec2 p) const {
  const Closest c = closest(*this, p);
  return c.count ? c.point() : p;
}

double Footprint::boundary_distance(Vec2 p) const { return std::sqrt(closest(*this, p).d2); }

std::vector<Vec2> Footprint::convex_corners(double min_turn_rad) const {
  std::vector<Vec2> out;
  for (const Polygon& o : outer) polygon_convex_corners(o, false, min_turn_rad, out);
  for (const Polygon& h : holes) polygon_convex_corners(h, true, min_turn_rad, out);
  return out;
}

}  // namespace egm::fe
