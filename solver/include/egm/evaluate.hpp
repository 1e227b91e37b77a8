#pragma once
// The whole public contract of the solver (docs/architecture.md): one design x one
// operating condition -> the converged, periodic behaviour of the lateral gap.
//
// At each shaft angle the bushing's three rigid degrees of freedom (h0, h1, h2
// at T0, T1, T2) obey force and moment equilibrium (docs/model.md §11): film
// pressure + tooth spaces and grooves under the face + asperity contact
// against the balance areas. Squeeze velocities follow from it; the motion is
// marched over the shaft angle by backward Euler (implicit: the film's
// squeeze damping and the contact stiffness make it stiff at small gaps) and
// the periodic steady state (one tooth pitch) is found by a Newton/Broyden
// iteration on the period map (docs/model.md §12). Metrics are averaged over the
// last period (§13).
//
// Asymmetric machines (Design::balance, Case 2, seed Ch. 7): the state is
// (h0, h1, h2, h_B), h_B the uniform rigid gap between the gears and a solid
// bearing on the other side (gap B, solved with each step for both gears);
// the fourth equation is the gears' axial equilibrium (gap A's film + contact
// force on the gears = gap B's), the casing friction sees the block's
// absolute velocity dh_A(centroid)/dt + dh_B/dt, the implicit step and the
// period map are 4 x 4. Symmetric designs run the 3-DOF path unchanged.
#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "egm/contact.hpp"
#include "egm/design.hpp"
#include "egm/film.hpp"
#include "egm/fixed_gap.hpp"
#include "egm/zoom.hpp"
#include "egm/gap.hpp"
#include "egm/names.hpp"
#include "egm/thermal.hpp"

namespace egm {

class DeformationModel;

// The march's state at a period boundary, all it needs to go on marching
// (ModelOptions::restart): the bushing's gaps and rates, and what each step
// of the period carries from one period to the next -- its elastic
// deformation, its film temperatures and its thermal deformation, per step
// and face (gap A's drive and driven gear, then, asymmetric, gap B's; empty
// where the model has none) -- and the solids' face temperature rises that
// the thermal deformation comes from. JFO warm starts are not state (they
// only speed the solves up) and are not kept.
struct MarchState {
  using Faces = std::array<std::vector<double>, 4>;
  BushingState bushing;
  std::vector<Faces> elastic_deformation_m, film_temperature_k, thermal_deformation_m;  // [step][face], per cell
  std::array<std::vector<double>, 2> bearing_face_rise_k;  // per gap: the bushing's (A), the solid bearing's (B) face panels (K)
  Faces gear_face_rise_k;                                  // per face: the gear's face panels (K)
};

// A load on the bushing along z and its first moments (the residual's
// components): force (N), sum of F y (N m, the moment about the x axis)
// and sum of F x (N m, minus the moment about the y axis).
struct AxialLoad {
  double force_n = 0, first_moment_y_nm = 0, first_moment_x_nm = 0;
};

struct ModelOptions {
  GridOptions grid;
  FilmOptions film;                     // flow_factors (mixed) and cavitation (FilmOptions': none; egmopt evaluate and studies: JFO)
  bool contact = true;                  // asperity contact (off: full film, no contact)
  // Elastic deformation through this model's influence matrices (null =
  // rigid): h = h_rigid + h_shape + u(p), iterated inside each step's Newton.
  std::shared_ptr<const DeformationModel> deformation;
  // With a deformation model: the elastic part (the EHD iteration above) and
  // the thermal part (with thermal on: the solids' face temperature rise of
  // the lumped law of egm/thermal.hpp, q L / k above the bulk, falling
  // linearly over L into the solid, through the thermal influence matrices;
  // updated with the temperatures, once per period, from the period average
  // of the heat fluxes -- in the bushing frame for the bushing, over the
  // revolution (rings) for the gears; h = h_rigid + h_shape + u(p) + u_T).
  bool elastic = true;
  bool thermal_deformation = true;
  double ehd_relaxation = 0.6;
  double ehd_tolerance_m = 2e-9;        // a step is converged when u changes less than this
  int max_ehd_iterations = 20;          // deformation updates of one implicit step (Anderson-accelerated)
  // March steps per period (one tooth pitch, 360/z degrees). Must divide the
  // grid's cells per pitch so that each step turns the gear grid by whole
  // cells (the period-averaged fields are then exact on the grid).
  int steps_per_period = 16;
  int max_periods = 10;                 // period-map iterations
  // Periodic steady state: max |h_k(start of period) - h_k(end)| <= tol * mean h.
  double periodic_tolerance = 2e-3;
  int max_step_iterations = 12;         // Newton iterations of one implicit step
  double step_tolerance = 1e-4;         // force/moment residual / balance force
  double initial_gap_m = 5e-6;          // uniform start
  // Start of the march (h0, h1, h2; with quasi_static_start off also their
  // rates, as the first step's predictor) instead of the uniform
  // initial_gap_m: e.g. the previous operating condition's final state
  // (Result::snapshot_state) in a sequence (seed §7.2). Only the state is
  // carried: temperatures, deformation and JFO warm starts begin afresh.
  // Absent: the uniform gap, as before.
  std::optional<BushingState> initial_state;
  // Restart: go on marching from a state the march reported
  // (Result::end_state): the bushing's gaps and rates and every step's
  // deformation and temperatures, without settling (quasi_static_start is
  // then ignored). The design, condition and the options that shape the
  // fields (grid, steps per period, models) must be those it came from; a
  // mismatch fails the evaluation with the reason. Takes precedence over
  // initial_state.
  std::shared_ptr<const MarchState> restart;
  // Phase 1, the quasi-static settling of the period-averaged equilibrium
  // (rates zero: casing friction does not act there) before the march. Off:
  // the march starts at the initial state itself, the physical motion from it.
  bool quasi_static_start = true;
  // How the periodic state is found: Newton/Broyden on the period map
  // (default; jumps to the periodic state), or PlainMarch, the bushing's
  // motion in time, period after period, each starting where the last ended,
  // until h changes by less than periodic_tolerance over a period or
  // max_periods have passed. With casing friction (a stiff damper near v = 0)
  // the plain march is what holds the bushing where a sequence left it.
  // Converged then means "moved less than the tolerance over a period", not
  // "at the periodic state": Result::message gives the distance to it that
  // the linearised period map predicts.
  enum class PeriodicSolver { Newton, PlainMarch } periodic_solver = PeriodicSolver::Newton;
  double h_min_m = 1e-8;                // states below this are rejected (the surfaces would overlap)
  // Checking: re-evaluate every accepted step of the march at its final state
  // and rates (one more film solve per gear and gap; it also refreshes that
  // step's JFO warm start and, with EHD, relaxes its deformation once more)
  // and record that equilibrium residual (StepRecord::verified_residual and,
  // asymmetric, block_residual / gear_residual). Off: the records hold the
  // step's last evaluation, before its last small accepted correction.
  bool verify_step_equilibrium = false;
  // The leakage power of the last period with the mesh zones refined
  // (egm/zoom.hpp): the face grid misses the flow of the lands narrower than
  // a cell there. Off: the face grid's value.
  ZoomOptions zoom;
  // Thermal coupling (egm/thermal.hpp, docs/model.md §10): each step of the
  // period has its own film temperature field (on that step's grid), used by
  // the film solve (viscosity, density per cell). It is updated from the
  // energy equation once per march period, from that period's films (the seed:
  // once per revolution), relaxed by Aitken's dynamic factor across the
  // periods (first update full), and before the march by quasi-static rounds
  // (settle the bushing, solve the temperatures, settle again). One round is
  // the default: the quasi-static state's hot spots (no squeeze) are not the
  // periodic state's, and further rounds cost more than the march's updates
  // (Case 1B, 200 bar, 2000 rpm: 332 film solves with 1 round, 364 with 6,
  // the same metrics to 0.05 %). The periodic steady state also needs the
  // temperature change between two periods below thermal_tolerance_k (and,
  // with thermal deformation, its change below thermal_deformation_tolerance_m).
  // Off (isothermal): every cell at the operating condition's temperature.
  bool thermal = true;
  ThermalOptions thermal_options;
  double thermal_tolerance_k = 0.5;     // max change of a film cell's temperature between updates
  int max_thermal_settling = 1;         // quasi-static rounds before the march
  // Relaxation of the quasi-static rounds after the first (sqrt of it), and
  // half of it is the floor of the Aitken factor of the periodic updates; (0, 1].
  double thermal_relaxation = 0.5;
  double thermal_deformation_tolerance_m = 2e-8;  // 20 nm (0.1 K of face rise moves ~20 nm)
    // Progress callback: fraction in [0, 1] and a short label; may be empty.
  std::function<void(double, const std::string&)> on_progress;
  bool IsValid(std::string* error) const;
};

enum class EvalStatus { Converged, NotPeriodic, Failed };
inline constexpr std::array<Named<EvalStatus>, 3> kEvalStatuses{
    {{"converged", EvalStatus::Converged}, {"not periodic", EvalStatus::NotPeriodic}, {"failed", EvalStatus::Failed}}};
inline const char* to_string(EvalStatus s) { return name_of(kEvalStatuses, s).data(); }  // (literals: 0-terminated)

// One lateral gap's quantities at one step, both gears' films together.
// Areas in percent of the gap's film area; the shear power holds the viscous
// shear and the asperity friction (contact_friction_power_w its part, and its
// torque's part of torque_n_m); the leakage power has the mesh zones refined
// (ModelOptions::zoom) in the last period only, elsewhere it is the face
// grid's (face_grid_leakage_power_w). Thermal fields are 0 when isothermal.
struct GapStep {
  double h_min_m = 0, h_max_m = 0, h_avg_m = 0, gni = 0;  // gni = (h_max - h_min) / (2 h_avg)
  double film_force_n = 0, contact_force_n = 0;            // on the gears' faces
  double drain_leakage_m3_per_s = 0, leakage_power_w = 0, face_grid_leakage_power_w = 0;
  double shear_power_w = 0, contact_friction_power_w = 0, torque_n_m = 0;
  double contact_area_percent = 0, cavitated_area_percent = 0, net_flow_error = 0;
  double max_film_temperature_k = 0, mean_film_temperature_k = 0;  // max over cells, mean film-area weighted
  double heat_generated_w = 0, heat_convected_w = 0, heat_to_solids_w = 0;
};

// One angular step of the converged period (and of the history).
struct StepRecord {
  int period = 0;
  double phi_deg = 0;
  double h_m[3] = {0, 0, 0};            // h0, h1, h2
  double dh_m_per_s[3] = {0, 0, 0};
  // Asymmetric machines only (Design::balance; 0 otherwise): gap B's uniform
  // rigid gap (the solid bearing's) and its rate, the state's fourth variable.
  double hb_m = 0, dhb_m_per_s = 0;
  // The loads on the bushing (docs/model.md §11) of the step's evaluation
  // (with verify_step_equilibrium: of the verifying one, at the final state):
  // pushing it away, the film, the asperity contact and the face outside the
  // film (tooth spaces, grooves); pushing it back, the balance areas and the
  // casing friction F(v) resisting the motion (v the axial velocity of the
  // face centroid; bearing blocks, Eq. 3.41). In equilibrium
  // film + contact + face - balance - friction = 0 in all three components.
  AxialLoad film, contact, face, balance, friction;
  double residual = 0;                  // of the step's equilibrium, relative
  double verified_residual = -1;        // at the step's final state (ModelOptions::verify_step_equilibrium; else -1)
  // Asymmetric machines: residual is the largest of the bushing's three
  // relative residuals (block_residual) and gear_residual = |F_A - F_B| /
  // balance force, F the film + contact force of a gap on the gears' faces.
  double block_residual = 0, gear_residual = 0;
  int iterations = 0;
  // The machine's lateral gaps: [0] the bushing's (gap A of an asymmetric
  // machine), [1] an asymmetric machine's gap B (the solid bearing's).
  std::vector<GapStep> gaps;
};

// One lateral gap over the last period (both gears): period means of the
// steps' GapStep, extremes over them (h_min, h_max, gni_max, max film
// temperature), and the deformation over the gap's film cells.
struct GapMetrics {
  int count = 1;                        // such gaps in the machine (symmetric: Design::interfaces; asymmetric: 1 each)
  double h_min_m = 0, h_avg_m = 0, h_max_m = 0, gni = 0, gni_max = 0;
  double shear_power_w = 0, leakage_power_w = 0, total_power_w = 0;  // shear includes asperity friction
  double contact_friction_power_w = 0;  // the asperity friction's part of shear_power_w
  double face_grid_leakage_power_w = 0; // the leakage power from the face grid alone (leakage_power_w: zones refined)
  double drain_leakage_m3_per_s = 0, torque_n_m = 0;
  double film_force_n = 0, contact_force_n = 0;  // on the gears' faces
  double contact_area_percent = 0, cavitated_area_percent = 0, net_flow_error = 0;
  // elastic deformation over the gap's film cells in the last period (m, + opens the gap; 0 without)
  double elastic_deformation_min_m = 0, elastic_deformation_max_m = 0;
  double thermal_deformation_min_m = 0, thermal_deformation_max_m = 0;  // the same, thermal (0 without)
  // Thermal (0 when isothermal): film temperature max (over steps and cells)
  // and mean (film-area weighted, period-averaged); heat (W): generated
  // (viscous + asperity friction), carried out by the flow, conducted into
  // the solids; the balance error |generated - convected - conducted| /
  // generated of the period sums.
  double max_film_temperature_k = 0, mean_film_temperature_k = 0;
  double heat_generated_w = 0, heat_convected_w = 0, heat_to_solids_w = 0, heat_balance_error = 0;
};

struct Metrics {                        // over the last period
  // The machine's lateral gaps, as StepRecord::gaps: [0] the bushing's (the
  // interface of a symmetric machine), [1] an asymmetric machine's gap B. A
  // default Metrics (a failed evaluation's) has one gap of zeros.
  std::vector<GapMetrics> gaps = std::vector<GapMetrics>(1);
  bool asymmetric() const { return gaps.size() > 1; }
  // The machine: the sum over its gaps of count x the gap.
  double machine_total_power_w = 0, machine_drain_leakage_m3_per_s = 0, machine_torque_lateral_n_m = 0;
  // The zones' refinement over the period: its wall time, deepest level,
  // fine solves, and the steps where it failed (their face grid's value
  // kept; Result::message says why)
  double zoom_time_s = 0;
  int zoom_levels = 0, zoom_fine_solves = 0, zoom_failures = 0;
  int zoom_cavitated_edge_cells = 0;    // ZoomResult::cavitated_edge_cells, summed
  double lambda = 0;                    // Lambda = h_min / sigma of gap 0
  double net_flow_error = 0;            // the largest of the gaps'
  double t_nd = 0;                      // mean shear stress / (mu omega) of gap 0, Eq. 9.1
  double eta_lat = 0;                   // lateral leakage / (V_i n), Eq. 9.2
  // Torque-loss breakdown (seed 5.6-5.12) with what the design provides:
  double torque_ideal_n_m = 0;          // dp V / (2 pi)
  double torque_gear_contact_n_m = 0;   // ((1 - eta_g)/eta_g) T_driven, eta_g = 0.94, T_driven = T_ideal / 2
  double eta_hm = 0;                    // T_ideal / (T_ideal + lateral + gear contact); journal bearings not modelled
  double temperature_change_k = 0;      // last thermal update: max change of a cell's temperature
  // Thermal deformation (0 without it): the solids' largest face temperature
  // rise above their bulk (K); the last update's largest change (m).
  double bushing_face_rise_max_k = 0, gear_face_rise_max_k = 0;
  double thermal_deformation_change_m = 0;
  int thermal_updates = 0;              // energy-equation rounds (settling + periods)
};

struct Result {
  EvalStatus status = EvalStatus::Failed;
  std::string message;
  int periods = 0;
  double periodic_error = 0;            // last period-map residual / mean h
  double wall_time_s = 0;
  int film_solves = 0;
  std::vector<StepRecord> history;      // every step of every period
  std::vector<StepRecord> last_period;  // the converged period
  Metrics metrics;
  FixedGapResult snapshot;              // gap fields at the last step (the period's end angle)
  std::array<std::vector<double>, 2> snapshot_contact_pa;  // asperity contact pressure there
  double snapshot_phi_rad = 0;
  BushingState snapshot_state;         // h and rates at the last step: a sequence's next initial_state
  BushingState start_state;            // where the march's first period started (after settling, if any)
  // The state at the end of the last period marched (converged or not;
  // empty if it failed): a restart from it (ModelOptions::restart) goes on
  // where this evaluation stopped.
  std::shared_ptr<const MarchState> end_state;
  // Period-averaged fields as the bushing sees them, on each gear's grid at the
  // end angle (a cell holds the mean over the period of whatever passed under
  // that bushing point): h, contact pressure, theta over the film passages
  // (NaN if never film); p over all passages (film, tooth spaces, grooves).
  std::array<std::vector<double>, 2> mean_h_m, mean_p_pa, mean_contact_pa, mean_theta;
  std::array<std::vector<double>, 2> mean_temperature_k;  // film passages, thermal only (else empty)
  std::array<std::vector<double>, 2> snapshot_thermal_deformation_m;  // at the snapshot step (film cells; else empty)
  std::array<std::vector<double>, 2> snapshot_elastic_deformation_m;  // at the snapshot step (film cells; else empty)
  // Gap B (asymmetric machines; else empty): its fields, contact pressure and
  // elastic deformation (solid bearing + gears' B faces) at the snapshot step;
  // with the thermal model its films' temperatures (snapshot_b.gears[g].thermal)
  FixedGapResult snapshot_b;
  std::array<std::vector<double>, 2> snapshot_contact_b_pa;
  std::array<std::vector<double>, 2> snapshot_elastic_deformation_b_m;
  double thermal_time_s = 0;            // energy-equation solves
};

Result evaluate(const Design& d, const OperatingCondition& op, const ModelOptions& o);

}  // namespace egm
