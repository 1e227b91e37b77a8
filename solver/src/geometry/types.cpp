#include "egm/types.hpp"

#include <algorithm>

namespace egm {

namespace {
// Does the edge a-b cross the ray from p towards +x? (the even-odd rule's test)
bool crosses(const Vec2& a, const Vec2& b, Vec2 p) {
  return (a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x;
}
}  // namespace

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

PolygonIndex::PolygonIndex(const Polygon& p) : poly_(&p) {
  const std::size_t n = p.pts.size();
  if (n == 0) return;
  const Bounds b = p.bounds();
  ymin_ = b.ymin;
  ymax_ = b.ymax;
  bins_ = std::max<int>(1, static_cast<int>(n / 2));
  inv_dy_ = ymax_ > ymin_ ? bins_ / (ymax_ - ymin_) : 0.0;
  std::vector<std::vector<std::array<int, 2>>> bucket(bins_);
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const double lo = std::min(p.pts[i].y, p.pts[j].y), hi = std::max(p.pts[i].y, p.pts[j].y);
    for (int k = bin(lo); k <= bin(hi); ++k) bucket[k].push_back({static_cast<int>(i), static_cast<int>(j)});
  }
  start_.assign(bins_ + 1, 0);
  for (int k = 0; k < bins_; ++k) {
    start_[k + 1] = start_[k] + static_cast<int>(bucket[k].size());
    edges_.insert(edges_.end(), bucket[k].begin(), bucket[k].end());
  }
}

// Monotone in y, so an edge whose y-range holds y is in y's bucket.
int PolygonIndex::bin(double y) const {
  const double t = (y - ymin_) * inv_dy_;
  return t <= 0 ? 0 : t >= bins_ ? bins_ - 1 : std::min(bins_ - 1, static_cast<int>(t));
}

bool PolygonIndex::contains(Vec2 p) const {
  // no edge has ymin <= p.y < ymax outside [ymin_, ymax_): no crossing
  if (!poly_ || !(p.y >= ymin_ && p.y < ymax_)) return false;
  const int k = bin(p.y);
  bool in = false;
  for (int e = start_[k]; e < start_[k + 1]; ++e)
    if (crosses(poly_->pts[edges_[e][0]], poly_->pts[edges_[e][1]], p)) in = !in;
  return in;
}

bool Polygon::contains(Vec2 p) const {
  bool in = false;
  const std::size_t n = pts.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    if (crosses(pts[i], pts[j], p)) in = !in;
  }
  return in;
}

}  // namespace egm
