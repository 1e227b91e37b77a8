#pragma once
// The lateral gap of one gear at one shaft angle: a structured polar grid in
// the gear frame (r_s < r < R, full circle, periodic), each cell film or a
// Dirichlet patch (tooth space, relief groove, uncovered); the boundary
// pressures of the patches (docs/model.md §6); the film thickness (§2).
#include <cmath>
#include <string>
#include <vector>

#include "egm/design.hpp"
#include "egm/gear.hpp"
#include "egm/structured_grid.hpp"

namespace egm {

// Resolution of the gap grid. Each refinement level doubles both counts (4x cells).
struct GridOptions {
  int cells_per_pitch = 32;   // theta cells per tooth pitch (2 pi / z)
  int radial_cells = 24;      // r cells from bore to tip
  int refine = 0;             // 0 = default resolution
  // The refinement levels the grid supports (level 4: 256x the default cells).
  static constexpr int kMaxRefine = 4;
  int n_theta(int teeth) const { return teeth * (cells_per_pitch << refine); }
  int n_r() const { return radial_cells << refine; }
  // refine in [0, kMaxRefine] and positive cell counts; else false, with the
  // reason in *error ("refine: expected an integer in [0, 4]") if error.
  bool IsValid(std::string* error) const {
    if (refine < 0 || refine > kMaxRefine) {
      if (error) *error = "refine: expected an integer in [0, " + std::to_string(kMaxRefine) + "]";
      return false;
    }
    if (cells_per_pitch < 1 || radial_cells < 1) {
      if (error) *error = "cells_per_pitch and radial_cells must be >= 1";
      return false;
    }
    return true;
  }
};

enum class PatchKind { Drain, Tip, ToothSpace, Groove, Uncovered };

struct Patch {
  std::string name;          // "drain", "tip", "space_3", "groove:HP relief", "uncovered"
  PatchKind kind;
  int index = 0;             // tooth space k or groove g
};

struct GapGrid {
  int gear = 0;              // 0 drive, 1 driven
  double phi_rad = 0;        // shaft angle
  StructuredGrid grid;       // polar, gear frame
  Vec2 centre_m;             // gear centre, bushing frame
  double frame_angle_rad = 0;  // gear frame -> bushing frame rotation
  Vec2 to_bushing(Vec2 p_gear) const { return rotate(p_gear, frame_angle_rad) + centre_m; }
  std::vector<int> cell_patch;          // -1 = film, else patch id (Dirichlet cell)
  std::vector<Patch> patches;
  std::vector<Vec2> centre_bushing_m;   // cell centres in the bushing frame
  // Per cell and side (xi-, xi+, eta-, eta+), where the neighbour has another
  // label: the true boundary's position as a fraction of the distance between
  // the two centres (NaN elsewhere). See FilmProblem::boundary_fraction.
  std::vector<double> boundary_fraction;
  // Per cell: the area (m^2) of its part in the film (gear material, not
  // grooved, inside the bushing outline) and that part's centroid (bushing
  // frame), from the labels of the cell's corners and the boundary's crossings
  // of its edges (located by bisection; the boundary taken straight within a
  // cell, so the area is exact to O(cell^3) per cut cell). Patch cells next to
  // the film have a film part too (at their patch pressure, which the film
  // takes at the boundary). The loads of the film on the faces are integrated
  // with these areas: the tooth spaces' and grooves' loads are integrated over
  // their exact shapes (evaluate.cpp, external_face_load), and the cut-cell
  // areas (cut_strip_area) place the boundary only on the lines between cell
  // centres -- their film area is off by 0.1-0.2 % (1-2 mm^2 for Case 1B),
  // with a sign that changes with the grid, and that strip at tooth-space
  // pressure would be counted twice or not at all.
  std::vector<double> film_load_area_m2;
  std::vector<Vec2> film_load_centre_bushing_m;
  // For each tooth space k: bit 1 = touches an HP groove, bit 2 = an LP groove.
  std::vector<int> space_groove_mask;

  static constexpr int kFilm = -1;
  static constexpr int kDrain = 0;
  static constexpr int kTip = 1;
  int space_patch(int k) const { return 2 + k; }
  int groove_patch(int g) const { return 2 + teeth + g; }
  int uncovered_patch() const { return static_cast<int>(patches.size()) - 1; }
  int teeth = 0;

  int film_cells() const;
  // Area with that label (m^2), cut-cell corrected at film boundaries.
  double area_of(int patch_or_film) const;
  // Signed area moved into film cell c from its neighbour across `side` by the
  // located boundary (m^2).
  double cut_strip_area(int c, int side) const;
};

// Label of a gear-frame point of one gear at one shaft angle (gg's gear,
// angle and patch ids): tooth space, groove, uncovered or film. gg's grid is
// not used; the design and gg must outlive the classifier.
class GapClassifier {
 public:
  GapClassifier(const Design& d, const GearPair& pair, const GapGrid& gg);
  Vec2 to_bushing(Vec2 q) const { return Vec2{cf_ * q.x - sf_ * q.y, sf_ * q.x + cf_ * q.y} + gg_.centre_m; }
  // at (r, t), which is pb in the bushing frame; *groove_kind_mask (if given)
  // gets 1 (HP) or 2 (LP) for a tooth space under a groove
  int at(double r, double t, Vec2 pb, int* groove_kind_mask) const;
  int operator()(double r, double t) const {
    return at(r, t, to_bushing({r * std::cos(t), r * std::sin(t)}), nullptr);
  }

 private:
  const Gear& g_;
  const GapGrid& gg_;
  const std::vector<Groove>& grooves_;
  std::vector<Bounds> gbox_;
  PolygonIndex outline_;  // the outline's 360 edges, bucketed (a few edges a point)
  double cf_ = 1, sf_ = 0;
};

GapGrid build_gap_grid(const Design& d, const GearPair& pair, int gear, double phi_rad,
                       const GridOptions& opt);
// The same labels and boundary fractions on a polar grid `sub` of the gear
// frame (part of the face, not periodic, or any other resolution); the film
// load areas are left empty. For the mesh zone's local refinement (zoom.hpp).
GapGrid build_gap_subgrid(const Design& d, const GearPair& pair, int gear, double phi_rad,
                          const StructuredGrid& sub);

// Exact areas (m^2) of one gear's lateral face at a shaft angle, from the
// polygons (Boost.Geometry), for checking the grid: the face annulus
// r_s < r < R, its tooth spaces, the grooved part of the gear material, film.
struct FaceAreas { double annulus = 0, tooth_spaces = 0, grooved = 0, film = 0; };
FaceAreas exact_face_areas(const Design& d, const GearPair& pair, int gear, double phi_rad);

// Pressures of every patch (Pa, absolute) and of each tip face (the outer edge
// of film cells at r = R), interpolated between the two neighbouring spaces.
struct BoundaryPressures {
  std::vector<double> patch_pa;
  std::vector<double> tip_face_pa;     // per theta column; NaN where the outer cell is not film
};

// Pressure of tooth space k of gear g (docs/model.md §6): ramp model or table.
// groove_mask: bit 1 HP groove, bit 2 LP groove connected (meshing zone).
double tooth_space_pressure(const Design& d, const GearPair& pair, int gear, double phi_rad, int k,
                            int groove_mask, const OperatingCondition& op);

BoundaryPressures boundary_pressures(const Design& d, const GearPair& pair, const GapGrid& gg,
                                     const OperatingCondition& op);
// The tip face's pressure at gear-frame angle theta (Pa): linear across tooth
// k's tip from space k-1's pressure to space k's (space_pa per tooth space).
double tip_pressure(const GearPair& pair, const std::vector<double>& space_pa, double theta);

// Rigid position of the bushing (docs/model.md §0, Eq. 2.14): gaps at T0, T1, T2
// and their rates.
struct BushingState {
  double h0_m = 0, h1_m = 0, h2_m = 0;
  double dh0_m_per_s = 0, dh1_m_per_s = 0, dh2_m_per_s = 0;
  // Asymmetric machines only (Design::balance): the uniform gap between the
  // gears and the solid bearing (gap B) and its rate; unused otherwise.
  double hb_m = 0, dhb_m_per_s = 0;
};

// Plane through the three tracking points, evaluated at a bushing-frame point.
double rigid_gap(const BushingState& s, double d, double R, Vec2 p);
double rigid_gap_rate(const BushingState& s, double d, double R, Vec2 p);

// Gear-face shaping depth (m, recess > 0) at gear-frame angle theta of gear g,
// and its derivative d/dtheta (m/rad). docs/model.md §1: per pitch sector
// [theta_k - pi/z, theta_k + pi/z], a land over the trailing fraction `step`,
// then a linear recess to wedge_depth at the leading edge.
double shaping_depth(const Design& d, const GearPair& pair, int gear, double theta);
double shaping_slope(const Design& d, const GearPair& pair, int gear, double theta);

// Film thickness h (m) and its rate at fixed bushing points dh/dt (m/s) on
// every cell: rigid plane + shaping; the shaping moving past contributes
// -omega_g dh_shape/dtheta. omega > 0 is the shaft speed.
void film_thickness(const Design& d, const GearPair& pair, const GapGrid& gg, const BushingState& s,
                    double omega, std::vector<double>& h_m, std::vector<double>& dhdt_m_per_s);

}  // namespace egm
