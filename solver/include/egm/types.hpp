#pragma once
// Small value types shared by every sub-model. SI units throughout.
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

namespace egm {

inline constexpr double kPi = std::numbers::pi;

struct Vec2 {
  double x = 0, y = 0;
  Vec2 operator+(Vec2 o) const { return {x + o.x, y + o.y}; }
  Vec2 operator-(Vec2 o) const { return {x - o.x, y - o.y}; }
  Vec2 operator*(double s) const { return {x * s, y * s}; }
  double norm() const { return std::hypot(x, y); }
};

inline Vec2 rotate(Vec2 p, double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  return {c * p.x - s * p.y, s * p.x + c * p.y};
}

// A simple polygon (no self-intersection), vertices in order, not closed
// (the last vertex joins the first).
// An axis-aligned bounding box.
struct Bounds {
  double xmin, xmax, ymin, ymax;
  bool contains(Vec2 p) const { return p.x >= xmin && p.x <= xmax && p.y >= ymin && p.y <= ymax; }
};

struct Polygon {
  std::vector<Vec2> pts;
  Bounds bounds() const;               // of the vertices (a quick reject before contains)
  double signed_area() const;          // > 0 counter-clockwise
  double area() const { return std::abs(signed_area()); }
  Vec2 centroid() const;
  bool contains(Vec2 p) const;         // even-odd rule
};

// A polygon's point-in-polygon test with its edges bucketed by y: a point
// tests only the edges whose y-range meets its bucket, the same even-odd
// crossings as Polygon::contains, with the same arithmetic (the same result,
// bit for bit). For polygons tested at many points (the 360-vertex bushing
// outline at every cell corner and bisection point of each step's grid).
class PolygonIndex {
 public:
  PolygonIndex() = default;
  explicit PolygonIndex(const Polygon& p);
  bool contains(Vec2 p) const;
 private:
  int bin(double y) const;
  const Polygon* poly_ = nullptr;
  double ymin_ = 0, ymax_ = 0, inv_dy_ = 0;
  int bins_ = 0;
  std::vector<int> start_;               // bucket b's edges: edges_[start_[b] .. start_[b + 1])
  std::vector<std::array<int, 2>> edges_;  // (i, j): a = pts[i], b = pts[j] as in Polygon::contains
};

// Angle wrapped into [0, 2 pi).
inline double wrap_2pi(double a) {
  a = std::fmod(a, 2 * kPi);
  return a < 0 ? a + 2 * kPi : a;
}
// Angle wrapped into (-pi, pi].
inline double wrap_pi(double a) {
  a = wrap_2pi(a);
  return a > kPi ? a - 2 * kPi : a;
}

}  // namespace egm
