// `egmopt evaluate`: one design at one operating condition, either at a
// fixed gap (--fixed-gap-um: the film, contact and couplings of a given
// bushing state; for an asymmetric machine also gap B) or in full (the march
// to the periodic state of the balanced bushing). The printed reports are in
// evaluation_report.cpp.
#include "egmopt/commands.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "egm/design_io.hpp"
#include "egm/ehd.hpp"
#include "egm/evaluate.hpp"
#include "egm/fixed_gap.hpp"
#include "egm/io.hpp"
#include "evaluation_report.hpp"
#include "output_dir.hpp"
#include "refine_option.hpp"

namespace egmopt {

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

namespace {

// --fixed-gap-um H0,H1,H2[,HB]: gap A's bushing state and, for an asymmetric
// machine, gap B's uniform gap (hb_m < 0 if not given).
struct FixedGapSpec {
  egm::BushingState a;
  double hb_m = -1;
};
FixedGapSpec parse_fixed_gap(const std::string& spec) {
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

egm::ZoomOptions zoom_options(const EvaluateArgs& a) {
  egm::ZoomOptions z;
  z.enabled = !a.no_zoom && a.cavitation != "swift-stieber";  // (the zones need a mass-conserving balance)
  if (!(a.zoom_min_cell_um >= 0.1 && a.zoom_min_cell_um <= 1000))
    throw egm::InputError("--zoom-min-cell-um: expected a length in [0.1, 1000] um");
  z.min_cell_m = a.zoom_min_cell_um * 1e-6;
  return z;
}

// --linear-solver and --cavitation into the film options.
void film_solver_options(const EvaluateArgs& a, egm::FilmOptions& f) {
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
std::shared_ptr<const egm::DeformationModel> deformation_model(const egm::Design& d, bool quiet, std::ostream& out) {
  egm::StructureOptions so;
  so.cache_dir = egm::default_structure_cache_dir();
  if (!quiet) std::fprintf(stderr, "deformation: influence matrices (cached in %s) ...\n", so.cache_dir.c_str());
  auto model = std::make_shared<egm::DeformationModel>(d, so);
  if (!model->ok()) throw std::runtime_error("structure model failed: " + model->report());
  out << "deformation: " << model->report() << '\n';
  return model;
}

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

// The options of a fixed-gap evaluation.
egm::FixedGapOptions fixed_gap_options(const EvaluateArgs& a) {
  egm::FixedGapOptions opt;
  opt.grid.refine = a.refine;
  check_refine_option(opt.grid);
  opt.zoom = zoom_options(a);
  opt.film.flow_factors = !a.full_film;
  opt.contact = !(a.full_film || a.no_contact);
  opt.thermal = !a.isothermal;
  film_solver_options(a, opt.film);
  return opt;
}

// Gap B of an asymmetric machine at the uniform gap h_B (in OUT/gap_b), then
// the machine of both gaps; false if gap B's evaluation failed.
bool run_gap_b(const EvaluateArgs& a, const egm::Design& d, const egm::OperatingCondition& op,
               const egm::FixedGapOptions& opt, double hb_m, double phi, const egm::FixedGapResult& r, std::ostream& out) {
  egm::BushingState sb;
  sb.h0_m = sb.h1_m = sb.h2_m = hb_m;
  egm::FixedGapOptions ob = opt;
  ob.solid_bearing_gap = true;
  const egm::FixedGapResult rb = egm::evaluate_fixed_gap(d, op, sb, phi, ob);
  const std::string dir_b = a.out_dir + "/gap_b";
  make_dir(dir_b);
  egm::io::write_fixed_gap_outputs(dir_b, d, op, sb, phi, rb);
  out << '\n';
  print_fixed_gap(a, d, op, ob, sb, rb, true, out);
  out << "wrote " << dir_b << "/summary.json, fields.vtk, {h,p,theta,contact,shear,radial_flux,film_parameter}.png\n";
  print_machine_of_both_gaps(r, rb, out);
  if (!rb.ok) out << "gap B evaluation FAILED: " << rb.message << '\n';
  return rb.ok;
}

int run_fixed_gap_evaluation(const EvaluateArgs& a, const egm::Design& d, const egm::OperatingCondition& op,
                             std::ostream& out) {
  const FixedGapSpec spec = parse_fixed_gap(a.fixed_gap_um);
  if (spec.hb_m > 0 && !d.asymmetric())
    throw egm::InputError("--fixed-gap-um: a fourth value (h_B, gap B) is for asymmetric machines ([machine] balance = "
                          "\"asymmetric\"); " + a.design + " is symmetric: give h0,h1,h2");
  egm::FixedGapOptions opt = fixed_gap_options(a);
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
  if (spec.hb_m > 0) ok = run_gap_b(a, d, op, opt, spec.hb_m, phi, r, out) && ok;
  return ok ? 0 : 1;
}

// The options of a full evaluation (checked: InputError).
egm::ModelOptions full_evaluation_options(const EvaluateArgs& a) {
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
  return o;
}

int run_full_evaluation(const EvaluateArgs& a, const egm::Design& d, const egm::OperatingCondition& op,
                        std::ostream& out) {
  egm::ModelOptions o = full_evaluation_options(a);
  make_dir(a.out_dir);
  if (a.thermal_deformation && a.isothermal) throw egm::InputError("--thermal-deformation needs the thermal model (drop --isothermal)");
  if (a.deformation || a.thermal_deformation) o.deformation = deformation_model(d, a.quiet, out);
  o.elastic = a.deformation;
  ProgressBar bar(!a.quiet);
  o.on_progress = [&](double f, const std::string& label) { bar.update(f, label); };
  const egm::Result r = egm::evaluate(d, op, o);
  bar.update(1.0, "writing outputs");
  egm::io::write_evaluation_outputs(a.out_dir, d, op, o, r);
  print_full_evaluation(a, d, op, o, r, out);
  return r.status == egm::EvalStatus::Failed ? 1 : 0;
}

}  // namespace

int run_evaluate(const EvaluateArgs& a, std::ostream& out) {
  const egm::Design d = egm::load_design(a.design);
  const egm::OperatingCondition op = parse_operating_condition(a.op);
  if (a.fixed_gap_um.empty()) {
    egm::require_balance(d);
    return run_full_evaluation(a, d, op, out);
  }
  return run_fixed_gap_evaluation(a, d, op, out);
}

}  // namespace egmopt
