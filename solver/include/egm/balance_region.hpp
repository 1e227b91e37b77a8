#pragma once
// A balance region on the bushing's back: the area inside a seal's contour,
// drawn by the designer (seed Figs. 1.2(b), 2.16; docs/model.md §11). The
// pressure behind it (HP: the delivery pressure; LP: Balance's LP pressure)
// pushes the bushing towards the gears with the force p A at the region's
// centroid, and loads the FE model's back panels over exactly that region.
#include <string>

#include "egm/gear.hpp"
#include "egm/types.hpp"

namespace egm {

// Why `region` cannot be a balance region on the back of a bushing with this
// outline over this gear pair, or "" if it can: it must be a simple polygon
// of at least 3 vertices, lie inside the outline and keep clear of both
// gears' bores.
std::string balance_region_error(const Polygon& region, const Polygon& outline, const GearPair& pair);

// The area two polygons share (m^2; 0 if either is empty).
double overlap_area_m2(const Polygon& a, const Polygon& b);

// The part of a polygon inside an axis-aligned box: its area (m^2) and the
// first moments about the origin (m^3), exact (Sutherland-Hodgman clipping;
// the polygon may be non-convex, the box is convex).
struct ClippedArea {
  double area_m2 = 0, moment_x_m3 = 0, moment_y_m3 = 0;
};
ClippedArea clipped_to_box(const Polygon& region, const Bounds& box);

}  // namespace egm
