#include "egm/gear.hpp"

#include <algorithm>
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#include <boost/geometry/geometries/multi_polygon.hpp>
#include <cmath>
#include <stdexcept>

namespace egm {

double involute(double a) { return std::tan(a) - a; }

Gear::Gear(const GearSpec& s)
    : z_(s.teeth), m_(s.module_m), alpha_(s.pressure_angle_rad), x_(s.profile_shift) {
  rp_ = 0.5 * m_ * z_;
  rb_ = rp_ * std::cos(alpha_);
  ra_ = rp_ + m_ * (s.addendum_coeff + x_);
  rf_ = rp_ - m_ * (s.dedendum_coeff - x_);
  rs_ = s.bore_radius_m;
  inv_alpha_ = involute(alpha_);
  // Half tooth thickness angle at the pitch circle: s_p / (2 r_p),
  // s_p = m (pi/2 + 2 x tan alpha).
  half_pitch_thickness_ = m_ * (0.5 * kPi + 2 * x_ * std::tan(alpha_)) / (2 * rp_);
}

double Gear::half_thickness_angle(double r) const {
  const double rr = std::max(r, rb_);
  const double ar = std::acos(std::min(1.0, rb_ / rr));
  return half_pitch_thickness_ + inv_alpha_ - involute(ar);
}

bool Gear::is_material(double r, double theta) const {
  if (r <= rf_) return true;
  if (r > ra_) return false;
  const double pitch = pitch_angle();
  // angular distance to the nearest tooth centre
  double t = wrap_2pi(theta);
  t = std::fmod(t + 0.5 * pitch, pitch) - 0.5 * pitch;
  return std::abs(t) <= half_thickness_angle(r);
}

int Gear::space_index(double theta) const {
  const int k = static_cast<int>(std::floor(wrap_2pi(theta) / pitch_angle()));
  return std::clamp(k, 0, z_ - 1);
}

namespace {
std::vector<double> flank_radii(double r0, double r1, int n) {
  std::vector<double> r(n + 1);
  for (int i = 0; i <= n; ++i) r[i] = r0 + (r1 - r0) * i / n;
  return r;
}
Vec2 polar(double r, double t) { return {r * std::cos(t), r * std::sin(t)}; }
void arc(std::vector<Vec2>& out, double r, double t0, double t1, double max_step) {
  const int n = std::max(1, static_cast<int>(std::ceil(std::abs(t1 - t0) / max_step)));
  for (int i = 1; i < n; ++i) out.push_back(polar(r, t0 + (t1 - t0) * i / n));
}
}  // namespace

Polygon Gear::tooth_space_polygon(int k, int n) const {
  const double tk = k * pitch_angle(), tk1 = (k + 1) * pitch_angle();
  const auto radii = flank_radii(rf_, ra_, n);
  const double step = pitch_angle() / (2.0 * n);
  Polygon p;
  // flank of tooth k, from tip down to root
  for (auto it = radii.rbegin(); it != radii.rend(); ++it)
    p.pts.push_back(polar(*it, tk + half_thickness_angle(*it)));
  arc(p.pts, rf_, tk + half_thickness_angle(rf_), tk1 - half_thickness_angle(rf_), step);
  // flank of tooth k+1, root to tip
  for (double r : radii) p.pts.push_back(polar(r, tk1 - half_thickness_angle(r)));
  arc(p.pts, ra_, tk1 - half_thickness_angle(ra_), tk + half_thickness_angle(ra_), step);
  if (p.signed_area() < 0) std::reverse(p.pts.begin(), p.pts.end());
  return p;
}

Polygon Gear::outline_polygon(int n) const {
  const auto radii = flank_radii(rf_, ra_, n);
  const double step = pitch_angle() / (2.0 * n);
  Polygon p;
  for (int k = 0; k < z_; ++k) {
    const double tk = k * pitch_angle();
    for (double r : radii) p.pts.push_back(polar(r, tk - half_thickness_angle(r)));
    arc(p.pts, ra_, tk - half_thickness_angle(ra_), tk + half_thickness_angle(ra_), step);
    for (auto it = radii.rbegin(); it != radii.rend(); ++it)
      p.pts.push_back(polar(*it, tk + half_thickness_angle(*it)));
    arc(p.pts, rf_, tk + half_thickness_angle(rf_), tk + pitch_angle() - half_thickness_angle(rf_), step);
  }
  return p;
}

double working_centre_distance(const GearSpec& s) {
  const double a = s.pressure_angle_rad;
  const double inv_w = involute(a) + 2 * std::tan(a) * s.profile_shift / s.teeth;
  // Solve inv(aw) = inv_w by Newton: d inv / d a = tan^2 a.
  double aw = a;
  for (int i = 0; i < 50; ++i) {
    const double f = involute(aw) - inv_w;
    aw -= f / std::pow(std::tan(aw), 2);
  }
  return s.module_m * s.teeth * std::cos(a) / std::cos(aw);
}

GearPair::GearPair(const GearSpec& spec)
    : spec_(spec), gear_(spec), d_(spec.centre_distance_m > 0 ? spec.centre_distance_m
                                                             : working_centre_distance(spec)),
      s_(spec.rotation_sign >= 0 ? 1 : -1) {}

double GearPair::frame_angle(int g, double phi) const {
  if (g == 0) return s_ * phi;
  // A tooth space of the driven gear faces the drive gear's tooth 0 at phi = 0.
  return kPi - gear_.pitch_angle() / 2 - s_ * phi;
}

Vec2 GearPair::to_bushing(int g, double phi, Vec2 p) const {
  return rotate(p, frame_angle(g, phi)) + centre(g);
}
Vec2 GearPair::to_gear(int g, double phi, Vec2 p) const {
  return rotate(p - centre(g), -frame_angle(g, phi));
}

double GearPair::travel_angle(int g, double phi, double theta_gear) const {
  const double ab = theta_gear + frame_angle(g, phi);
  return g == 0 ? wrap_2pi(s_ * ab) : wrap_2pi(s_ * (kPi - ab));
}

namespace bg = boost::geometry;
using BPoint = bg::model::d2::point_xy<double>;
using BPoly = bg::model::polygon<BPoint>;
using BMulti = bg::model::multi_polygon<BPoly>;

static BPoly to_boost(const Polygon& p) {
  BPoly out;
  for (const Vec2& v : p.pts) out.outer().push_back(BPoint(v.x, v.y));
  out.outer().push_back(BPoint(p.pts.front().x, p.pts.front().y));
  bg::correct(out);
  return out;
}

std::vector<GearPair::SpaceVolume> GearPair::tooth_space_areas(int g, double phi, int n) const {
  const int other = 1 - g;
  Polygon mate = gear_.outline_polygon(n);
  for (Vec2& v : mate.pts) v = to_bushing(other, phi, v);
  const BPoly bmate = to_boost(mate);
  std::vector<SpaceVolume> out;
  out.reserve(gear_.teeth());
  for (int k = 0; k < gear_.teeth(); ++k) {
    Polygon sp = gear_.tooth_space_polygon(k, n);
    for (Vec2& v : sp.pts) v = to_bushing(g, phi, v);
    const BPoly bsp = to_boost(sp);
    // Only spaces near the mesh can meet the mating gear.
    const Vec2 c = sp.centroid();
    if ((c - centre(other)).norm() > gear_.tip_radius() + (gear_.tip_radius() - gear_.root_radius()) + 1e-9) {
      out.push_back({sp.area(), c});
      continue;
    }
    BMulti diff;
    bg::difference(bsp, bmate, diff);
    const double a = bg::area(diff);
    BPoint cen(c.x, c.y);
    if (a > 0) bg::centroid(diff, cen);
    out.push_back({a, {cen.x(), cen.y()}});
  }
  return out;
}

}  // namespace egm

#include "egm/gap.hpp"

namespace egm {

FaceAreas exact_face_areas(const Design& d, const GearPair& pair, int gear, double phi) {
  const Gear& g = pair.gear();
  Polygon m = g.outline_polygon(400);
  for (Vec2& v : m.pts) v = pair.to_bushing(gear, phi, v);
  Polygon bore;
  const int nb = 4000;
  for (int k = 0; k < nb; ++k) {
    const double a = 2 * kPi * k / nb;
    bore.pts.push_back(pair.centre(gear) + Vec2{g.bore_radius() * std::cos(a), g.bore_radius() * std::sin(a)});
  }
  BMulti face;
  bg::difference(to_boost(m), to_boost(bore), face);
  FaceAreas A;
  A.annulus = kPi * (g.tip_radius() * g.tip_radius() - g.bore_radius() * g.bore_radius());
  const double material = bg::area(face);
  A.tooth_spaces = A.annulus - material;
  BMulti grooves;
  for (const Groove& gr : d.bushing.grooves) {
    BMulti u;
    bg::union_(grooves, to_boost(gr.polygon_m), u);
    grooves = u;
  }
  BMulti cut;
  bg::intersection(face, grooves, cut);
  A.grooved = bg::area(cut);
  A.film = material - A.grooved;
  return A;
}

double GearPair::displacement_m3() const {
  const double R = gear_.tip_radius();
  const double pb = 2 * kPi * gear_.base_radius() / gear_.teeth();
  return 2 * kPi * spec_.face_width_m * (R * R - 0.25 * d_ * d_ - pb * pb / 12.0);
}

double GearPair::contact_ratio() const {
  const double R = gear_.tip_radius(), rb = gear_.base_radius();
  const double aw = std::acos(std::min(1.0, 2 * rb / d_));
  const double pb = 2 * kPi * rb / gear_.teeth();
  return (2 * std::sqrt(R * R - rb * rb) - d_ * std::sin(aw)) / pb;
}

}  // namespace egm
