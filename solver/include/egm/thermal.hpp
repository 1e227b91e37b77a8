#pragma once
// Film energy equation (docs/model.md §10, seed 2.17-2.18, 3.24-3.26): steady,
// gap-averaged temperature T(c) of each film cell on the film's own grid,
//
//   c_p div(m T) - T c_p div(m) - div(k h grad T) = psi_v + psi_c - q_bushing - q_gear     (per unit area)
//
// with m the film's mass flux per unit width (Poiseuille + Couette, exactly
// the discrete face fluxes of the Reynolds solve, so the discrete energy
// balance closes exactly), upwind convection (first order, monotone),
// in-plane conduction between film cells (central), sources
//   psi_v = mu (phi_f - phi_fs) |U|^2 / h     (Couette shear dissipation, the
//           Couette part of the shear power of film_shear, docs/model.md §8)
//         + Q_p . (-grad p)                   (pressure-flow dissipation, from the
//           discrete face flows: FilmSolution::poiseuille_dissipation_w)
//   psi_c = mu_f p_c |U|                      (asperity friction heat, seed 3.26)
// and the heat into the two solids through a series conductance per wall:
//   q_w = (T - T_w) / (h_eff / (6 k_f) + L_w / k_w),
// 6 k_f / h the film-to-wall conductance of the parabolic cross-film profile
// of uniformly heated Couette flow between walls (q = q''' h / 2 per wall,
// T_mean - T_wall = q''' h^2 / (12 k_f)), L_w / k_w the conduction through
// the solid to its bulk temperature T_w (1-D through the bushing's thickness
// to its back in the case fluid; into the gear tooth over one module to the
// tooth-space fluid). The seed (§2.2.7) solves the solids' 3-D heat
// conduction; ours is that lumped 1-D law (documented in ThermalOptions).
//
// Boundary conditions: fluid entering the film from a patch carries that
// patch's temperature (tooth spaces, grooves, tip: the inlet temperature of
// the operating condition; drain: the case temperature); leaving fluid
// carries the cell's; no conduction across patch boundaries (the Peclet
// number of the film is O(1e4-1e6): conduction along the film is negligible
// beside convection; it is kept between film cells).
//
// The equation is quasi-steady: the temperature's own storage term
// d(rho c_p h T)/dt is neglected (the thermal time of the solids is far
// longer than a tooth period, seed §3.2); the squeeze of the density field
// enters through div(m) = -d(rho h_T)/dt in the non-conservative form above.
//
// Discrete energy balance (exact, to the linear solver and to the film's mass
// residual): sum of sources = c_p sum_boundary m (T_face - T_ref)
//   + c_p sum_cells m_squeeze (T - T_ref) + Q_bushing + Q_gear, for any T_ref.
#include <limits>
#include <string>
#include <vector>

#include "egm/design.hpp"
#include "egm/film.hpp"

namespace egm {

struct ThermalOptions {
  // Conduction length through the solids (m); NaN = the design's: bushing
  // thickness, gear module. > 0. The solids' conductivities come from the
  // design's materials (W/(m K)).
  double bushing_conduction_length_m = std::numeric_limits<double>::quiet_NaN();
  double gear_conduction_length_m = std::numeric_limits<double>::quiet_NaN();
  bool inplane_conduction = true;       // k h grad T between film cells
  // Relative residual of the iterative (BiCGSTAB, Jacobi-preconditioned) energy solve, of ||rhs||;
  // UMFPACK is the fallback when it does not converge.
  double iterative_tolerance = 1e-13;
  bool IsValid(std::string* error) const;
};

// One gear's film, solved: the problem, its solution and what else heats it.
struct ThermalProblem {
  const FilmProblem* film = nullptr;
  const FilmSolution* solution = nullptr;
  // Couette-dissipation flow factors (docs/model.md §8): as the film options say.
  bool flow_factors = true;
  double h_floor_m = 1e-9, h_floor_sigma_fraction = 0.01;   // as FilmOptions
  std::vector<double> contact_heat_w_per_m2;  // per cell, optional (empty = none)
  std::vector<double> patch_temperature_k;    // per patch of the film problem: inflow temperature
  double bushing_temperature_k = 323.15;      // solid bulk temperatures
  double gear_temperature_k = 323.15;
  double bushing_conductance_w_per_m2k = 0;   // k_w / L_w of each solid (0 = adiabatic wall)
  double gear_conductance_w_per_m2k = 0;
  double reference_temperature_k = 323.15;    // T_ref of the reported enthalpy flows
};

struct ThermalSolution {
  SolveStatus status = SolveStatus::InvalidInput;
  std::string message;
  std::vector<double> temperature_k;          // per cell; patch cells: their temperature, walls: NaN
  std::vector<double> bushing_heat_flux_w_per_m2, gear_heat_flux_w_per_m2;  // into each solid, per film cell
  // Energy balance of the film (W).
  double viscous_heat_w = 0;                  // Couette + pressure-flow dissipation
  double couette_heat_w = 0, poiseuille_heat_w = 0, contact_heat_w = 0;
  double enthalpy_outflow_w = 0;              // c_p sum over patch faces of m (T_face - T_ref), out > 0
  double squeeze_enthalpy_w = 0;              // c_p sum m_squeeze (T - T_ref)
  double bushing_heat_w = 0, gear_heat_w = 0; // conducted into the solids
  double balance_error = 0;                   // |generated - carried - conducted| / generated
  double max_temperature_k = 0, mean_temperature_k = 0;  // over the film (area-weighted mean)
  double wall_time_s = 0;
  bool ok() const { return status == SolveStatus::Converged; }
  double generated_w() const { return viscous_heat_w + contact_heat_w; }
};

// Fluid thermal properties (constants per fluid, documented in thermal/fluid_properties.cpp).
double fluid_specific_heat_j_per_kgk(const Fluid& f);
double fluid_thermal_conductivity_w_per_mk(const Fluid& f);

ThermalSolution solve_film_temperature(const ThermalProblem& problem, const ThermalOptions& options = {});

// The thermal problem of one gear's gap (a problem from make_gap_film_problem
// or the march, patches as egm/gap.hpp numbers them): inflow from the drain
// (patch 0) at the case temperature, from every other patch at the inlet
// temperature; both solids' bulk at the case temperature; conductances k/L of
// the gear material over the gear conduction length and of the bushing's face
// material over the bushing's. contact_heat (per cell, W/m^2) may be null.
ThermalProblem make_gap_thermal_problem(const Design& d, const OperatingCondition& op, const FilmProblem& pr,
                                        const FilmSolution& sol, const FilmOptions& film_options,
                                        const std::vector<double>* contact_heat_w_per_m2, const ThermalOptions& o);

}  // namespace egm
