#pragma once
// Involute spur gear pair with profile shift (docs/model.md §1, seed §2.1.4).
// Gear frame: origin at the gear centre; tooth k is centred at angle 2 pi k / z,
// tooth space k between teeth k and k+1, centred at (2k+1) pi / z.
// Bushing frame (docs/model.md §0): drive gear centre at (0,0), driven at (d,0).
#include <vector>

#include "egm/design.hpp"
#include "egm/types.hpp"

namespace egm {

class Gear {
 public:
  explicit Gear(const GearSpec& spec);

  int teeth() const { return z_; }
  double pitch_radius() const { return rp_; }
  double base_radius() const { return rb_; }
  double tip_radius() const { return ra_; }
  double root_radius() const { return rf_; }
  double bore_radius() const { return rs_; }
  double pitch_angle() const { return 2 * kPi / z_; }

  // Angular half-thickness of a tooth at radius r (rad): involute above the
  // base circle, radial flank (continued at the base-circle value) below it.
  // Undercut and the root fillet are not modelled (documented simplification).
  double half_thickness_angle(double r) const;
  // True if (r, theta) in the gear frame is gear material (body or tooth).
  bool is_material(double r, double theta) const;
  // Index of the tooth space containing angle theta (gear frame), 0..z-1.
  int space_index(double theta) const;
  // Outline of tooth space k (gear frame, counter-clockwise): root arc, flank
  // of tooth k+1, tip arc, flank of tooth k. n points per flank.
  Polygon tooth_space_polygon(int k, int n_per_flank = 24) const;
  // Outline of the whole gear (teeth and body), gear frame.
  Polygon outline_polygon(int n_per_flank = 24) const;

 private:
  int z_;
  double m_, alpha_, x_, rp_, rb_, ra_, rf_, rs_, inv_alpha_, half_pitch_thickness_;
};

double involute(double a);

// The pair as mounted in the bushing frame at shaft angle phi.
class GearPair {
 public:
  explicit GearPair(const GearSpec& spec);

  const Gear& gear() const { return gear_; }
  double centre_distance() const { return d_; }
  int rotation_sign() const { return s_; }
  // gear 0 = drive, 1 = driven.
  Vec2 centre(int g) const { return g == 0 ? Vec2{0, 0} : Vec2{d_, 0}; }
  // Rotation of gear g's frame relative to the bushing frame at shaft angle phi (rad).
  double frame_angle(int g, double phi) const;
  // Angular velocity of gear g (rad/s) for shaft speed omega > 0.
  double angular_velocity(int g, double omega) const { return (g == 0 ? s_ : -s_) * omega; }
  Vec2 to_bushing(int g, double phi, Vec2 p_gear) const;
  Vec2 to_gear(int g, double phi, Vec2 p_bushing) const;
  // Travel angle of a point at gear-frame angle theta (docs/model.md §6,
  // ToothSpacePressureModel): 0 on the line of centres, suction side, growing
  // in the direction of rotation.
  double travel_angle(int g, double phi, double theta_gear) const;

  // Area (m^2) and centroid (bushing frame) of every tooth space of gear g at
  // shaft angle phi, the mating gear's teeth removed where they intrude (the
  // meshing zone); seed Fig. 2.6. Index k = tooth space k of gear g.
  struct SpaceVolume { double area_m2; Vec2 centroid_m; };
  std::vector<SpaceVolume> tooth_space_areas(int g, double phi, int n_per_flank = 24) const;

  // Theoretical displacement per revolution (m^3):
  // V = 2 pi b (R^2 - (d/2)^2 - p_b^2 / 12), p_b = 2 pi r_b / z (Ivantysyn).
  double displacement_m3() const;
  // Transverse contact ratio; < 1 means the pair cannot mesh continuously.
  double contact_ratio() const;

 private:
  GearSpec spec_;
  Gear gear_;
  double d_;
  int s_;
};

// Standard working centre distance for equal gears with profile shift x
// (inv alpha_w = inv alpha + 2 tan(alpha) (2x) / (2z)).
double working_centre_distance(const GearSpec& spec);

}  // namespace egm
