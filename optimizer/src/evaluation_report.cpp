#include "evaluation_report.hpp"

#include <cstdio>

namespace egmopt {

namespace {

// ---------------------------------------------------------------- fixed gap
void print_fixed_gap_header(const EvaluateArgs& a, const egm::Design& d, const egm::OperatingCondition& op,
                            const egm::FixedGapOptions& opt, const egm::BushingState& s, bool gap_b, std::ostream& out) {
  char b[512];
  if (gap_b)
    std::snprintf(b, sizeof b, "%s  gap B (solid bearing), fixed uniform gap h_B = %.3g um  at %.2f deg; %.0f bar, %.0f rpm, %.0f C, %s\n",
                  d.name.c_str(), s.h0_m * 1e6, a.angle_deg, (op.outlet_pressure_pa - egm::kAtmosphere_Pa) / 1e5,
                  op.speed_rad_per_s * 30 / egm::kPi, op.temperature_k - 273.15,
                  a.full_film ? "full film" : "average flow (mixed)");
  else
  std::snprintf(b, sizeof b, "%s  fixed gap h0,h1,h2 = %.3g, %.3g, %.3g um  at %.2f deg; %.0f bar, %.0f rpm, %.0f C, %s\n",
                d.name.c_str(), s.h0_m * 1e6, s.h1_m * 1e6, s.h2_m * 1e6, a.angle_deg,
                (op.outlet_pressure_pa - egm::kAtmosphere_Pa) / 1e5, op.speed_rad_per_s * 30 / egm::kPi,
                op.temperature_k - 273.15, a.full_film ? "full film" : "average flow (mixed)");
  out << b;
  std::snprintf(b, sizeof b, "cavitation: %s; deformation: %s; thermal: %s\n", a.cavitation.c_str(),
                a.no_deformation ? "off (rigid)" : gap_b ? "on (EHD: solid bearing + gears' B faces)" : "on (EHD)",
                opt.thermal ? "on" : "off (isothermal)");
  out << b;
}

// The drive and driven gears' values side by side, with the interface's (or
// the gap's) sum and the machine's.
void print_fixed_gap_gears(const egm::FixedGapOptions& opt, const egm::FixedGapResult& r, std::ostream& out) {
  char b[512];
  // (an asymmetric machine's gaps differ: its machine totals follow both gaps' reports)
  out << (r.asymmetric ? "                       drive      driven         gap\n"
                       : "                       drive      driven   interface     machine\n");
  auto row = [&](const char* name, double v0, double v1, double scale, const char* unit) {
    if (r.asymmetric)
      std::snprintf(b, sizeof b, "%-18s %10.4g  %10.4g  %10.4g  %s\n", name, v0 * scale, v1 * scale, (v0 + v1) * scale,
                    unit);
    else
      std::snprintf(b, sizeof b, "%-18s %10.4g  %10.4g  %10.4g  %10.4g  %s\n", name, v0 * scale, v1 * scale,
                    (v0 + v1) * scale, (v0 + v1) * scale * r.interfaces, unit);
    out << b;
  };
  const auto& g0 = r.gears[0];
  const auto& g1 = r.gears[1];
  row("drain leakage", g0.drain_leakage_m3_per_s, g1.drain_leakage_m3_per_s, 6e4, "l/min");
  row("leakage power", g0.leakage_power_w, g1.leakage_power_w, 1, "W");
  if (opt.zoom.enabled) {
    row("  face grid alone", g0.face_grid_leakage_power_w, g1.face_grid_leakage_power_w, 1, "W");
    for (const auto* G : {&g0, &g1})
      if (!G->zoom.ok) out << "  the mesh zones' refinement FAILED (" << (G == &g0 ? "drive" : "driven")
                           << " gear): " << G->zoom.message << "; the face grid's value is kept\n";
  }
  row("shear power", g0.shear_power_w, g1.shear_power_w, 1, "W");
  row("total power", g0.leakage_power_w + g0.shear_power_w, g1.leakage_power_w + g1.shear_power_w, 1, "W");
  row("viscous torque", g0.torque_n_m, g1.torque_n_m, 1, "N m");
  row("film force", g0.film_force_n, g1.film_force_n, 1, "N");
}

// The film's and the asperities' loads, the EHD and thermal couplings, the
// film solves.
void print_fixed_gap_loads(const egm::FixedGapOptions& opt, const egm::FixedGapResult& r, std::ostream& out) {
  char b[512];
  std::snprintf(b, sizeof b, "film force point   (%.3f, %.3f) mm; cavitated %.2f %% of the film; net flow error %.2e of drain leakage\n"
                "asperity contact   %.4g N at (%.3f, %.3f) mm, %.2f %% of the film area, friction %.4g W\n",
                r.film_force_point_m.x * 1e3, r.film_force_point_m.y * 1e3, r.cavitated_area_percent, r.net_flow_error,
                r.contact_force_n, r.contact_force_point_m.x * 1e3, r.contact_force_point_m.y * 1e3,
                r.contact_area_percent, r.contact_friction_power_w);
  out << b;
  if (opt.deformation) {
    std::snprintf(b, sizeof b, "EHD coupling       %s in %d iterations; deformation %.3f .. %.3f um\n",
                  r.ehd_converged ? "converged" : "NOT converged", r.ehd_iterations, r.min_deformation_m * 1e6,
                  r.max_deformation_m * 1e6);
    out << b;
  }
  if (r.thermal) {
    std::snprintf(b, sizeof b, "film temperature   max %.2f C, mean %.2f C (%s in %d iterations); heat %.4g W = %.4g convected + "
                  "%.4g bushing + %.4g gears (balance error %.1e)\n", r.max_film_temperature_k - 273.15,
                  r.mean_film_temperature_k - 273.15, r.thermal_converged ? "converged" : "NOT converged",
                  r.thermal_iterations, r.heat_generated_w, r.heat_convected_w, r.heat_to_bushing_w, r.heat_to_gears_w,
                  r.heat_balance_error);
    out << b;
  }
  for (const auto& g : r.gears) out << "  " << g.film.summary.BriefReport() << '\n';
}

// ---------------------------------------------------------- full evaluation
// The model, the status, the march.
void print_evaluation_status(const EvaluateArgs& a, const egm::Design& d, const egm::OperatingCondition& op,
                             const egm::ModelOptions& o, const egm::Result& r, std::ostream& out) {
  char b[1600];
  std::snprintf(b, sizeof b,
                "%s at %.0f bar, %.0f rpm, %.0f C: %s model, contact %s, cavitation %s, deformation %s, thermal %s\n"
                "status             %s%s%s\n"
                "periods            %d (period-map residual %.2e), %d film solves, %.2f s\n",
                d.name.c_str(), (op.outlet_pressure_pa - egm::kAtmosphere_Pa) / 1e5, op.speed_rad_per_s * 30 / egm::kPi,
                op.temperature_k - 273.15, o.film.flow_factors ? "mixed (average-flow)" : "full-film",
                o.contact ? "on" : "off", a.cavitation.c_str(),
                !o.deformation ? "off" : (o.elastic && o.thermal) ? "elastic + thermal" : o.elastic ? "elastic" : "thermal",
                o.thermal ? "on" : "off",
                egm::to_string(r.status),
                r.message.empty() ? "" : ": ", r.message.c_str(), r.periods, r.periodic_error, r.film_solves,
                r.wall_time_s);
  out << b;
}

// The gap at the end of the period and over it.
void print_gap(const egm::Result& r, std::ostream& out) {
  const egm::GapMetrics& g = r.metrics.gaps[0];
  char b[1600];
  std::snprintf(b, sizeof b,
                "gap                h0 %.3f  h1 %.3f  h2 %.3f um (end of period); h min/avg/max %.3f / %.3f / %.3f um\n"
                "                   GNI %.3f (max %.3f), Lambda %.2f, contact %.2f %%, cavitated %.2f %% of the film\n",
                r.snapshot_state.h0_m * 1e6, r.snapshot_state.h1_m * 1e6, r.snapshot_state.h2_m * 1e6, g.h_min_m * 1e6,
                g.h_avg_m * 1e6, g.h_max_m * 1e6, g.gni, g.gni_max, r.metrics.lambda, g.contact_area_percent,
                g.cavitated_area_percent);
  out << b;
}

// The powers, the leakage and the torque of an interface and of the machine.
void print_losses(const egm::Metrics& m, std::ostream& out) {
  char b[1600];
  const egm::GapMetrics& g = m.gaps[0];
  // the machine: the sum over its gaps of count x the gap (Metrics)
  double machine_shear = 0, machine_leakage = 0;
  for (const egm::GapMetrics& x : m.gaps) {
    machine_shear += x.count * x.shear_power_w;
    machine_leakage += x.count * x.leakage_power_w;
  }
  const double machine_torque = m.machine_torque_lateral_n_m;
  std::snprintf(b, sizeof b,
                "                       interface      machine\n"
                "shear power        %10.4g   %10.4g  W\n"
                "leakage power      %10.4g   %10.4g  W\n"
                "total power loss   %10.4g   %10.4g  W\n"
                "drain leakage      %10.4g   %10.4g  l/min   (eta_lat %.2e)\n"
                "lateral torque     %10.4g   %10.4g  N m     (T_nd %.3g)\n"
                "torque breakdown   ideal %.3g N m, lateral gaps %.3g, gear contact %.3g (eta_g 0.94); eta_hm %.4f without journal bearings\n",
                g.shear_power_w, machine_shear, g.leakage_power_w, machine_leakage,
                g.total_power_w, m.machine_total_power_w, g.drain_leakage_m3_per_s * 6e4,
                m.machine_drain_leakage_m3_per_s * 6e4, m.eta_lat, g.torque_n_m,
                machine_torque, m.t_nd, m.torque_ideal_n_m, machine_torque,
                m.torque_gear_contact_n_m, m.eta_hm);
  out << b;
}

// The mesh zones' refinement of the leakage power and the elastic deformation.
void print_zoom_and_deformation(const egm::ModelOptions& o, const egm::Metrics& m, std::ostream& out) {
  char b[1600];
  if (o.zoom.enabled) {
    std::snprintf(b, sizeof b,
                  "leakage power      with the mesh zones refined down to %.3g um cells (%d levels, %d fine solves, %.2f s); "
                  "the face grid alone: %.4g W%s\n",
                  o.zoom.min_cell_m * 1e6, m.zoom_levels, m.zoom_fine_solves, m.zoom_time_s, m.gaps[0].face_grid_leakage_power_w,
                  m.zoom_failures ? " (refinement FAILED at some steps: see the message)" : "");
    out << b;
  }
  if (o.deformation && o.elastic) {
    std::snprintf(b, sizeof b, "elastic deformation %.3f .. %.3f um over the film (bushing + gears, + opens the gap)\n",
                  m.gaps[0].elastic_deformation_min_m * 1e6, m.gaps[0].elastic_deformation_max_m * 1e6);
    out << b;
    if (m.asymmetric()) {
      std::snprintf(b, sizeof b, "                   gap B %.3f .. %.3f um (solid bearing + gears' B faces)\n",
                    m.gaps[1].elastic_deformation_min_m * 1e6, m.gaps[1].elastic_deformation_max_m * 1e6);
      out << b;
    }
  }
}

// Asymmetric balance: both gaps, the machine = A + B (the table of
// print_losses: gap A).
void print_asymmetric_gaps(const egm::Result& r, std::ostream& out) {
  const egm::Metrics& m = r.metrics;
  char b[1600];
  const egm::GapMetrics& A = m.gaps[0];
  const egm::GapMetrics& B = m.gaps[1];
  std::snprintf(b, sizeof b,
                "asymmetric balance: gap A (floating block) above; gap B (solid bearing) h_B %.3f um (end of period)\n"
                "                       gap A        gap B      machine\n"
                "h min / avg / max  %6.3f/%6.3f/%6.3f  %6.3f/%6.3f/%6.3f  um\n"
                "shear power        %10.4g   %10.4g   %10.4g  W\n"
                "leakage power      %10.4g   %10.4g   %10.4g  W\n"
                "total power loss   %10.4g   %10.4g   %10.4g  W\n"
                "drain leakage      %10.4g   %10.4g   %10.4g  l/min\n"
                "lateral torque     %10.4g   %10.4g   %10.4g  N m\n"
                "film force         %10.4g   %10.4g               N (period mean, on the gears' faces)\n"
                "contact force      %10.4g   %10.4g               N (contact area %.2f %% / %.2f %%)\n",
                r.snapshot_state.hb_m * 1e6, A.h_min_m * 1e6, A.h_avg_m * 1e6, A.h_max_m * 1e6, B.h_min_m * 1e6,
                B.h_avg_m * 1e6, B.h_max_m * 1e6, A.shear_power_w, B.shear_power_w, A.shear_power_w + B.shear_power_w,
                A.leakage_power_w, B.leakage_power_w, A.leakage_power_w + B.leakage_power_w, A.total_power_w,
                B.total_power_w, m.machine_total_power_w, A.drain_leakage_m3_per_s * 6e4,
                B.drain_leakage_m3_per_s * 6e4, m.machine_drain_leakage_m3_per_s * 6e4, A.torque_n_m, B.torque_n_m,
                A.torque_n_m + B.torque_n_m, A.film_force_n, B.film_force_n, A.contact_force_n, B.contact_force_n,
                A.contact_area_percent, B.contact_area_percent);
  out << b;
}

// The film temperature, the heat balance and the thermal deformation.
void print_thermal(const egm::ModelOptions& o, const egm::OperatingCondition& op, const egm::Result& r, std::ostream& out) {
  const egm::Metrics& m = r.metrics;
  const egm::GapMetrics& g = m.gaps[0];
  char b[1600];
  std::snprintf(b, sizeof b,
                "film temperature   max %.2f C, mean %.2f C (inlet %.1f C); heat %.4g W = %.4g convected + %.4g into the "
                "solids (balance error %.1e); %d updates, last change %.3g K, %.2f s\n",
                g.max_film_temperature_k - 273.15, g.mean_film_temperature_k - 273.15, op.temperature_k - 273.15,
                g.heat_generated_w, g.heat_convected_w, g.heat_to_solids_w, g.heat_balance_error, m.thermal_updates,
                m.temperature_change_k, r.thermal_time_s);
  out << b;
  if (m.asymmetric()) {
    std::snprintf(b, sizeof b, "                   gap B (solid bearing): max %.2f C, mean %.2f C (above: gap A)\n",
                  m.gaps[1].max_film_temperature_k - 273.15, m.gaps[1].mean_film_temperature_k - 273.15);
    out << b;
  }
  if (o.deformation && o.thermal) {
    std::snprintf(b, sizeof b,
                  "thermal deformation %.3f .. %.3f um over the film (+ opens the gap); face rise above the bulk: "
                  "bushing max %.2f K, gears max %.2f K; last change %.2g um\n",
                  g.thermal_deformation_min_m * 1e6, g.thermal_deformation_max_m * 1e6, m.bushing_face_rise_max_k,
                  m.gear_face_rise_max_k, m.thermal_deformation_change_m * 1e6);
    out << b;
    if (m.asymmetric()) {
      std::snprintf(b, sizeof b, "                   gap B %.3f .. %.3f um (solid bearing + gears' B faces)\n",
                    m.gaps[1].thermal_deformation_min_m * 1e6, m.gaps[1].thermal_deformation_max_m * 1e6);
      out << b;
    }
  }
}

}  // namespace

void print_fixed_gap(const EvaluateArgs& a, const egm::Design& d, const egm::OperatingCondition& op,
                     const egm::FixedGapOptions& opt, const egm::BushingState& s, const egm::FixedGapResult& r,
                     bool gap_b, std::ostream& out) {
  print_fixed_gap_header(a, d, op, opt, s, gap_b, out);
  print_fixed_gap_gears(opt, r, out);
  print_fixed_gap_loads(opt, r, out);
}

void print_machine_of_both_gaps(const egm::FixedGapResult& r, const egm::FixedGapResult& rb, std::ostream& out) {
  // the gears float between the two gaps: at an equilibrium their loads are equal
  const double fa = r.film_force_n + r.contact_force_n, fb = rb.film_force_n + rb.contact_force_n;
  char b[400];
  std::snprintf(b, sizeof b,
                "machine (gap A + gap B): total power %.4g W, drain leakage %.4g l/min, lateral torque %.4g N m\n"
                "gears' axial balance: gap A %.5g N, gap B %.5g N (film + contact); F_A - F_B = %.4g N\n",
                r.total_power_w() + rb.total_power_w(), (r.drain_leakage_m3_per_s + rb.drain_leakage_m3_per_s) * 6e4,
                r.torque_n_m + rb.torque_n_m, fa, fb, fa - fb);
  out << b;
}

void print_full_evaluation(const EvaluateArgs& a, const egm::Design& d, const egm::OperatingCondition& op,
                           const egm::ModelOptions& o, const egm::Result& r, std::ostream& out) {
  print_evaluation_status(a, d, op, o, r, out);
  if (r.status == egm::EvalStatus::Failed) {  // no results: nothing of a failed state is printed as one
    out << "no results       the evaluation failed; " << a.out_dir << "/summary.json says why, history.csv holds the "
        << r.history.size() << " steps it marched\n";
    return;
  }
  if (r.status == egm::EvalStatus::NotPeriodic)  // what a user can do about it
    out << "                   (the metrics below are the last period's; more periods: --max-periods "
        << 2 * a.max_periods << ")\n";
  print_gap(r, out);
  print_losses(r.metrics, out);
  print_zoom_and_deformation(o, r.metrics, out);
  if (r.metrics.asymmetric()) print_asymmetric_gaps(r, out);  // (the table of print_losses: gap A)
  if (o.thermal) print_thermal(o, op, r, out);
  out << "wrote              " << a.out_dir << "/summary.json, history.csv, fields.vtk, {h,p,theta,contact" << (o.thermal ? ",temperature" : "")
      << "}.png and mean_*.png\n";
}

}  // namespace egmopt
