// Gear-pair geometry and the gap grid.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>

#include "egm/design_io.hpp"
#include "egm/fixed_gap.hpp"
#include "egm/film.hpp"
#include "egm/gap.hpp"
#include "egm/gear.hpp"

using namespace egm;

namespace {
const std::string kDesigns = std::string(EGM_SOURCE_DIR) + "/designs/";
Design load(const char* c) { return load_design(kDesigns + c + ".toml"); }
}  // namespace

// Theoretical displacement from the geometry, V = 2 pi b (R^2 - (d/2)^2 - p_b^2/12)
// (Ivantysyn & Ivantysynova), against each design's stated value (seed Table 1.1).
// Our face widths and profile shifts were chosen to match the stated values
// (docs/reference_cases.md); each tolerance is ~2.5x what that choice leaves
// (measured -1.8e-4, -1.6e-3, -1.0e-3, -9.5e-4 of the stated displacement).
TEST(Geometry, DisplacementMatchesStated) {
  const std::pair<const char*, double> cases[] = {{"case1a", 5e-4}, {"case1b", 4e-3}, {"case2", 2.5e-3}, {"case3", 2.5e-3}};
  for (const auto& [c, rel_tol] : cases) {
    const Design d = load(c);
    const GearPair pair(d.gears);
    EXPECT_NEAR(pair.displacement_m3() / d.stated_displacement_m3, 1.0, rel_tol) << c;
  }
}

// Involute tooth: half thickness at the pitch circle is s_p/(2 r_p) with
// s_p = m (pi/2 + 2 x tan alpha); the involute function inv(a) = tan a - a.
TEST(Geometry, InvoluteToothThickness) {
  Design d = load("case1b");
  const Gear g(d.gears);
  EXPECT_NEAR(g.half_thickness_angle(g.pitch_radius()), kPi / (2 * g.teeth()), 1e-12);
  // at the base circle: psi = pi/(2z) + inv(alpha)
  EXPECT_NEAR(g.half_thickness_angle(g.base_radius()), kPi / 24 + involute(20 * kPi / 180), 1e-12);
  // thinner towards the tip
  EXPECT_LT(g.half_thickness_angle(g.tip_radius()), g.half_thickness_angle(g.pitch_radius()));
  // profile shift thickens the tooth at the pitch circle by 2 x m tan(alpha)
  d.gears.profile_shift = 0.3;
  const Gear gs(d.gears);
  EXPECT_NEAR(gs.half_thickness_angle(gs.pitch_radius()) * 2 * gs.pitch_radius(),
              d.gears.module_m * (kPi / 2 + 2 * 0.3 * std::tan(20 * kPi / 180)), 1e-12);
  // working centre distance with shift: larger than the standard one
  EXPECT_GT(working_centre_distance(d.gears), d.gears.module_m * d.gears.teeth);
  // x = 0 gives the standard centre distance m z
  EXPECT_NEAR(working_centre_distance(load("case1b").gears), 30e-3, 1e-12);
  // Contact ratio of a standard 12-tooth pair (epsilon ~ 1.42, e.g. Niemann): > 1
  EXPECT_NEAR(GearPair(load("case1b").gears).contact_ratio(), 1.42, 0.01);
}

// Tooth-space areas over the shaft angle (seed Fig. 2.6): constant away from
// the mesh (the space polygon's area), reduced where the mating gear intrudes,
// and periodic with the tooth pitch.
TEST(Geometry, ToothSpaceAreasOverShaftAngle) {
  const Design d = load("case1b");
  const GearPair pair(d.gears);
  const Gear& g = pair.gear();
  const double full = g.tooth_space_polygon(0).area();  // same resolution as tooth_space_areas
  // Annulus r_f..R minus z teeth: an independent estimate of the full space area
  double teeth_area = 0;
  const int n = 4000;
  for (int k = 0; k < n; ++k) {  // midpoint rule over r of 2 psi(r) r dr
    const double r = g.root_radius() + (g.tip_radius() - g.root_radius()) * (k + 0.5) / n;
    teeth_area += 2 * g.half_thickness_angle(r) * r * (g.tip_radius() - g.root_radius()) / n;
  }
  const double expect = (kPi * (std::pow(g.tip_radius(), 2) - std::pow(g.root_radius(), 2)) - g.teeth() * teeth_area) / g.teeth();
  EXPECT_NEAR(g.tooth_space_polygon(0, 400).area() / expect, 1.0, 1e-5);
  EXPECT_NEAR(full / expect, 1.0, 1e-3);  // 24 points per flank
  double min_area = 1e9;
  for (int s = 0; s < 30; ++s) {
    const double phi = 2 * kPi / g.teeth() * s / 30.0;
    const auto v = pair.tooth_space_areas(0, phi);
    ASSERT_EQ(v.size(), 12u);
    int reduced = 0;
    for (const auto& sv : v) {
      EXPECT_LE(sv.area_m2, full * (1 + 1e-9));
      if (sv.area_m2 < full * 0.999) ++reduced;
      min_area = std::min(min_area, sv.area_m2);
    }
    // Only the spaces in the meshing zone (1-3 of them) lose area.
    EXPECT_GE(reduced, 1);
    EXPECT_LE(reduced, 3);
    // Periodic over one pitch: space k at phi + pitch equals space k-1 at phi.
    const auto w = pair.tooth_space_areas(0, phi + 2 * kPi / g.teeth());
    double total_v = 0, total_w = 0;
    for (int k = 0; k < 12; ++k) { total_v += v[k].area_m2; total_w += w[k].area_m2; }
    EXPECT_NEAR(total_w / total_v, 1.0, 1e-6);
  }
  // The space in full mesh keeps only a small trapped volume.
  EXPECT_LT(min_area, 0.3 * full);
}

// Travel angle: 0 on the line of centres on the suction side, increasing with
// the rotation; suction is +y for a ccw drive gear (fluid carried round the
// outside from +y to -y).
TEST(Geometry, TravelAngleAndSuctionSide) {
  const Design d = load("case1b");
  const GearPair pair(d.gears);
  // drive gear: a point at bushing angle +10 deg (y > 0, near the mesh) has travel 10 deg
  const double a = 10 * kPi / 180;
  EXPECT_NEAR(pair.travel_angle(0, 0.0, a), a, 1e-12);
  EXPECT_NEAR(pair.travel_angle(0, 0.3, a - 0.3), a, 1e-12);  // gear frame rotates with phi
  // driven gear: bushing angle pi - 10 deg about its centre (y > 0) has travel 10 deg
  const double th = kPi - a - pair.frame_angle(1, 0.0);
  EXPECT_NEAR(pair.travel_angle(1, 0.0, th), a, 1e-12);
  // the pair meshes: at the pitch point both surfaces move the same way (+y for ccw)
  const double rp = pair.gear().pitch_radius();
  const double w = 100;
  const Vec2 v0{-pair.angular_velocity(0, w) * 0, pair.angular_velocity(0, w) * rp};
  const Vec2 v1{0, -pair.angular_velocity(1, w) * rp};  // driven gear at (d - rp, 0): r vector = (-rp, 0)
  EXPECT_NEAR(v0.y, v1.y, 1e-9);
  // teeth do not overlap: a drive tooth on the line of centres sits in a driven space
  const Vec2 tip_drive = pair.to_bushing(0, 0.0, {pair.gear().tip_radius() * 0.999, 0});
  const Vec2 q = pair.to_gear(1, 0.0, tip_drive);
  EXPECT_FALSE(pair.gear().is_material(q.norm(), std::atan2(q.y, q.x)));
}

// The gap grid: cell areas add up to the face annulus to round-off; each
// class's area (film, tooth spaces, grooves), cut-cell corrected where labels
// meet, converges to the exact polygon area (Boost.Geometry) under
// refinement. Measured (case 1B, drive gear): max relative error 6.1e-3,
// 6.8e-3, 2.6e-3, 7.1e-4 at levels 0-3, i.e. falling 2.6x and 3.7x per level
// from level 1 (between first and second order; level 0 is lucky).
TEST(GapGrid, AreasAddUpAndConverge) {
  const Design d = load("case1b");
  const GearPair pair(d.gears);
  for (int gear = 0; gear < 2; ++gear) {
    const double phi = 0.1;
    const FaceAreas A = exact_face_areas(d, pair, gear, phi);
    EXPECT_NEAR((A.film + A.tooth_spaces + A.grooved) / A.annulus, 1.0, 1e-12);
    std::vector<double> err;
    for (int level = 0; level <= 3; ++level) {
      GridOptions o;
      o.refine = level;
      const GapGrid gg = build_gap_grid(d, pair, gear, phi, o);
      double spaces = 0, grooves = 0;
      for (int k = 0; k < gg.teeth; ++k) spaces += gg.area_of(gg.space_patch(k));
      for (std::size_t k = 0; k < d.bushing.grooves.size(); ++k) grooves += gg.area_of(gg.groove_patch(static_cast<int>(k)));
      const double film = gg.area_of(GapGrid::kFilm);
      // closure: every cell is classified once, the cut strips cancel pairwise,
      // and polar cells tile the annulus exactly
      EXPECT_NEAR((film + spaces + grooves + gg.area_of(gg.uncovered_patch())) / A.annulus, 1.0, 1e-12);
      err.push_back(std::max({std::abs(film / A.film - 1), std::abs(spaces / A.tooth_spaces - 1),
                              std::abs(grooves / A.grooved - 1)}));
      EXPECT_LT(err.back(), 1e-2) << "gear " << gear << " level " << level;  // of each exact class area
    }
    // faster than first order from level 1 on (each level halves the cell size)
    EXPECT_LT(err[2], err[1] / 2) << "gear " << gear;
    EXPECT_LT(err[3], err[2] / 2) << "gear " << gear;
    EXPECT_LT(err[3], 1e-3) << "gear " << gear;
  }
}

// Every film cell's area (the cell plus its cut-cell strips, the area the
// film equation, the shear and the energy equation use) is positive: where
// the boundary cuts deep into a cell from two or three sides the strips can
// remove more than the cell (down to -0.35 of it, a few cells per pitch),
// and that cell is held at FilmProblem::kMinFilmAreaFraction of its own
// area. The four machines at the march's 16 angles per pitch, both gears.
TEST(GapGrid, FilmAreasArePositive) {
  for (const char* c : {"case1a", "case1b", "case2", "case3"}) {
    const Design d = load(c);
    const GearPair pair(d.gears);
    int held = 0;
    for (int s = 0; s < 16; ++s)
      for (int g = 0; g < 2; ++g) {
        const GapGrid gg = build_gap_grid(d, pair, g, 2 * kPi / pair.gear().teeth() * (s + 1) / 16, GridOptions{});
        FilmProblem pr;
        pr.grid = &gg.grid;
        pr.cell_patch = gg.cell_patch;
        pr.boundary_fraction = gg.boundary_fraction;
        for (int k = 0; k < gg.grid.cells(); ++k) {
          if (gg.cell_patch[k] != kFilmCell) continue;
          const double cell = gg.grid.area(k % gg.grid.n_xi());
          EXPECT_GE(pr.film_area(k), FilmProblem::kMinFilmAreaFraction * cell) << c << " cell " << k;
          if (pr.film_area(k) == FilmProblem::kMinFilmAreaFraction * cell) ++held;
        }
      }
    std::printf("  %s: %d film cells held at the least area over a pitch\n", c, held);
  }
}

// The film's loads on the faces are integrated over GapGrid::film_load_area_m2
// (the evaluation's film force and moments), the tooth spaces' and grooves'
// over their exact shapes: the two must tile the face, so the load areas must
// add up to the exact film area (Boost.Geometry polygons, exact_face_areas).
// The cut-cell areas the loads used before (area_of(kFilm)) are off by
// +0.08..+0.14 % at level 0 and -0.13..-0.15 % at level 1 (Case 1B, both
// gears, 100 bar: 1-2 mm^2, 4-8 N of film force, a sign that changes with the
// grid; that moved the elastic equilibrium's h0 by 0.3 um between levels).
// Measured with the load areas at the march's 16 angles per pitch: level 0 at
// most 5.2e-4 (phi = 0.1309), level 1 at most 4e-5.
TEST(GapGrid, FilmLoadAreasMatchTheExactFilm) {
  const Design d = load("case1b");
  const GearPair pair(d.gears);
  constexpr double kTol[2] = {7e-4, 1e-4};  // of the exact film area, levels 0 and 1
  for (const double phi : {0.0, 0.05, 0.1, 0.1309}) {
    double exact = 0, load[2] = {0, 0};
    for (int gear = 0; gear < 2; ++gear) {
      exact += exact_face_areas(d, pair, gear, phi).film;
      for (int level = 0; level < 2; ++level) {
        GridOptions o;
        o.refine = level;
        const GapGrid gg = build_gap_grid(d, pair, gear, phi, o);
        ASSERT_EQ(gg.film_load_area_m2.size(), static_cast<std::size_t>(gg.grid.cells()));
        for (int c = 0; c < gg.grid.cells(); ++c) {
          const double a = gg.film_load_area_m2[c];
          // within the cell; whole cells wherever the cell and its corners are film
          EXPECT_GE(a, 0.0);
          EXPECT_LE(a, gg.grid.area(c % gg.grid.n_xi()) * (1 + 1e-12));
          load[level] += a;
        }
      }
    }
    for (int level = 0; level < 2; ++level)
      EXPECT_LT(std::abs(load[level] / exact - 1), kTol[level]) << "phi " << phi << " level " << level;
  }
}

// Patches close the boundary: every face between a film cell and a non-film
// neighbour (or the domain edge) belongs to a patch (no wall in the gear gap);
// the bore faces are the whole bore circle; the tip faces are the teeth's tip lands.
TEST(GapGrid, PatchesCloseTheBoundary) {
  Design d = load("case1b");
  d.bushing.grooves.clear();  // so that every tooth tip is film (grooves cover some near the mesh)
  const GearPair pair(d.gears);
  OperatingCondition op;
  op.outlet_pressure_pa = 1e7;
  op.speed_rad_per_s = 100;
  for (int level = 0; level <= 2; ++level) {
    GridOptions o;
    o.refine = level;
    const GapGrid gg = build_gap_grid(d, pair, 0, 0.05, o);
    const BoundaryPressures bp = boundary_pressures(d, pair, gg, op);
    BushingState s;
    s.h0_m = s.h1_m = s.h2_m = 3e-6;
    const FilmProblem pr = make_gap_film_problem(d, pair, gg, bp, s, op);
    ASSERT_EQ(pr.check(), "");
    const StructuredGrid& G = gg.grid;
    const int nx = G.n_xi(), ny = G.n_eta;
    double drain_len = 0, tip_len = 0;
    int walls = 0, unassigned = 0;
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const int c = G.index(i, j);
        if (pr.cell_patch[c] != kFilmCell) continue;
        auto side = [&](int label) {
          if (label == kFilmCell) return;
          if (label == kWallCell) ++walls;
          else if (label < 0 || label >= static_cast<int>(pr.patch_pressure_pa.size())) ++unassigned;
        };
        if (i == 0) { side(pr.edge_xi_lo[j]); drain_len += G.xi_face_length(0); }
        else side(pr.cell_patch[c - 1]);
        if (i == nx - 1) { side(pr.edge_xi_hi[j]); tip_len += G.xi_face_length(nx); EXPECT_TRUE(std::isfinite(bp.tip_face_pa[j])); }
        else side(pr.cell_patch[c + 1]);
        side(pr.cell_patch[G.index(i, (j + 1) % ny)]);
        side(pr.cell_patch[G.index(i, (j + ny - 1) % ny)]);
      }
    EXPECT_EQ(walls, 0);
    EXPECT_EQ(unassigned, 0);
    // The bore is outside the grooves here, so the whole bore circle drains.
    EXPECT_NEAR(drain_len / (2 * kPi * pair.gear().bore_radius()), 1.0, 1e-12);
    // Tip lands: the outer ring's film cells are classified at their centre
    // radius r_c = R - dr/2, so z * 2 psi(r_c) R, to within one cell per tooth.
    const double lands = pair.gear().teeth() * 2 * pair.gear().half_thickness_angle(G.xi_c(nx - 1)) *
                         pair.gear().tip_radius();
    EXPECT_NEAR(tip_len, lands, pair.gear().teeth() * G.xi_face_length(nx) * 1.01) << "level " << level;
  }
}

// Boundary pressures (docs/model.md §6): LP over the suction arc, HP over the
// delivery arc, the ramp between, grooves at their pressures.
TEST(GapGrid, ToothSpacePressureRamp) {
  const Design d = load("case1b");
  const GearPair pair(d.gears);
  OperatingCondition op;
  op.outlet_pressure_pa = 101325 + 100e5;
  op.speed_rad_per_s = 100;
  const int z = 12;
  for (int k = 0; k < z; ++k) {
    const double theta = (2 * k + 1) * kPi / z;
    const double psi = pair.travel_angle(0, 0.0, theta);
    const double p = tooth_space_pressure(d, pair, 0, 0.0, k, 0, op);
    const auto& m = d.tooth_space_pressure;
    if (psi > m.mesh_half_angle_rad && psi < m.seal_start_rad) { EXPECT_DOUBLE_EQ(p, op.inlet_pressure_pa); }
    if (psi > m.seal_end_rad && psi < 2 * kPi - m.mesh_half_angle_rad) { EXPECT_DOUBLE_EQ(p, op.outlet_pressure_pa); }
    if (psi > m.seal_start_rad && psi < m.seal_end_rad) {
      EXPECT_NEAR(p, op.inlet_pressure_pa + (op.outlet_pressure_pa - op.inlet_pressure_pa) *
                                                (psi - m.seal_start_rad) / (m.seal_end_rad - m.seal_start_rad), 1e-6);
    }
  }
  // In the mesh a space open to the HP groove takes the outlet pressure.
  EXPECT_DOUBLE_EQ(tooth_space_pressure(d, pair, 0, 0.0, 0, 1, op), op.outlet_pressure_pa);
  EXPECT_DOUBLE_EQ(tooth_space_pressure(d, pair, 0, 0.0, 0, 2, op), op.inlet_pressure_pa);
}

// Surface shaping (docs/model.md §1): land over the trailing fraction, then a
// linear recess to the wedge depth at the leading edge (in the direction of rotation).
TEST(Geometry, StepWedgeProfile) {
  Design d = load("case1b");
  d.shaping.step_fraction = 0.5;
  d.shaping.wedge_depth_m = 10e-6;
  const GearPair pair(d.gears);
  const double pitch = 2 * kPi / 12;
  // drive gear turns ccw (+theta): leading edge at theta_k + pitch/2
  EXPECT_NEAR(shaping_depth(d, pair, 0, 0.5 * pitch - 1e-9), 10e-6, 1e-12);
  EXPECT_NEAR(shaping_depth(d, pair, 0, -0.5 * pitch + 1e-9), 0.0, 1e-12);
  EXPECT_NEAR(shaping_depth(d, pair, 0, 0.0), 0.0, 1e-12);                  // end of the land
  EXPECT_NEAR(shaping_depth(d, pair, 0, 0.25 * pitch), 5e-6, 1e-12);        // half way down the wedge
  // the driven gear turns cw: mirrored
  EXPECT_NEAR(shaping_depth(d, pair, 1, -0.5 * pitch + 1e-9), 10e-6, 1e-12);
  EXPECT_NEAR(shaping_depth(d, pair, 1, 0.25 * pitch), 0.0, 1e-12);
  // slope consistent with the depth
  const double t = 0.3 * pitch, e = 1e-7;
  EXPECT_NEAR(shaping_slope(d, pair, 0, t), (shaping_depth(d, pair, 0, t + e) - shaping_depth(d, pair, 0, t - e)) / (2 * e), 1e-9);
}

// The rigid plane through T0, T1, T2 (Eq. 2.14) takes h0, h1, h2 there.
TEST(Geometry, RigidPlaneThroughTrackingPoints) {
  BushingState s;
  s.h0_m = 2e-6; s.h1_m = 5e-6; s.h2_m = 9e-6;
  const double d = 0.03, R = 0.0175;
  EXPECT_NEAR(rigid_gap(s, d, R, {0, -R}), 2e-6, 1e-18);
  EXPECT_NEAR(rigid_gap(s, d, R, {0, R}), 5e-6, 1e-18);
  EXPECT_NEAR(rigid_gap(s, d, R, {d + R, 0}), 9e-6, 1e-18);
}

// The bucketed point-in-polygon test against the plain even-odd test, on the
// twin-circle outline (360 vertices) and a concave comb, at random points and
// at the vertices' own y (where edges start and end in a bucket): the same
// answer everywhere (it tests the same crossings); and a point on either side
// of the outline's extreme y.
TEST(Geometry, BucketedPolygonTestMatchesThePlainOne) {
  const Polygon twin = twin_circle_outline(0.03, 0.01875);
  Polygon comb;
  comb.pts = {{0, 0}, {10, 0}, {10, 10}, {8, 10}, {8, 2}, {6, 2}, {6, 10}, {4, 10}, {4, 2}, {2, 2}, {2, 10}, {0, 10}};
  std::uint64_t state = 12345;
  auto uniform = [&](double lo, double hi) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (hi - lo) * static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  for (const Polygon* P : std::initializer_list<const Polygon*>{&twin, &comb}) {
    const PolygonIndex I(*P);
    const Bounds b = P->bounds();
    const double mx = 0.1 * (b.xmax - b.xmin), my = 0.1 * (b.ymax - b.ymin);
    int inside = 0, mismatches = 0;
    for (int k = 0; k < 20000; ++k) {
      const Vec2 p{uniform(b.xmin - mx, b.xmax + mx), uniform(b.ymin - my, b.ymax + my)};
      inside += P->contains(p);
      mismatches += I.contains(p) != P->contains(p);
    }
    for (const Vec2& v : P->pts)
      for (double dx : {-1e-3, 0.0, 1e-3}) {
        const Vec2 p{v.x + dx * (b.xmax - b.xmin), v.y};
        mismatches += I.contains(p) != P->contains(p);
      }
    EXPECT_EQ(mismatches, 0);
    EXPECT_GT(inside, 2000);  // the sample does reach the inside
    EXPECT_FALSE(I.contains({0.5 * (b.xmin + b.xmax), b.ymax + 1e-9}));
    EXPECT_FALSE(I.contains({0.5 * (b.xmin + b.xmax), b.ymin - 1e-9}));
  }
  EXPECT_TRUE(PolygonIndex(comb).contains({1, 5}));
  EXPECT_FALSE(PolygonIndex(comb).contains({3, 5}));
}
