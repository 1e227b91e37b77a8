// The hydrostatic push of the gap on the bushing over a pitch (egm/face_load.hpp).
#include "egm/face_load.hpp"

#include <algorithm>
#include <limits>
#include <memory>

#include "balance/step_geometry.hpp"
#include "egm/gear.hpp"

namespace egm {

using march::Vec3;

namespace {

// The face's load outside the film at shaft angle phi: [F, sum F y, sum F x].
Vec3 tooth_space_and_groove_load(const Design& d, const GearPair& pair, const OperatingCondition& op, double phi,
                                 const GridOptions& grid) {
  march::StepGeometry sg;
  sg.phi = phi;
  for (int g = 0; g < 2; ++g) {
    sg.gg[g] = std::make_shared<GapGrid>(build_gap_grid(d, pair, g, phi, grid));
    sg.bp[g] = boundary_pressures(d, pair, *sg.gg[g], op);
  }
  return march::external_face_load(d, pair, sg, op, grid.refine);
}

FixedGapOptions hydrostatic_film(const GridOptions& grid) {
  FixedGapOptions o;
  o.grid = grid;
  o.film.flow_factors = false;
  o.film.cavitation = CavitationModel::MassConserving;
  o.contact = false;
  o.zoom.enabled = false;
  return o;
}

}  // namespace

FaceLoad hydrostatic_face_load(const Design& d, const OperatingCondition& op, double h_m, int angles,
                               const GridOptions& grid) {
  FaceLoad out;
  const double dp = op.outlet_pressure_pa - op.case_pressure_pa;
  if (!(dp > 0) || !(h_m > 0) || angles < 1) {
    out.message = "expected a delivery pressure above the case, a gap > 0 and at least one angle";
    return out;
  }
  const GearPair pair(d.gears);
  const BushingState uniform{h_m, h_m, h_m, 0, 0, 0, 0, 0};
  const double pitch = 2 * kPi / pair.gear().teeth();
  Vec3 sum = Vec3::Zero();
  out.min_area_m2 = std::numeric_limits<double>::infinity();
  for (int k = 0; k < angles; ++k) {
    const double phi = pitch * k / angles;
    const FixedGapResult r = evaluate_fixed_gap(d, op, uniform, phi, hydrostatic_film(grid));
    if (!r.ok) {
      out.message = "the film at " + std::to_string(phi * 180 / kPi) + " deg: " + r.message;
      return out;
    }
    const Vec3 ext = tooth_space_and_groove_load(d, pair, op, phi, grid);
    const Vec3 F = ext + Vec3(r.film_force_n, r.film_force_n * r.film_force_point_m.y,
                              r.film_force_n * r.film_force_point_m.x);
    sum += F / angles;
    out.min_area_m2 = std::min(out.min_area_m2, F[0] / dp);
    out.max_area_m2 = std::max(out.max_area_m2, F[0] / dp);
  }
  out.equivalent_area_m2 = sum[0] / dp;
  out.centre_m = {sum[2] / sum[0], sum[1] / sum[0]};
  out.ok = true;
  return out;
}

}  // namespace egm
