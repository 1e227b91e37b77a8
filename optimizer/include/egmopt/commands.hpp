#pragma once
// The command-line verbs as library functions (so tests can call them): each
// runs one verb and writes its report to `out`. InputError for bad input.
#include <ostream>
#include <string>

#include "egm/design.hpp"

namespace egmopt {

struct GeometryArgs {
  std::string design, out_dir = "out/geometry";
  double angle_deg = 0;
  int refine = 0;
  // The nominal balance: the face's hydrostatic load at a uniform gap over a
  // pitch at this operating condition, carried at this over-balance.
  std::string balance_op = "pressure_bar=100,speed_rpm=1000";
  double balance_gap_um = 3, over_balance_percent = 3;
};
int run_geometry(const GeometryArgs& a, std::ostream& out);

struct EvaluateArgs {
  std::string design, op, fixed_gap_um, out_dir = "out/evaluate", linear_solver = "cholmod", cavitation = "jfo";
  double angle_deg = 0;
  int refine = 0;
  bool full_film = false;
  bool no_contact = false;
  bool no_deformation = false;    // fixed gap: deformation is on unless this
  bool deformation = false;       // full evaluation: deformation only with this (experimental)
  bool thermal_deformation = false;  // full evaluation: thermal deformation only (FE model, elastically rigid)
  int steps_per_period = 16;
  int max_periods = 10;
  int max_step_iterations = 12;
  bool isothermal = false;  // thermal model off (it is on by default)
  bool no_zoom = false;     // the leakage power from the face grid alone (no mesh-zone refinement)
  double zoom_min_cell_um = 5.0;  // the mesh zones' smallest cell (egm/zoom.hpp)
  bool quiet = false;  // no progress bar
};
int run_evaluate(const EvaluateArgs& a, std::ostream& out);

// "pressure_bar=P,speed_rpm=N[,inlet_bar=..,case_bar=..,temperature_c=..]";
// pressures in bar gauge. InputError naming the key on bad input.
egm::OperatingCondition parse_operating_condition(const std::string& spec);

}  // namespace egmopt
