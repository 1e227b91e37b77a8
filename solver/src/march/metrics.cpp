#include "march/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace egm::march {

namespace {

// Gap A's (the interface's) period means and extremes.
void interface_means(const std::vector<StepRecord>& period, Metrics& m) {
  const double n = static_cast<double>(period.size());
  m.h_min_m = 1e9;
  for (const StepRecord& r : period) {
    m.shear_power_w += r.shear_power_w / n;
    m.contact_friction_power_w += r.contact_friction_power_w / n;
    m.leakage_power_w += r.leakage_power_w / n;
    m.face_grid_leakage_power_w += r.face_grid_leakage_power_w / n;
    m.drain_leakage_m3_per_s += r.drain_leakage_m3_per_s / n;
    m.gni += r.gni / n;
    m.gni_max = std::max(m.gni_max, r.gni);
    m.h_min_m = std::min(m.h_min_m, r.h_min_m);
    m.h_avg_m += r.h_avg_m / n;
    m.h_max_m = std::max(m.h_max_m, r.h_max_m);
    m.contact_area_percent += 100 * r.contact_area_fraction / n;
    m.cavitated_area_percent += 100 * r.cavitated_area_fraction / n;
    m.net_flow_error = std::max(m.net_flow_error, r.net_flow_error);
    m.torque_lateral_nm += r.torque_nm / n;
    m.max_film_temperature_k = std::max(m.max_film_temperature_k, r.max_film_temperature_k);
    m.mean_film_temperature_k += r.mean_film_temperature_k / n;
    m.heat_generated_w += r.heat_generated_w / n;
    m.heat_convected_w += r.heat_convected_w / n;
    m.heat_to_solids_w += r.heat_to_solids_w / n;
  }
  if (m.heat_generated_w > 0)
    m.heat_balance_error = std::abs(m.heat_generated_w - m.heat_convected_w - m.heat_to_solids_w) / m.heat_generated_w;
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

template <int N>
void deformation_ranges(March<N>& M, Result& res) {
  Metrics& m = res.metrics;
  const int last = M.nsteps - 1;
  if (M.o.deformation && M.o.elastic) {
    range_over_film<N>(M.deformation.all(), M.geometry, 0, &m.elastic_deformation_min_m, &m.elastic_deformation_max_m);
    res.snapshot_elastic_deformation_m = {M.deformation.at(last)[0], M.deformation.at(last)[1]};
    if constexpr (N == 4) {
      m.gap_a.elastic_deformation_min_m = m.elastic_deformation_min_m;
      m.gap_a.elastic_deformation_max_m = m.elastic_deformation_max_m;
      range_over_film<N>(M.deformation.all(), M.geometry, 2, &m.gap_b.elastic_deformation_min_m,
                         &m.gap_b.elastic_deformation_max_m);
      res.snapshot_elastic_deformation_b_m = {M.deformation.at(last)[2], M.deformation.at(last)[3]};
    }
  }
  if (M.shape.enabled()) {
    range_over_film<N>(M.shape.all(), M.geometry, 0, &m.thermal_deformation_min_m, &m.thermal_deformation_max_m);
    res.snapshot_thermal_deformation_m = {M.shape.at(last, 0), M.shape.at(last, 1)};
    if constexpr (N == 4) {
      m.gap_a.thermal_deformation_min_m = m.thermal_deformation_min_m;
      m.gap_a.thermal_deformation_max_m = m.thermal_deformation_max_m;
      range_over_film<N>(M.shape.all(), M.geometry, 2, &m.gap_b.thermal_deformation_min_m,
                         &m.gap_b.thermal_deformation_max_m);
    }
  }
}

// Per gap over the last period; the machine = gap A + gap B.
void asymmetric_gaps(const std::vector<StepRecord>& period, Metrics& m) {
  const double n = static_cast<double>(period.size());
  m.asymmetric = true;
  GapMetrics& a = m.gap_a;
  GapMetrics& b = m.gap_b;
  a.h_min_m = b.h_min_m = 1e9;
  for (const StepRecord& r : period) {
    a.h_min_m = std::min(a.h_min_m, r.h_min_m);
    a.h_avg_m += r.h_avg_m / n;
    a.h_max_m = std::max(a.h_max_m, r.h_max_m);
    a.film_force_n += r.film.force_n / n;
    a.contact_force_n += r.contact.force_n / n;
    b.h_min_m = std::min(b.h_min_m, r.h_min_b_m);
    b.h_avg_m += r.h_avg_b_m / n;
    b.h_max_m = std::max(b.h_max_m, r.h_max_b_m);
    b.shear_power_w += r.shear_power_b_w / n;
    b.contact_friction_power_w += r.contact_friction_power_b_w / n;
    b.leakage_power_w += r.leakage_power_b_w / n;
    b.drain_leakage_m3_per_s += r.drain_leakage_b_m3_per_s / n;
    b.torque_nm += r.torque_b_nm / n;
    b.film_force_n += r.film_force_b_n / n;
    b.contact_force_n += r.contact_force_b_n / n;
    b.contact_area_percent += 100 * r.contact_area_fraction_b / n;
    b.cavitated_area_percent += 100 * r.cavitated_area_fraction_b / n;
    b.max_film_temperature_k = std::max(b.max_film_temperature_k, r.max_film_temperature_b_k);
    b.mean_film_temperature_k += r.mean_film_temperature_b_k / n;
  }
  a.max_film_temperature_k = m.max_film_temperature_k;
  a.mean_film_temperature_k = m.mean_film_temperature_k;
  a.shear_power_w = m.shear_power_w;
  a.contact_friction_power_w = m.contact_friction_power_w;
  a.leakage_power_w = m.leakage_power_w;
  a.total_power_w = m.total_power_w;
  a.drain_leakage_m3_per_s = m.drain_leakage_m3_per_s;
  a.torque_nm = m.torque_lateral_nm;
  a.contact_area_percent = m.contact_area_percent;
  a.cavitated_area_percent = m.cavitated_area_percent;
  b.total_power_w = b.shear_power_w + b.leakage_power_w;
  m.machine_total_power_w = a.total_power_w + b.total_power_w;
  m.machine_drain_leakage_m3_per_s = a.drain_leakage_m3_per_s + b.drain_leakage_m3_per_s;
  m.machine_torque_lateral_nm = a.torque_nm + b.torque_nm;
}

// The torque-loss breakdown (seed 5.6-5.12) with what the model provides,
// Lambda, eta_lat (Eq. 9.2) and T_nd = mean shear stress on the gear faces /
// (mu omega) (Eq. 9.1).
void machine_measures(const Design& d, const OperatingCondition& op, const FixedGapResult& snapshot, Metrics& m) {
  const double sig = std::hypot(d.gears.roughness_rq_m, d.bushing.roughness_rq_m);
  m.lambda = sig > 0 ? m.h_min_m / sig : std::numeric_limits<double>::infinity();
  const GearPair pair(d.gears);
  const double dp = op.outlet_pressure_pa - op.inlet_pressure_pa;
  m.torque_ideal_nm = dp * pair.displacement_m3() / (2 * kPi);
  m.torque_gear_contact_nm = (1 - 0.94) / 0.94 * 0.5 * m.torque_ideal_nm;
  m.eta_hm = m.torque_ideal_nm / (m.torque_ideal_nm + m.machine_torque_lateral_nm + m.torque_gear_contact_nm);
  m.eta_lat = m.machine_drain_leakage_m3_per_s / (pair.displacement_m3() * op.speed_rad_per_s / (2 * kPi));
  double r_moment = 0;
  for (const GearGapResult& G : snapshot.gears) {
    if (!G.gap) continue;
    const StructuredGrid& SG = G.gap->grid;
    for (int c = 0; c < SG.cells(); ++c)
      if (G.problem.cell_patch[c] == kFilmCell) r_moment += SG.xi_c(c % SG.n_xi()) * G.problem.film_area(c);
  }
  const double mu0 = d.fluid.viscosity_pa_s(op.case_pressure_pa, op.temperature_k);
  if (r_moment > 0) m.t_nd = (m.torque_lateral_nm / r_moment) / (mu0 * op.speed_rad_per_s);
}

}  // namespace

template <int N>
void compute_metrics(March<N>& M, const std::vector<StepRecord>& period, Result& res) {
  Metrics& m = res.metrics;
  interface_means(period, m);
  res.thermal_time_in_seconds = M.thermal.time_s();
  deformation_ranges(M, res);
  m.total_power_w = m.shear_power_w + m.leakage_power_w;
  m.machine_total_power_w = m.total_power_w * M.d.interfaces;
  m.machine_drain_leakage_m3_per_s = m.drain_leakage_m3_per_s * M.d.interfaces;
  m.machine_torque_lateral_nm = m.torque_lateral_nm * M.d.interfaces;
  if constexpr (N == 4) asymmetric_gaps(period, m);
  machine_measures(M.d, M.op, res.snapshot, m);
}

template void compute_metrics<3>(March<3>&, const std::vector<StepRecord>&, Result&);
template void compute_metrics<4>(March<4>&, const std::vector<StepRecord>&, Result&);

}  // namespace egm::march
