#include "balance/step_geometry.hpp"

#include <cmath>
#include <limits>

namespace egm::march {

StepGeometries::StepGeometries(const Design& d, const GearPair& pair, const OperatingCondition& op,
                               const ModelOptions& o, const Plane& plane, bool gap_b)
    : d_(d), pair_(pair), op_(op), grid_(o.grid), plane_(plane), gap_b_(gap_b), steps_(o.steps_per_period) {}

const StepGeometry& StepGeometries::at(int step) {
  StepGeometry& sg = steps_[step];
  if (sg.gg[0]) return sg;
  const int nsteps = static_cast<int>(steps_.size());
  const double pitch = 2 * kPi / pair_.gear().teeth();
  sg.phi = pitch * (step + 1) / nsteps;  // state at the end of the step
  const double omega = op_.speed_rad_per_s;
  for (int g = 0; g < 2; ++g) {
    sg.gg[g] = std::make_shared<GapGrid>(build_gap_grid(d_, pair_, g, sg.phi, grid_));
    sg.bp[g] = boundary_pressures(d_, pair_, *sg.gg[g], op_);
    const GapGrid& gg = *sg.gg[g];
    const int n = gg.grid.cells();
    sg.modes[g].assign(3, std::vector<double>(n, 0.0));
    sg.shape_h[g].assign(n, 0.0);
    sg.shape_dhdt[g].assign(n, 0.0);
    BushingState zero;
    std::vector<double> h, dh;
    film_thickness(d_, pair_, gg, zero, omega, h, dh);  // shaping only
    sg.shape_h[g] = h;
    sg.shape_dhdt[g] = dh;
    for (int c = 0; c < n; ++c) {
      const auto Nc = plane_.N(gg.centre_bushing_m[c]);
      for (int k = 0; k < 3; ++k) sg.modes[g][k][c] = Nc[k];
    }
    if (gap_b_) sg.mode_b[g].assign(1, std::vector<double>(n, 1.0));  // gap B: uniform
  }
  sg.ext = external_face_load(d_, pair_, sg, op_, grid_.refine);
  return sg;
}

int StepGeometries::turn_cells(int g, const StructuredGrid& G, int steps) const {
  const int cps = G.n_eta / pair_.gear().teeth() / static_cast<int>(steps_.size());
  return (pair_.angular_velocity(g, 1.0) > 0 ? 1 : -1) * steps * cps;
}

void turned(const std::vector<double>& src, const StructuredGrid& G, int shift, std::vector<double>* dst) {
  dst->resize(src.size());
  for (int j = 0; j < G.n_eta; ++j) {
    const int jn = ((j - shift) % G.n_eta + G.n_eta) % G.n_eta;
    for (int i = 0; i < G.n_xi(); ++i) (*dst)[G.index(i, jn)] = src[G.index(i, j)];
  }
}

// Loads of the face outside the film: tooth spaces (their pressure) and
// grooves (theirs), on a raster of the bushing face; every point counted once
// (gear material is film, or groove where a groove covers it; the lens where
// both tip circles overlap takes the drive gear's space).
Vec3 external_face_load(const Design& d, const GearPair& pair, const StepGeometry& sg, const OperatingCondition& op,
                        int grid_refine) {
  const Polygon& out = d.bushing.outline_m;
  const Bounds ob = out.bounds();
  const double xmin = ob.xmin, xmax = ob.xmax, ymin = ob.ymin, ymax = ob.ymax;
  // the grooves' bounding boxes: most raster points lie outside them, and a
  // point-in-polygon test for each was a third of this function's time
  std::vector<Bounds> gbox;
  for (const Groove& gr : d.bushing.grooves) gbox.push_back(gr.polygon_m.bounds());
  const Gear& g = pair.gear();
  const double R = g.tip_radius();
  // A raster of points R / 120 apart, halved with each refinement of the film
  // grid. Its error (Case 1B, 100 bar, against R / 960): 2-4 N of this load's
  // ~2830 N, varying from step to step by as much (6e-4 of the balance
  // force); at 4x the points the period's drain leakage moved by 2.6 %. A
  // quadtree on the regions' corners at the same cost was 2-3x more
  // accurate, and missed slivers (tried, not kept).
  const double step = R / (120 << grid_refine);
  const double dA = step * step;
  Vec3 F = Vec3::Zero();
  // pair.to_gear(k, phi, p) with its rotation computed once (not per point)
  std::array<Vec2, 2> centre;
  std::array<double, 2> ca{}, sa{};
  for (int k = 0; k < 2; ++k) {
    centre[k] = pair.centre(k);
    const double a = -pair.frame_angle(k, sg.phi);
    ca[k] = std::cos(a);
    sa[k] = std::sin(a);
  }
  const double R2 = R * R, rf2 = g.root_radius() * g.root_radius();
  for (double y = ymin + 0.5 * step; y < ymax; y += step)
    for (double x = xmin + 0.5 * step; x < xmax; x += step) {
      const Vec2 pb{x, y};
      bool material = false;
      int space_gear = -1, space_k = -1;
      for (int k = 0; k < 2; ++k) {
        const double dx = x - centre[k].x, dy = y - centre[k].y;
        const double r2 = dx * dx + dy * dy;
        if (r2 > R2) continue;
        if (r2 <= rf2) { material = true; continue; }  // (Gear::is_material below the root circle)
        const Vec2 q{ca[k] * dx - sa[k] * dy, sa[k] * dx + ca[k] * dy};
        const double t = std::atan2(q.y, q.x);
        if (g.is_material(std::sqrt(r2), t)) material = true;
        else if (space_gear < 0) { space_gear = k; space_k = g.space_index(t); }
      }
      double p = std::numeric_limits<double>::quiet_NaN();
      if (space_gear >= 0 && !material) {  // inside a tip circle: inside the outline (>= R)
        p = sg.bp[space_gear].patch_pa[sg.gg[space_gear]->space_patch(space_k)];
      } else {
        int groove = -1;
        for (std::size_t k = 0; k < d.bushing.grooves.size(); ++k) {
          if (gbox[k].contains(pb) && d.bushing.grooves[k].polygon_m.contains(pb)) { groove = static_cast<int>(k); break; }
        }
        if (groove < 0) continue;  // film (material) or no load
        if (!material && !out.contains(pb)) continue;
        p = sg.bp[0].patch_pa[sg.gg[0]->groove_patch(groove)];
      }
      const double f = (p - op.case_pressure_pa) * dA;
      F += Vec3(f, f * y, f * x);
    }
  return F;
}

}  // namespace egm::march
