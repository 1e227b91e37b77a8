// The film problem of one gear's gap at a bushing state (egm/fixed_gap.hpp):
// the gap grid's labels, the boundary pressures (docs/model.md §6), the film
// thickness (docs/model.md §2) and the surface velocities (docs/model.md §4).
#include "egm/fixed_gap.hpp"

namespace egm {

FilmProblem make_gap_film_problem(const Design& d, const GearPair& pair, const GapGrid& gg,
                                  const BoundaryPressures& bp, const BushingState& s,
                                  const OperatingCondition& op) {
  const StructuredGrid& G = gg.grid;
  FilmProblem pr;
  pr.grid = &gg.grid;
  pr.cell_patch = gg.cell_patch;
  pr.boundary_fraction = gg.boundary_fraction;
  pr.edge_xi_lo.assign(G.n_eta, GapGrid::kDrain);  // bore
  pr.edge_xi_hi.assign(G.n_eta, GapGrid::kTip);    // tooth tips (only where the outer cell is film)
  pr.patch_pressure_pa = bp.patch_pa;
  pr.edge_xi_hi_pressure_pa = bp.tip_face_pa;
  film_thickness(d, pair, gg, s, op.speed_rad_per_s, pr.h_m, pr.dhdt_m_per_s);
  const double wg = pair.angular_velocity(gg.gear, op.speed_rad_per_s);
  pr.u_xi_m_per_s.assign(G.cells(), 0.0);
  pr.u_eta_m_per_s.resize(G.cells());
  for (int j = 0; j < G.n_eta; ++j)
    for (int i = 0; i < G.n_xi(); ++i) pr.u_eta_m_per_s[G.index(i, j)] = wg * G.xi_c(i);
  pr.fluid = d.fluid;
  pr.temperature_k = op.temperature_k;
  pr.sigma1_m = d.gears.roughness_rq_m;
  pr.sigma2_m = d.bushing.roughness_rq_m;
  return pr;
}

}  // namespace egm
