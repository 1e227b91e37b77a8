#pragma once
// Fixed-gap evaluation of a design (seed §4.2): the bushing held at given
// (h0, h1, h2) at one shaft angle; both gears' films solved; leakage per
// patch, drain leakage, torque, power losses, film force and its point, net
// flow error (docs/model.md §7-§8).
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "egm/contact.hpp"
#include "egm/design.hpp"
#include "egm/film.hpp"
#include "egm/gap.hpp"
#include "egm/gear.hpp"
#include "egm/thermal.hpp"
#include "egm/zoom.hpp"

namespace egm {

class DeformationModel;

struct FixedGapOptions {
  GridOptions grid;
  FilmOptions film;
  bool contact = true;                  // asperity contact (needs sigma > 0)
  // Elastic deformation (EHD coupling) through this model's influence
  // matrices; null = rigid surfaces.
  std::shared_ptr<const DeformationModel> deformation;
  // Gap B of an asymmetric machine (Design::asymmetric(), docs/model.md §11)
  // instead of gap A: the films between the gears' B faces and the solid
  // bearing (the mirror of the block's face, as in the full evaluation), at a
  // uniform rigid gap h_B (the state's h0 = h1 = h2) plus the gears' shaping;
  // with deformation, the solid bearing's and the gears' B faces'
  // (DeformationModel::displacement_gap_b).
  bool solid_bearing_gap = false;
  int max_ehd_iterations = 40;          // fixed point h = h0 + u(p), Anderson-accelerated (relaxation below)
  double ehd_relaxation = 0.6;
  double ehd_tolerance_m = 1e-9;        // max change of u between iterations
  // Thermal coupling (egm/thermal.hpp): film temperature from the energy
  // equation, viscosity and density per cell follow it; a relaxed fixed point
  // film <-> temperature around the (EHD) film solve. Off = isothermal at the
  // operating condition's temperature.
  bool thermal = false;
  ThermalOptions thermal_options;
  ZoomOptions zoom;                     // the leakage power's local refinement at the mesh
  int max_thermal_iterations = 30;
  double thermal_relaxation = 0.8;
  double thermal_tolerance_k = 0.01;    // max change of a film cell's temperature between iterations
};

struct PatchFlow {
  std::string name;
  double pressure_pa = 0;               // patch pressure (tip: mean over its faces)
  double volume_flow_m3_per_s = 0;      // out of the film (> 0 leaves the gap)
  double mass_flow_kg_per_s = 0;
};

struct GearGapResult {
  std::shared_ptr<const GapGrid> gap;   // grid and patches
  FilmProblem problem;                  // refers to gap->grid
  FilmSolution film;
  ShearField shear;
  std::vector<PatchFlow> patches;       // one per gap patch
  double drain_leakage_m3_per_s = 0;    // into the bore
  double leakage_power_w = 0;           // -sum p Q over patches (docs/model.md §7), the zones refined (zoom)
  double face_grid_leakage_power_w = 0; // the same on the face grid alone
  ZoomResult zoom;                      // the mesh zones' local refinement (not run: zoom.ok false)
  double shear_power_w = 0;
  double torque_n_m = 0;                 // viscous torque resisting the gear's rotation
  double film_force_n = 0;              // sum (p - p_case) dA over film cells
  Vec2 film_force_point_m;              // bushing frame
  double net_mass_error_kg_per_s = 0;
  ContactField contact;                 // asperity contact on the film cells (empty if off)
  ThermalSolution thermal;              // film temperature and heat balance (empty if isothermal)
};

struct FixedGapResult {
  std::array<GearGapResult, 2> gears;   // drive, driven
  // Which gap (asymmetric machines, Design::asymmetric()): gap A (the
  // floating block's) unless FixedGapOptions::solid_bearing_gap; a symmetric
  // machine's interface otherwise. An asymmetric machine's two gaps differ,
  // so its machine totals are gap A + gap B, not interfaces x one gap.
  bool asymmetric = false, solid_bearing_gap = false;
  // One interface (one bushing face over both gears):
  double drain_leakage_m3_per_s = 0, leakage_power_w = 0, shear_power_w = 0, torque_n_m = 0;
  double total_power_w() const { return leakage_power_w + shear_power_w; }
  double film_force_n = 0;
  Vec2 film_force_point_m;
  // |sum of patch mass flows + squeeze| / |drain mass flow| (seed Table 4.2 reports the same ratio)
  double net_flow_error = 0;
  double cavitated_area_percent = 0;    // of the film area (cavitation index C1 = 0)
  double contact_force_n = 0;           // asperity contact, both gears
  Vec2 contact_force_point_m;
  double contact_area_percent = 0;      // of the film area with contact
  double contact_friction_power_w = 0;
  int ehd_iterations = 0;               // 0 without deformation
  bool ehd_converged = true;
  double max_deformation_m = 0, min_deformation_m = 0;  // over the film cells
  // Thermal (both gears; zero when isothermal):
  bool thermal = false;
  int thermal_iterations = 0;
  bool thermal_converged = true;
  double max_film_temperature_k = 0, mean_film_temperature_k = 0;  // mean: film-area weighted
  double heat_generated_w = 0;          // viscous + contact friction heat
  double heat_convected_w = 0;          // enthalpy carried out by the flow (incl. the squeeze term)
  double heat_to_bushing_w = 0, heat_to_gears_w = 0;
  double heat_balance_error = 0;        // |generated - convected - conducted| / generated
  int interfaces = 1;                   // machine totals = interface values x interfaces
  bool ok = false;
  std::string message;                  // why not ok
};

FixedGapResult evaluate_fixed_gap(const Design& d, const OperatingCondition& op, const BushingState& s,
                                  double phi_rad, const FixedGapOptions& opt);

// Fill G's metrics (patch flows, leakage power, torque, shear, film force)
// from its solved film (G.gap, G.problem, G.film set). False if the film
// solve produced no fluxes.
bool summarize_gear_gap(const GearPair& pair, const OperatingCondition& op, const FilmOptions& fo, GearGapResult& G);
// After summarize_gear_gap: the leakage power with the mesh zones refined
// (egm/zoom.hpp) in G.leakage_power_w, G.zoom its details. If the zones' fine
// solves fail, the face grid's leakage power stays and G.zoom says why.
void refine_leakage_power(const Design& d, const GearPair& pair, const OperatingCondition& op, const FilmOptions& fo,
                          const ZoomOptions& zo, GearGapResult& G);
// Interface totals (leakage, power, torque, force and point, cavitated area,
// net flow error) from the two gears' results.
void combine_gears(FixedGapResult& r);

// The design's asperity contact law (model, asperity parameters, composite
// modulus of gear and bushing face, hardness of the softer); nullptr when the
// surfaces are smooth (sigma = 0).
std::unique_ptr<ContactLaw> design_contact_law(const Design& d);

// Film problem of one gear's gap at a bushing state (used by every level above the film).
FilmProblem make_gap_film_problem(const Design& d, const GearPair& pair, const GapGrid& gg,
                                  const BoundaryPressures& bp, const BushingState& s,
                                  const OperatingCondition& op);

}  // namespace egm
