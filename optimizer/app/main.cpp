// egmopt command line: parse, call the library, report. Exit codes: 0 ok,
// 1 failure while running, 2 bad input (nothing run).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "egm/input_error.hpp"
#include "egmopt/commands.hpp"
#include "egmopt/huge_pages.hpp"
#include "egmopt/study.hpp"
#include "egmopt/sweep.hpp"

namespace {

// The verbs' arguments, filled by the parser.
struct Verbs {
  egmopt::GeometryArgs geo;
  egmopt::EvaluateArgs ev;
  egmopt::SweepArgs sw;
  egmopt::OptimizeArgs op;
};

CLI::App* add_geometry(CLI::App& app, egmopt::GeometryArgs& geo) {
  auto* g = app.add_subcommand("geometry", "Picture and check a design's gap geometry at a shaft angle");
  g->add_option("design", geo.design, "design file (TOML)")->required();
  g->add_option("--angle", geo.angle_deg, "shaft angle in degrees")->default_val(0.0);
  g->add_option("--out", geo.out_dir, "output folder")->default_val("out/geometry");
  g->add_option("--refine", geo.refine, "grid refinement level (each level: 4x cells)")->default_val(0);
  g->add_option("--balance-op", geo.balance_op, "operating condition of the nominal balance's face load")
      ->default_val("pressure_bar=100,speed_rpm=1000");
  g->add_option("--balance-gap-um", geo.balance_gap_um, "uniform gap of the nominal balance's face load (um)")
      ->default_val(3.0);
  g->add_option("--over-balance-percent", geo.over_balance_percent, "the nominal balance's HP area above the face load's")
      ->default_val(3.0);
  return g;
}

CLI::App* add_evaluate(CLI::App& app, egmopt::EvaluateArgs& ev) {
  auto* e = app.add_subcommand("evaluate", "What-if evaluation of one design at one operating condition");
  e->add_option("design", ev.design, "design file (TOML)")->required();
  e->add_option("--op", ev.op, "operating condition: pressure_bar=P,speed_rpm=N[,inlet_bar=..,case_bar=..,temperature_c=..]")->required();
  e->add_option("--fixed-gap-um", ev.fixed_gap_um, "hold the bushing at h0,h1,h2 (um at T0,T1,T2) instead of balancing it");
  e->add_option("--angle", ev.angle_deg, "shaft angle in degrees")->default_val(0.0);
  e->add_option("--out", ev.out_dir, "output folder")->default_val("out/evaluate");
  e->add_option("--refine", ev.refine, "grid refinement level (each level: 4x cells)")->default_val(0);
  e->add_flag("--full-film", ev.full_film, "full-film model: smooth surfaces (no flow factors), no asperity contact");
  e->add_flag("--no-contact", ev.no_contact, "switch asperity contact off (keeps the flow factors)");
  e->add_flag("--no-deformation", ev.no_deformation, "fixed gap: rigid surfaces (no FE model); deformation is on by default");
  e->add_flag("--deformation", ev.deformation, "full evaluation: couple the elastic deformation (experimental, see README), and the thermal deformation when thermal is on");
  e->add_flag("--thermal-deformation", ev.thermal_deformation, "full evaluation: the thermal deformation of bushing and gears alone (FE model; elastically rigid)");
  e->add_option("--steps-per-period", ev.steps_per_period, "march steps per tooth pitch (must divide 32 x 2^refine)")->default_val(16);
  e->add_option("--max-periods", ev.max_periods, "period-map iterations before giving up")->default_val(10);
  e->add_option("--max-step-iterations", ev.max_step_iterations, "Newton (and EHD) iterations of one implicit step before it is split")->default_val(12);
  e->add_flag("--quiet", ev.quiet, "no progress bar");
  e->add_flag("--isothermal", ev.isothermal, "switch the thermal model off (film at the inlet temperature); thermal is on by default");
  e->add_flag("--no-zoom", ev.no_zoom, "leakage power from the face grid alone: no refinement of the mesh zones (see README, Accuracy)");
  e->add_option("--zoom-min-cell-um", ev.zoom_min_cell_um, "smallest cell of the mesh zones' refinement (um): the cut-off of the lands' flow")->default_val(5.0);
  e->add_option("--linear-solver", ev.linear_solver, "cholmod | umfpack | cg")->default_val("cholmod");
  e->add_option("--cavitation", ev.cavitation, "jfo (mass-conserving) | swift-stieber | none")->default_val("jfo");
  return e;
}

CLI::App* add_sweep(CLI::App& app, egmopt::SweepArgs& sw) {
  auto* w = app.add_subcommand("sweep", "Run a sweep study (grids of gaps or operating conditions) from a study file");
  w->add_option("study", sw.study, "study file (TOML), e.g. studies/case1a_load_support.toml")->required();
  w->add_flag("--quiet", sw.quiet, "no progress display");
  w->add_option("--threads", sw.threads, "worker threads (0 = all cores)")->default_val(0);
  return w;
}

CLI::App* add_optimize(CLI::App& app, egmopt::OptimizeArgs& op) {
  auto* o = app.add_subcommand("optimize", "Run an optimization study (design variables, objectives, algorithm) and export its Pareto front");
  o->add_option("study", op.study, "study file (TOML), e.g. studies/case3_water_balance.toml")->required();
  o->add_flag("--resume", op.resume, "continue a stopped study from its evaluation log (nothing finished is re-run)");
  o->add_flag("--restart", op.restart, "start the study over (the earlier log is kept, renamed)");
  o->add_option("--threads", op.threads, "worker threads (0 = all cores)")->default_val(0);
  o->add_option("--max-evaluations", op.max_evaluations, "override the study's budget of distinct designs")->default_val(0);
  o->add_flag("--quiet", op.quiet, "no progress bar");
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  egmopt::restart_with_huge_pages(argv);  // (returns at once when it does not apply)
  CLI::App app{"egmopt - lateral lubricating interface of external gear machines: evaluate and optimize"};
  app.require_subcommand(1);
  Verbs v;
  const CLI::App* g = add_geometry(app, v.geo);
  const CLI::App* e = add_evaluate(app, v.ev);
  const CLI::App* w = add_sweep(app, v.sw);
  const CLI::App* o = add_optimize(app, v.op);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& err) {
    const int rc = app.exit(err);
    return rc == 0 ? 0 : 2;
  }
  try {
    if (*g) return egmopt::run_geometry(v.geo, std::cout);
    if (*e) return egmopt::run_evaluate(v.ev, std::cout);
    if (*w) return egmopt::run_sweep(v.sw, std::cout);
    if (*o) return egmopt::run_optimize(v.op, std::cout);
  } catch (const egm::InputError& err) {
    std::cerr << "egmopt: error: " << err.what() << '\n';
    return 2;
  } catch (const std::exception& err) {
    std::cerr << "egmopt: failed: " << err.what() << '\n';
    return 1;
  }
  return 0;
}
