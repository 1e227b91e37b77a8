#include "egmopt/commands.hpp"

#include <cstdio>
#include <filesystem>
#include <cmath>
#include <cstdio>
#include <unistd.h>
#include <fstream>
#include <memory>
#include <sstream>
#include <vector>

#include "egm/design_io.hpp"
#include "egm/ehd.hpp"
#include "egm/evaluate.hpp"
#include "egm/fixed_gap.hpp"
#include "egm/gap.hpp"
#include "egm/gear.hpp"
#include "egm/io.hpp"
#include "refine_option.hpp"

namespace egmopt {

namespace fs = std::filesystem;

static void make_dir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw egm::InputError(dir + ": cannot create output folder: " + ec.message());
}

int run_geometry(const GeometryArgs& a, std::ostream& out) {
  const egm::Design d = egm::load_design(a.design);
  egm::GridOptions opt;
  opt.refine = a.refine;
  check_refine_option(opt);
  make_dir(a.out_dir);
  const egm::GearPair pair(d.gears);
  const double phi = a.angle_deg * egm::kPi / 180;
  const egm::GapGrid g0 = egm::build_gap_grid(d, pair, 0, phi, opt);
  const egm::GapGrid g1 = egm::build_gap_grid(d, pair, 1, phi, opt);
  const std::vector<const egm::GapGrid*> grids{&g0, &g1};
  egm::io::write_geometry_png(a.out_dir + "/geometry.png", d, pair, grids);
  egm::io::write_gap_vtk(a.out_dir + "/geometry.vtk", grids, {});

  // Tooth-space areas and centroids over one pitch (seed Fig. 2.6).
  std::ofstream csv(a.out_dir + "/tooth_spaces.csv");
  csv << "shaft_angle_deg,gear,space,area_mm2,centroid_x_mm,centroid_y_mm\n";
  const int z = pair.gear().teeth();
  const double pitch_deg = 360.0 / z;
  for (int s = 0; s <= 60; ++s) {
    const double ang = a.angle_deg + pitch_deg * s / 60.0;
    for (int g = 0; g < 2; ++g) {
      const auto v = pair.tooth_space_areas(g, ang * egm::kPi / 180);
      for (int k = 0; k < z; ++k)
        csv << ang << ',' << g << ',' << k << ',' << v[k].area_m2 * 1e6 << ',' << v[k].centroid_m.x * 1e3 << ','
            << v[k].centroid_m.y * 1e3 << '\n';
    }
  }
  const egm::Gear& gear = pair.gear();
  char buf[512];
  out << "design        " << d.name << "  (" << d.source_path << ")\n";
  std::snprintf(buf, sizeof buf,
                "gears         z = %d, m = %.3f mm, r_p = %.3f, r_b = %.3f, R = %.3f, r_f = %.3f, r_s = %.3f mm\n"
                "              centre distance %.3f mm, contact ratio %.3f\n"
                "displacement  %.3f cc/rev from the geometry, %.3f stated (%+.2f %%)\n",
                z, d.gears.module_m * 1e3, gear.pitch_radius() * 1e3, gear.base_radius() * 1e3,
                gear.tip_radius() * 1e3, gear.root_radius() * 1e3, gear.bore_radius() * 1e3,
                pair.centre_distance() * 1e3, pair.contact_ratio(), pair.displacement_m3() * 1e6,
                d.stated_displacement_m3 * 1e6,
                100 * (pair.displacement_m3() / d.stated_displacement_m3 - 1));
  out << buf;
  for (const egm::GapGrid* gg : grids) {
    std::snprintf(buf, sizeof buf, "gear %d        grid %d x %d, film %d cells, film area %.1f mm^2, tooth spaces %.1f mm^2\n",
                  gg->gear, gg->grid.n_xi(), gg->grid.n_eta, gg->film_cells(), gg->area_of(egm::GapGrid::kFilm) * 1e6,
                  [&] { double s = 0; for (int k = 0; k < z; ++k) s += gg->area_of(gg->space_patch(k)); return s; }() * 1e6);
    out << buf;
  }
  out << "wrote         " << a.out_dir << "/geometry.png, geometry.vtk, tooth_spaces.csv\n";
  return 0;
}

egm::OperatingCondition parse_operating_condition(const std::string& spec) {
  egm::OperatingCondition op;
  bool have_p = false, have_n = false;
  std::stringstream ss(spec);
  std::string item;
  const std::string valid = "pressure_bar, speed_rpm, inlet_bar, case_bar, temperature_c, case_temperature_c";
  while (std::getline(ss, item, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      throw egm::InputError("--op: '" + item + "': expected key=value (keys: " + valid + ")");
    const std::string key = item.substr(0, eq), val = item.substr(eq + 1);
    double v;
    try {
      std::size_t used = 0;
      v = std::stod(val, &used);
      if (used != val.size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw egm::InputError("--op: " + key + ": expected a number, got '" + val + "'");
    }
    auto need = [&](bool ok, const char* what) {
      if (!ok || !std::isfinite(v)) throw egm::InputError("--op: " + key + ": expected " + what + ", got " + val);
    };
    if (key == "pressure_bar") { need(v >= 0 && v <= 2000, "a delivery pressure in bar (gauge) in [0, 2000]"); op.outlet_pressure_pa = egm::kAtmosphere_Pa + v * 1e5; have_p = true; }
    else if (key == "speed_rpm") { need(v > 0 && v <= 1e5, "a shaft speed in rpm in (0, 1e5]"); op.speed_rad_per_s = v * egm::kPi / 30; have_n = true; }
    else if (key == "inlet_bar") { need(v >= -1 && v <= 2000, "an inlet pressure in bar (gauge) >= -1"); op.inlet_pressure_pa = egm::kAtmosphere_Pa + v * 1e5; }
    else if (key == "case_bar") { need(v >= -1 && v <= 2000, "a case (drain) pressure in bar (gauge) >= -1"); op.case_pressure_pa = egm::kAtmosphere_Pa + v * 1e5; }
    else if (key == "temperature_c") { need(v > -60 && v < 300, "a fluid temperature in C in (-60, 300)"); op.temperature_k = v + 273.15; }
    else if (key == "case_temperature_c") { need(v > -60 && v < 300, "a case (drain) temperature in C in (-60, 300)"); op.case_temperature_k = v + 273.15; }
    else throw egm::InputError("--op: unknown key '" + key + "'; valid keys are: " + valid);
  }
  if (!have_p) throw egm::InputError("--op: missing pressure_bar (delivery pressure, bar gauge)");
  if (!have_n) throw egm::InputError("--op: missing speed_rpm (shaft speed)");
  if (op.outlet_pressure_pa < op.inlet_pressure_pa)
    throw egm::InputError("--op: pressure_bar: expected a delivery pressure >= inlet_bar (pump mode)");
  return op;
}

// --fixed-gap-um H0,H1,H2[,HB]: gap A's bushing state and, for an asymmetric
// machine, gap B's uniform gap (hb_m < 0 if not given).
struct FixedGapSpec {
  egm::BushingState a;
  double hb_m = -1;
};
static FixedGapSpec parse_fixed_gap(const std::string& spec) {
  std::stringstream ss(spec);
  std::string item;
  std::vector<double> v;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      const double x = std::stod(item, &used);
      if (used != item.size() || !(x > 0) || x > 1000) throw std::invalid_argument("range");
      v.push_back(x);
    } catch (const std::exception&) {
      throw egm::InputError("--fixed-gap-um: expected positive gaps in um (h0,h1,h2 at T0,T1,T2, and h_B for an "
                            "asymmetric machine), got '" + spec + "'");
    }
  }
  if (v.size() != 3 && v.size() != 4)
    throw egm::InputError("--fixed-gap-um: expected three values h0,h1,h2 in um (four with h_B, gap B of an "
                          "asymmetric machine), got " + std::to_string(v.size()));
  FixedGapSpec s;
  s.a.h0_m = v[0] * 1e-6;
  s.a.h1_m = v[1] * 1e-6;
  s.a.h2_m = v[2] * 1e-6;
  if (v.size() == 4) s.hb_m = v[3] * 1e-6;
  return s;
}

static egm::ZoomOptions zoom_options(const EvaluateArgs& a) {
  egm::ZoomOptions z;
  z.enabled = !a.no_zoom && a.cavitation != "swift-stieber";  // (the zones need a mass-conserving balance)
  if (!(a.zoom_min_cell_um >= 0.1 && a.zoom_min_cell_um <= 1000))
    throw egm::InputError("--zoom-min-cell-um: expected a length in [0.1, 1000] um");
  z.min_cell_m = a.zoom_min_cell_um * 1e-6;
  return z;
}

static int run_full_evaluation(const EvaluateArgs& a, const egm::Design& d, const egm::OperatingCondition& op,
                               std::ostream& out);


// --linear-solver and --cavitation into the film options.
static void film_solver_options(const EvaluateArgs& a, egm::FilmOptions& f) {
  const auto solver = egm::from_name(egm::kLinearSolvers, a.linear_solver);
  if (!solver)
    throw egm::InputError("--linear-solver: unknown '" + a.linear_solver + "'; valid: " + egm::joined_names(egm::kLinearSolvers));
  f.linear_solver = *solver;
  const auto cavitation = egm::from_name(egm::kCavitationModels, a.cavitation);
  if (!cavitation)
    throw egm::InputError("--cavitation: unknown '" + a.cavitation + "'; valid: " + egm::joined_names(egm::kCavitationModels));
  f.cavitation = *cavitation;
}

// The FE influence matrices of the design (built once, then from the cache).
static std::shared_ptr<const egm::DeformationModel> deformation_model(const egm::Design& d, bool quiet, std::ostream& out) {
  egm::StructureOptions so;
  so.cache_dir = egm::default_structure_cache_dir();
  if (!quiet) std::fprintf(stderr, "deformation: influence matrices (cached in %s) ...\n", so.cache_dir.c_str());
  auto model = std::make_shared<egm::DeformationModel>(d, so);
  if (!model->ok()) throw std::runtime_error("structure model failed: " + model->report());
  out << "deformation: " << model->report() << '\n';
  return model;
}


// The printed report of one fixed-gap evaluation (gap B: the solid bearing's films).
static void print_fixed_gap(const EvaluateArgs& a, const egm::Design& d, const egm::OperatingCondition& op,
                            const egm::FixedGapOptions& opt, const egm::BushingState& s, const egm::FixedGapResult& r,
                            bool gap_b, std::ostream& out) {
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
  row("viscous torque", g0.torque_nm, g1.torque_nm, 1, "N m");
  row("film force", g0.film_force_n, g1.film_force_n, 1, "N");
  std::snprintf(b, sizeof b, "film force point   (%.3f, %.3f) mm; cavitated %.2f %% of the film; net flow error %.2e of drain leakage\n"
                "asperity contact   %.4g N at (%.3f, %.3f) mm, %.2f %% of the film area, friction %.4g W\n",
                r.film_force_point_m.x * 1e3, r.film_force_point_m.y * 1e3, 100 * r.cavitated_area_fraction, r.net_flow_error,
                r.contact_force_n, r.contact_force_point_m.x * 1e3, r.contact_force_point_m.y * 1e3,
                100 * r.contact_area_fraction, r.contact_friction_power_w);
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

int run_evaluate(const EvaluateArgs& a, std::ostream& out) {
  const egm::Design d = egm::load_design(a.design);
  const egm::OperatingCondition op = parse_operating_condition(a.op);
  if (a.fixed_gap_um.empty()) return run_full_evaluation(a, d, op, out);
  const FixedGapSpec spec = parse_fixed_gap(a.fixed_gap_um);
  if (spec.hb_m > 0 && !d.asymmetric())
    throw egm::InputError("--fixed-gap-um: a fourth value (h_B, gap B) is for asymmetric machines ([machine] balance = "
                          "\"asymmetric\"); " + a.design + " is symmetric: give h0,h1,h2");
  egm::FixedGapOptions opt;
  opt.grid.refine = a.refine;
  check_refine_option(opt.grid);
  opt.zoom = zoom_options(a);
  opt.film.flow_factors = !a.full_film;
  opt.contact = !(a.full_film || a.no_contact);
  opt.thermal = !a.isothermal;
  film_solver_options(a, opt.film);
  make_dir(a.out_dir);
  if (!a.no_deformation) opt.deformation = deformation_model(d, a.quiet, out);
  const double phi = a.angle_deg * egm::kPi / 180;
  const egm::FixedGapResult r = egm::evaluate_fixed_gap(d, op, spec.a, phi, opt);
  egm::io::write_fixed_gap_outputs(a.out_dir, d, op, spec.a, phi, r);
  print_fixed_gap(a, d, op, opt, spec.a, r, false, out);
  out << "wrote " << a.out_dir << "/summary.json, fields.vtk, {h,p,theta,contact,shear,radial_flux,film_parameter}.png\n";
  bool ok = r.ok;
  if (!r.ok) out << "evaluation FAILED: " << r.message << '\n';
  if (d.asymmetric() && spec.hb_m <= 0)
    out << "(asymmetric machine: the above is gap A; give h_B as a fourth value for gap B too)\n";
  if (spec.hb_m > 0) {
    egm::BushingState sb;
    sb.h0_m = sb.h1_m = sb.h2_m = spec.hb_m;
    egm::FixedGapOptions ob = opt;
    ob.solid_bearing_gap = true;
    const egm::FixedGapResult rb = egm::evaluate_fixed_gap(d, op, sb, phi, ob);
    const std::string dir_b = a.out_dir + "/gap_b";
    make_dir(dir_b);
    egm::io::write_fixed_gap_outputs(dir_b, d, op, sb, phi, rb);
    out << '\n';
    print_fixed_gap(a, d, op, ob, sb, rb, true, out);
    out << "wrote " << dir_b << "/summary.json, fields.vtk, {h,p,theta,contact,shear,radial_flux,film_parameter}.png\n";
    // the gears float between the two gaps: at an equilibrium their loads are equal
    const double fa = r.film_force_n + r.contact_force_n, fb = rb.film_force_n + rb.contact_force_n;
    char b[400];
    std::snprintf(b, sizeof b,
                  "machine (gap A + gap B): total power %.4g W, drain leakage %.4g l/min, lateral torque %.4g N m\n"
                  "gears' axial balance: gap A %.5g N, gap B %.5g N (film + contact); F_A - F_B = %.4g N\n",
                  r.total_power_w() + rb.total_power_w(), (r.drain_leakage_m3_per_s + rb.drain_leakage_m3_per_s) * 6e4,
                  r.torque_nm + rb.torque_nm, fa, fb, fa - fb);
    out << b;
    if (!rb.ok) out << "gap B evaluation FAILED: " << rb.message << '\n';
    ok = ok && rb.ok;
  }
  return ok ? 0 : 1;
}

}  // namespace egmopt

namespace egmopt {

// A one-line progress bar on stderr, only when it is a terminal.
class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : on_(enabled && isatty(fileno(stderr))) {}
  ~ProgressBar() { if (on_) std::fprintf(stderr, "\r%*s\r", 100, ""); }
  void update(double f, const std::string& label) {
    if (!on_) return;
    const int w = 40, k = static_cast<int>(f * w + 0.5);
    std::fprintf(stderr, "\r[%.*s%*s] %3.0f%%  %-40s", k, "########################################", w - k, "",
                 100 * f, label.c_str());
    std::fflush(stderr);
  }
 private:
  bool on_;
};

static int run_full_evaluation(const EvaluateArgs& a, const egm::Design& d, const egm::OperatingCondition& op,
                               std::ostream& out) {
  egm::ModelOptions o;
  o.grid.refine = a.refine;
  check_refine_option(o.grid, kMaxFullEvaluationRefine);
  o.zoom = zoom_options(a);
  o.film.flow_factors = !a.full_film;
  o.contact = !(a.full_film || a.no_contact);
  o.steps_per_period = a.steps_per_period;
  o.max_periods = a.max_periods;
  o.max_step_iterations = a.max_step_iterations;
  o.thermal = !a.isothermal;
  film_solver_options(a, o.film);
  std::string err;
  if (!o.IsValid(&err)) throw egm::InputError("evaluate: " + err);
  make_dir(a.out_dir);
  if (a.thermal_deformation && a.isothermal) throw egm::InputError("--thermal-deformation needs the thermal model (drop --isothermal)");
  if (a.deformation || a.thermal_deformation) o.deformation = deformation_model(d, a.quiet, out);
  o.elastic = a.deformation;
  ProgressBar bar(!a.quiet);
  o.on_progress = [&](double f, const std::string& label) { bar.update(f, label); };
  const egm::Result r = egm::evaluate(d, op, o);
  bar.update(1.0, "writing outputs");
  egm::io::write_evaluation_outputs(a.out_dir, d, op, o, r);
  const egm::Metrics& m = r.metrics;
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
                r.wall_time_in_seconds);
  out << b;
  if (r.status == egm::EvalStatus::Failed) {  // no results: nothing of a failed state is printed as one
    out << "no results       the evaluation failed; " << a.out_dir << "/summary.json says why, history.csv holds the "
        << r.history.size() << " steps it marched\n";
    return 1;
  }
  if (r.status == egm::EvalStatus::NotPeriodic)  // what a user can do about it
    out << "                   (the metrics below are the last period's; more periods: --max-periods "
        << 2 * a.max_periods << ")\n";
  std::snprintf(b, sizeof b,
                "gap                h0 %.3f  h1 %.3f  h2 %.3f um (end of period); h min/avg/max %.3f / %.3f / %.3f um\n"
                "                   GNI %.3f (max %.3f), Lambda %.2f, contact %.2f %%, cavitated %.2f %% of the film\n",
                r.snapshot_state.h0_m * 1e6, r.snapshot_state.h1_m * 1e6, r.snapshot_state.h2_m * 1e6, m.h_min_m * 1e6,
                m.h_avg_m * 1e6, m.h_max_m * 1e6, m.gni, m.gni_max, m.lambda, m.contact_area_percent,
                m.cavitated_area_percent);
  out << b;
  // machine = interfaces x the interface, or (asymmetric) gap A + gap B
  const double machine_shear = m.asymmetric ? m.gap_a.shear_power_w + m.gap_b.shear_power_w : m.shear_power_w * d.interfaces;
  const double machine_leakage =
      m.asymmetric ? m.gap_a.leakage_power_w + m.gap_b.leakage_power_w : m.leakage_power_w * d.interfaces;
  const double machine_torque = m.machine_torque_lateral_nm;
  std::snprintf(b, sizeof b,
                "                       interface      machine\n"
                "shear power        %10.4g   %10.4g  W\n"
                "leakage power      %10.4g   %10.4g  W\n"
                "total power loss   %10.4g   %10.4g  W\n"
                "drain leakage      %10.4g   %10.4g  l/min   (eta_lat %.2e)\n"
                "lateral torque     %10.4g   %10.4g  N m     (T_nd %.3g)\n"
                "torque breakdown   ideal %.3g N m, lateral gaps %.3g, gear contact %.3g (eta_g 0.94); eta_hm %.4f without journal bearings\n",
                m.shear_power_w, machine_shear, m.leakage_power_w, machine_leakage,
                m.total_power_w, m.machine_total_power_w, m.drain_leakage_m3_per_s * 6e4,
                m.machine_drain_leakage_m3_per_s * 6e4, m.eta_lat, m.torque_lateral_nm,
                machine_torque, m.t_nd, m.torque_ideal_nm, machine_torque,
                m.torque_gear_contact_nm, m.eta_hm);
  out << b;
  if (o.zoom.enabled) {
    std::snprintf(b, sizeof b,
                  "leakage power      with the mesh zones refined down to %.3g um cells (%d levels, %d fine solves, %.2f s); "
                  "the face grid alone: %.4g W%s\n",
                  o.zoom.min_cell_m * 1e6, m.zoom_levels, m.zoom_fine_solves, m.zoom_time_s, m.face_grid_leakage_power_w,
                  m.zoom_failures ? " (refinement FAILED at some steps: see the message)" : "");
    out << b;
  }
  if (o.deformation && o.elastic) {
    std::snprintf(b, sizeof b, "elastic deformation %.3f .. %.3f um over the film (bushing + gears, + opens the gap)\n",
                  m.elastic_deformation_min_m * 1e6, m.elastic_deformation_max_m * 1e6);
    out << b;
    if (m.asymmetric) {
      std::snprintf(b, sizeof b, "                   gap B %.3f .. %.3f um (solid bearing + gears' B faces)\n",
                    m.gap_b.elastic_deformation_min_m * 1e6, m.gap_b.elastic_deformation_max_m * 1e6);
      out << b;
    }
  }
  if (m.asymmetric) {  // asymmetric balance: both gaps, the machine = A + B (the table above: gap A)
    const egm::GapMetrics& A = m.gap_a;
    const egm::GapMetrics& B = m.gap_b;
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
                  B.drain_leakage_m3_per_s * 6e4, m.machine_drain_leakage_m3_per_s * 6e4, A.torque_nm, B.torque_nm,
                  A.torque_nm + B.torque_nm, A.film_force_n, B.film_force_n, A.contact_force_n, B.contact_force_n,
                  A.contact_area_percent, B.contact_area_percent);
    out << b;
  }
  if (o.thermal) {
    std::snprintf(b, sizeof b,
                  "film temperature   max %.2f C, mean %.2f C (inlet %.1f C); heat %.4g W = %.4g convected + %.4g into the "
                  "solids (balance error %.1e); %d updates, last change %.3g K, %.2f s\n",
                  m.max_film_temperature_k - 273.15, m.mean_film_temperature_k - 273.15, op.temperature_k - 273.15,
                  m.heat_generated_w, m.heat_convected_w, m.heat_to_solids_w, m.heat_balance_error, m.thermal_updates,
                  m.temperature_change_k, r.thermal_time_in_seconds);
    out << b;
    if (m.asymmetric) {
      std::snprintf(b, sizeof b, "                   gap B (solid bearing): max %.2f C, mean %.2f C (above: gap A)\n",
                    m.gap_b.max_film_temperature_k - 273.15, m.gap_b.mean_film_temperature_k - 273.15);
      out << b;
    }
    if (o.deformation && o.thermal) {
      std::snprintf(b, sizeof b,
                    "thermal deformation %.3f .. %.3f um over the film (+ opens the gap); face rise above the bulk: "
                    "bushing max %.2f K, gears max %.2f K; last change %.2g um\n",
                    m.thermal_deformation_min_m * 1e6, m.thermal_deformation_max_m * 1e6, m.bushing_face_rise_max_k,
                    m.gear_face_rise_max_k, m.thermal_deformation_change_m * 1e6);
      out << b;
      if (m.asymmetric) {
        std::snprintf(b, sizeof b, "                   gap B %.3f .. %.3f um (solid bearing + gears' B faces)\n",
                      m.gap_b.thermal_deformation_min_m * 1e6, m.gap_b.thermal_deformation_max_m * 1e6);
        out << b;
      }
    }
  }
  out << "wrote              " << a.out_dir << "/summary.json, history.csv, fields.vtk, {h,p,theta,contact" << (o.thermal ? ",temperature" : "")
      << "}.png and mean_*.png\n";
  return r.status == egm::EvalStatus::Failed ? 1 : 0;
}

}  // namespace egmopt
