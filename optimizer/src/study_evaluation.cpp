#include "study_evaluation.hpp"

#include <exception>
#include <sstream>

#include "egm/zoom.hpp"

namespace egmopt {

std::string StudyModel::key() const {
  std::ostringstream s;
  s << "model=" << (mixed ? "mixed" : "full_film") << ";cavitation=" << cavitation << ";refine=" << refine
    << ";steps=" << steps_per_period << ";periods=" << max_periods << ";accept_np=" << accept_not_periodic << ";thermal=" << thermal
    << ";leakage_zoom=" << egm::ZoomOptions{}.min_cell_m * 1e6 << "um";  // (the mesh zones' refinement, egm/zoom.hpp)
  return s.str();
}

egm::ModelOptions model_options(const StudyModel& m) {
  egm::ModelOptions o;
  o.grid.refine = m.refine;
  o.film.flow_factors = m.mixed;
  o.contact = m.mixed;
  o.steps_per_period = m.steps_per_period;
  o.max_periods = m.max_periods;
  o.thermal = m.thermal;
  o.film.cavitation = *egm::from_name(egm::kCavitationModels, m.cavitation);  // (checked on reading)
  o.zoom.enabled = o.film.cavitation != egm::CavitationModel::SwiftStieber;  // (egm/zoom.hpp: not with it)
  return o;
}

std::map<std::string, double> metric_map(const egm::Metrics& m) {
  const egm::GapMetrics& g = m.gaps[0];  // the interface (asymmetric: gap A)
  return {{"total_power_w", g.total_power_w},
          {"shear_power_w", g.shear_power_w},
          {"leakage_power_w", g.leakage_power_w},
          {"contact_friction_power_w", g.contact_friction_power_w},
          {"machine_total_power_w", m.machine_total_power_w},
          {"drain_leakage_lpm", g.drain_leakage_m3_per_s * 6e4},
          {"machine_drain_leakage_lpm", m.machine_drain_leakage_m3_per_s * 6e4},
          {"gni", g.gni},
          {"gni_max", g.gni_max},
          {"h_min_um", g.h_min_m * 1e6},
          {"h_avg_um", g.h_avg_m * 1e6},
          {"h_max_um", g.h_max_m * 1e6},
          {"lambda", m.lambda},
          {"contact_area_percent", g.contact_area_percent},
          {"cavitated_area_percent", g.cavitated_area_percent},
          {"net_flow_error", m.net_flow_error},
          {"torque_lateral_n_m", g.torque_n_m},
          {"t_nd", m.t_nd},
          {"eta_lat", m.eta_lat},
          {"eta_hm", m.eta_hm}};
}

EvalRecord evaluate_study_point(const DesignSpace& space, const OptimizationStudy& st, const egm::ModelOptions& mo,
                                bool accept_np, const std::vector<double>& x, std::size_t c) {
  EvalRecord r;
  egm::Design d;
  try {
    d = space.apply(x);
  } catch (const std::exception& e) {
    r.status = "invalid_design";
    r.message = e.what();
    return r;
  }
  const egm::Result res = egm::evaluate(d, st.conditions[c].op, mo);
  r.metrics = metric_map(res.metrics);
  r.metrics["periods"] = res.periods;
  r.metrics["periodic_error"] = res.periodic_error;
  r.status = egm::to_string(res.status);
  r.message = res.message;
  r.ok = res.status == egm::EvalStatus::Converged || (accept_np && res.status == egm::EvalStatus::NotPeriodic);
  return r;
}

}  // namespace egmopt
