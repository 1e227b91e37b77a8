// The boundary pressures of a gear's gap (egm/gap.hpp, docs/model.md §6): the
// tooth spaces' pressure models (ramp or table), the grooves', the drain's and
// the uncovered part's, and the tip faces' between their tooth spaces.
#include <algorithm>
#include <cmath>
#include <limits>

#include "egm/gap.hpp"

namespace egm {

double tooth_space_pressure(const Design& d, const GearPair& pair, int gear, double phi, int k,
                            int mask, const OperatingCondition& op) {
  const ToothSpacePressureModel& m = d.tooth_space_pressure;
  const double theta = (2 * k + 1) * kPi / pair.gear().teeth();
  const double psi = pair.travel_angle(gear, phi, theta);
  const double pin = op.inlet_pressure_pa, pout = op.outlet_pressure_pa;
  if (m.kind == ToothSpacePressureModel::Kind::Table) {
    const auto& a = m.table_angle_rad;
    const auto& v = m.table_p_norm;
    double pn;
    if (psi <= a.front()) pn = v.front();
    else if (psi >= a.back()) pn = v.back();
    else {
      const auto it = std::upper_bound(a.begin(), a.end(), psi);
      const std::size_t i = static_cast<std::size_t>(it - a.begin());
      const double w = (psi - a[i - 1]) / (a[i] - a[i - 1]);
      pn = v[i - 1] + w * (v[i] - v[i - 1]);
    }
    return pin + pn * (pout - pin);
  }
  const bool in_mesh = psi < m.mesh_half_angle_rad || psi > 2 * kPi - m.mesh_half_angle_rad;
  if (in_mesh) {
    // Within half a pitch of the line of centres the space is the trapped
    // volume: its pressure passes linearly from HP to LP as it crosses (a
    // continuous stand-in for the trapped-volume pressure of a lumped model;
    // a jump here would make the period averages converge only at first
    // order in the angular step).
    const double half_pitch = kPi / pair.gear().teeth();
    const double rel = wrap_pi(psi);  // (-pi, pi], 0 on the line of centres
    if (std::abs(rel) < half_pitch) return pout + (pin - pout) * (0.5 + 0.5 * rel / half_pitch);
    if (mask & 1) return pout;   // connected to the HP relief groove
    if (mask & 2) return pin;    // connected to the LP relief groove
    return psi > kPi ? pout : pin;  // trapped: the pressure of the side it came from
  }
  if (psi <= m.seal_start_rad) return pin;
  if (psi >= m.seal_end_rad) return pout;
  return pin + (pout - pin) * (psi - m.seal_start_rad) / (m.seal_end_rad - m.seal_start_rad);
}

double tip_pressure(const GearPair& pair, const std::vector<double>& space_pa, double theta) {
  const int z = pair.gear().teeth();
  const double pitch = 2 * kPi / z;
  const double half = pair.gear().half_thickness_angle(pair.gear().tip_radius());
  const double t = wrap_2pi(theta);
  const int tooth = static_cast<int>(std::lround(t / pitch)) % z;
  const double rel = wrap_pi(t - tooth * pitch);  // in [-half, half] on the tip
  const double w = std::clamp((rel + half) / (2 * half), 0.0, 1.0);
  const double p_before = space_pa[(tooth - 1 + z) % z], p_after = space_pa[tooth];
  return p_before + w * (p_after - p_before);
}

BoundaryPressures boundary_pressures(const Design& d, const GearPair& pair, const GapGrid& gg,
                                     const OperatingCondition& op) {
  BoundaryPressures bp;
  bp.patch_pa.assign(gg.patches.size(), op.case_pressure_pa);
  const int z = gg.teeth;
  std::vector<double> space(z);
  for (int k = 0; k < z; ++k) {
    space[k] = tooth_space_pressure(d, pair, gg.gear, gg.phi_rad, k, gg.space_groove_mask[k], op);
    bp.patch_pa[gg.space_patch(k)] = space[k];
  }
  for (std::size_t g = 0; g < d.bushing.grooves.size(); ++g)
    bp.patch_pa[gg.groove_patch(static_cast<int>(g))] =
        d.bushing.grooves[g].kind == GrooveKind::HP ? op.outlet_pressure_pa : op.inlet_pressure_pa;
  bp.patch_pa[GapGrid::kDrain] = op.case_pressure_pa;
  bp.patch_pa[gg.uncovered_patch()] = op.case_pressure_pa;
  // Tip: linear in theta across tooth k's tip, from space k-1 (at theta_k - psi_R) to space k.
  const StructuredGrid& G = gg.grid;
  const int io = G.n_xi() - 1;
  bp.tip_face_pa.assign(G.n_eta, std::numeric_limits<double>::quiet_NaN());
  double sum = 0;
  int n = 0;
  for (int j = 0; j < G.n_eta; ++j) {
    if (gg.cell_patch[G.index(io, j)] != GapGrid::kFilm) continue;
    bp.tip_face_pa[j] = tip_pressure(pair, space, G.eta_c(j));
    sum += bp.tip_face_pa[j];
    ++n;
  }
  bp.patch_pa[GapGrid::kTip] = n ? sum / n : op.case_pressure_pa;  // nominal (mean) tip pressure
  return bp;
}

}  // namespace egm
