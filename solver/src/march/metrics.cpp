#include "march/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace egm::march {

namespace {

// The fields of GapMetrics that are the period means of GapStep's.
constexpr std::pair<double GapMetrics::*, double GapStep::*> kPeriodMeans[] = {
    {&GapMetrics::shear_power_w, &GapStep::shear_power_w},
    {&GapMetrics::contact_friction_power_w, &GapStep::contact_friction_power_w},
    {&GapMetrics::leakage_power_w, &GapStep::leakage_power_w},
    {&GapMetrics::face_grid_leakage_power_w, &GapStep::face_grid_leakage_power_w},
    {&GapMetrics::drain_leakage_m3_per_s, &GapStep::drain_leakage_m3_per_s},
    {&GapMetrics::gni, &GapStep::gni},
    {&GapMetrics::h_avg_m, &GapStep::h_avg_m},
    {&GapMetrics::film_force_n, &GapStep::film_force_n},
    {&GapMetrics::contact_force_n, &GapStep::contact_force_n},
    {&GapMetrics::contact_area_percent, &GapStep::contact_area_percent},
    {&GapMetrics::cavitated_area_percent, &GapStep::cavitated_area_percent},
    {&GapMetrics::torque_n_m, &GapStep::torque_n_m},
    {&GapMetrics::mean_film_temperature_k, &GapStep::mean_film_temperature_k},
    {&GapMetrics::heat_generated_w, &GapStep::heat_generated_w},
    {&GapMetrics::heat_convected_w, &GapStep::heat_convected_w},
    {&GapMetrics::heat_to_solids_w, &GapStep::heat_to_solids_w},
};

// Gap `gap`'s period means and extremes over the steps.
GapMetrics period_means(const std::vector<StepRecord>& period, int gap) {
  const double n = static_cast<double>(period.size());
  GapMetrics m;
  m.h_min_m = 1e9;
  for (const StepRecord& r : period) {
    const GapStep& g = r.gaps[gap];
    for (const auto& [mean, step] : kPeriodMeans) m.*mean += g.*step / n;
    m.gni_max = std::max(m.gni_max, g.gni);
    m.h_min_m = std::min(m.h_min_m, g.h_min_m);
    m.h_max_m = std::max(m.h_max_m, g.h_max_m);
    m.net_flow_error = std::max(m.net_flow_error, g.net_flow_error);
    m.max_film_temperature_k = std::max(m.max_film_temperature_k, g.max_film_temperature_k);
  }
  m.total_power_w = m.shear_power_w + m.leakage_power_w;
  if (m.heat_generated_w > 0)
    m.heat_balance_error = std::abs(m.heat_generated_w - m.heat_convected_w - m.heat_to_solids_w) / m.heat_generated_w;
  return m;
}

// The range over the film cells of the period of a per-step field (elastic
// or thermal deformation) on faces f0, f0 + 1 (gap B's: 2); 0, 0 if it has none.
template <int N>
void range_over_film(const std::vector<FaceFields<N>>& field, StepGeometries& geometry, int f0, double* lo, double* hi) {
  *lo = std::numeric_limits<double>::infinity();
  *hi = -*lo;
  for (int s = 0; s < geometry.steps(); ++s)
    for (int g = 0; g < 2; ++g) {
      const std::vector<double>& u = field[s][f0 + g];
      const std::vector<int>& patch = geometry.built(s).gg[g]->cell_patch;
      for (std::size_t c = 0; c < u.size() && c < patch.size(); ++c)
        if (patch[c] == kFilmCell) {
          *lo = std::min(*lo, u[c]);
          *hi = std::max(*hi, u[c]);
        }
    }
  if (!std::isfinite(*lo)) *lo = *hi = 0;
}

// Each gap's elastic and thermal deformation over its film cells in the
// period (faces 2 gap, 2 gap + 1), and the snapshot's fields of gap A.
template <int N>
void deformation_ranges(March<N>& M, Result& res) {
  const int last = M.nsteps - 1;
  for (int gap = 0; gap < kGaps<N>; ++gap) {
    GapMetrics& m = res.metrics.gaps[gap];
    if (M.o.deformation && M.o.elastic)
      range_over_film<N>(M.deformation.all(), M.geometry, 2 * gap, &m.elastic_deformation_min_m,
                         &m.elastic_deformation_max_m);
    if (M.shape.enabled())
      range_over_film<N>(M.shape.all(), M.geometry, 2 * gap, &m.thermal_deformation_min_m,
                         &m.thermal_deformation_max_m);
  }
  if (M.o.deformation && M.o.elastic) {
    res.snapshot_elastic_deformation_m = {M.deformation.at(last)[0], M.deformation.at(last)[1]};
    if constexpr (N == 4) res.snapshot_elastic_deformation_b_m = {M.deformation.at(last)[2], M.deformation.at(last)[3]};
  }
  if (M.shape.enabled()) res.snapshot_thermal_deformation_m = {M.shape.at(last, 0), M.shape.at(last, 1)};
}

// The machine: the sum over its gaps of count x the gap.
void machine_totals(Metrics& m) {
  for (const GapMetrics& g : m.gaps) {
    m.machine_total_power_w += g.count * g.total_power_w;
    m.machine_drain_leakage_m3_per_s += g.count * g.drain_leakage_m3_per_s;
    m.machine_torque_lateral_n_m += g.count * g.torque_n_m;
    m.net_flow_error = std::max(m.net_flow_error, g.net_flow_error);
  }
}

// The torque-loss breakdown (seed 5.6-5.12) with what the model provides,
// Lambda, eta_lat (Eq. 9.2) and T_nd = mean shear stress on the gear faces /
// (mu omega) (Eq. 9.1).
void machine_measures(const Design& d, const OperatingCondition& op, const FixedGapResult& snapshot, Metrics& m) {
  const double sig = std::hypot(d.gears.roughness_rq_m, d.bushing.roughness_rq_m);
  m.lambda = sig > 0 ? m.gaps[0].h_min_m / sig : std::numeric_limits<double>::infinity();
  const GearPair pair(d.gears);
  const double dp = op.outlet_pressure_pa - op.inlet_pressure_pa;
  m.torque_ideal_n_m = dp * pair.displacement_m3() / (2 * kPi);
  m.torque_gear_contact_n_m = (1 - 0.94) / 0.94 * 0.5 * m.torque_ideal_n_m;
  m.eta_hm = m.torque_ideal_n_m / (m.torque_ideal_n_m + m.machine_torque_lateral_n_m + m.torque_gear_contact_n_m);
  m.eta_lat = m.machine_drain_leakage_m3_per_s / (pair.displacement_m3() * op.speed_rad_per_s / (2 * kPi));
  double r_moment = 0;
  for (const GearGapResult& G : snapshot.gears) {
    if (!G.gap) continue;
    const StructuredGrid& SG = G.gap->grid;
    for (int c = 0; c < SG.cells(); ++c)
      if (G.problem.cell_patch[c] == kFilmCell) r_moment += SG.xi_c(c % SG.n_xi()) * G.problem.film_area(c);
  }
  const double mu0 = d.fluid.viscosity_pa_s(op.case_pressure_pa, op.temperature_k);
  if (r_moment > 0) m.t_nd = (m.gaps[0].torque_n_m / r_moment) / (mu0 * op.speed_rad_per_s);
}

}  // namespace

template <int N>
void compute_metrics(March<N>& M, const std::vector<StepRecord>& period, Result& res) {
  Metrics& m = res.metrics;
  m.gaps.clear();
  for (int gap = 0; gap < kGaps<N>; ++gap) m.gaps.push_back(period_means(period, gap));
  if constexpr (N == 3) m.gaps[0].count = M.d.interfaces;  // (asymmetric: one gap A, one gap B)
  res.thermal_time_s = M.thermal.time_s();
  deformation_ranges(M, res);
  machine_totals(m);
  machine_measures(M.d, M.op, res.snapshot, m);
}

template void compute_metrics<3>(March<3>&, const std::vector<StepRecord>&, Result&);
template void compute_metrics<4>(March<4>&, const std::vector<StepRecord>&, Result&);

}  // namespace egm::march
