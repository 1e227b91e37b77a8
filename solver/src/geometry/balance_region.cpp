// Balance regions on the bushing's back (egm/balance_region.hpp): their
// checks, their overlap, and their clipping to a panel's box.
#include "egm/balance_region.hpp"

#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#include <boost/geometry/geometries/multi_polygon.hpp>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace egm {

namespace {

namespace bg = boost::geometry;
using BPoint = bg::model::d2::point_xy<double>;
using BPoly = bg::model::polygon<BPoint>;
using BMulti = bg::model::multi_polygon<BPoly>;

BPoly to_boost(const Polygon& p) {
  BPoly out;
  for (Vec2 v : p.pts) bg::append(out.outer(), BPoint(v.x, v.y));
  bg::correct(out);  // orientation and closure as Boost.Geometry wants them
  return out;
}

double distance_to_segment(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double l2 = ab.x * ab.x + ab.y * ab.y;
  const double t = l2 > 0 ? std::clamp(((p.x - a.x) * ab.x + (p.y - a.y) * ab.y) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + ab * t)).norm();
}

// The region's closest approach to point c (0 if c is inside it).
double distance_to_region(const Polygon& region, Vec2 c) {
  if (region.contains(c)) return 0;
  double d = std::numeric_limits<double>::infinity();
  const std::size_t n = region.pts.size();
  for (std::size_t i = 0; i < n; ++i) d = std::min(d, distance_to_segment(c, region.pts[i], region.pts[(i + 1) % n]));
  return d;
}

// One Sutherland-Hodgman pass: the part of poly on the side of the line
// where inside(v) holds; cut(a, b) is where edge a-b crosses the line.
template <class Inside, class Cut>
std::vector<Vec2> clip(const std::vector<Vec2>& poly, Inside inside, Cut cut) {
  std::vector<Vec2> out;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2 a = poly[i], b = poly[(i + 1) % poly.size()];
    if (inside(a)) out.push_back(a);
    if (inside(a) != inside(b)) out.push_back(cut(a, b));
  }
  return out;
}

}  // namespace

std::string balance_region_error(const Polygon& region, const Polygon& outline, const GearPair& pair) {
  if (region.pts.size() < 3) return "expected a polygon of at least 3 vertices";
  const BPoly p = to_boost(region);
  if (bg::intersects(p)) return "expected a simple polygon: two of its edges cross";
  if (std::string why; !bg::is_valid(p, why) || !(region.area() > 0)) return "expected a simple polygon: " + why;
  for (Vec2 v : region.pts)
    if (!outline.contains(v)) {
      std::ostringstream os;
      os << "vertex (" << v.x * 1e3 << ", " << v.y * 1e3 << ") mm lies outside the bushing outline";
      return os.str();
    }
  if (!bg::within(to_boost(region), to_boost(outline)))
    return "the region crosses the bushing outline";
  const double bore_m = pair.gear().bore_radius();
  for (int g = 0; g < 2; ++g)
    if (distance_to_region(region, pair.centre(g)) <= bore_m) {
      std::ostringstream os;
      os << "the region meets the " << (g == 0 ? "drive" : "driven") << " gear's bore (radius "
         << bore_m * 1e3 << " mm about (" << pair.centre(g).x * 1e3 << ", " << pair.centre(g).y * 1e3
         << ") mm)";
      return os.str();
    }
  return "";
}

double overlap_area_m2(const Polygon& a, const Polygon& b) {
  if (a.pts.size() < 3 || b.pts.size() < 3) return 0;
  BMulti both;
  bg::intersection(to_boost(a), to_boost(b), both);
  return bg::area(both);
}

ClippedArea clipped_to_box(const Polygon& region, const Bounds& box) {
  std::vector<Vec2> p = region.pts;
  auto at_x = [](double x) { return [x](Vec2 a, Vec2 b) { return Vec2{x, a.y + (b.y - a.y) * (x - a.x) / (b.x - a.x)}; }; };
  auto at_y = [](double y) { return [y](Vec2 a, Vec2 b) { return Vec2{a.x + (b.x - a.x) * (y - a.y) / (b.y - a.y), y}; }; };
  p = clip(p, [&](Vec2 v) { return v.x >= box.xmin; }, at_x(box.xmin));
  p = clip(p, [&](Vec2 v) { return v.x <= box.xmax; }, at_x(box.xmax));
  p = clip(p, [&](Vec2 v) { return v.y >= box.ymin; }, at_y(box.ymin));
  p = clip(p, [&](Vec2 v) { return v.y <= box.ymax; }, at_y(box.ymax));
  ClippedArea c;
  for (std::size_t i = 0; i < p.size(); ++i) {  // the shoelace sums
    const Vec2 a = p[i], b = p[(i + 1) % p.size()];
    const double cr = a.x * b.y - b.x * a.y;
    c.area_m2 += cr / 2;
    c.moment_x_m3 += (a.x + b.x) * cr / 6;
    c.moment_y_m3 += (a.y + b.y) * cr / 6;
  }
  if (c.area_m2 < 0) c = {-c.area_m2, -c.moment_x_m3, -c.moment_y_m3};
  return c;
}

}  // namespace egm
