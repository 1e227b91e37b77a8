#pragma once
// Average-flow Reynolds equation (docs/model.md §4, seed 3.6/3.9 corrected),
// compressible, conservative finite volumes on a StructuredGrid:
//
//   div( phi_x rho h^3/(12 mu) grad p ) = div( rho (U/2) (h_T + sigma phi_s) ) + d(rho h_T)/dt
//
// Surface 1 (the gear) moves with U; surface 2 (the bushing) is still.
// The Poiseuille term is made linear by the Kirchhoff transform
// Psi(p) = int rho/mu dp (isothermal), so that the matrix depends on h only:
// it is factorised once and the density in the Couette and squeeze terms is
// converged by back-substitutions (Picard). The full-film equation is the
// same code with sigma = 0 (phi_x = 1, h_T = h, phi_s = 0).
#include <string>
#include <vector>

#include "egm/fluid.hpp"
#include "egm/names.hpp"
#include "egm/structured_grid.hpp"

namespace egm {

enum class LinearSolverKind { Cholmod, Umfpack, ConjugateGradient };

// Cavitation treatment (docs/model.md §5, seed §3.2):
//  None: the plain Reynolds equation; pressures may fall below p_cav.
//  SwiftStieber: cells whose pressure falls below p_cav are clamped at p_cav
//    (the Reynolds condition, not mass conserving; the seed's old model).
//  MassConserving: JFO / Elrod-Adams complementarity, p >= p_cav, theta <= 1,
//    (p - p_cav)(1 - theta) = 0, with upwinded Couette transport of theta,
//    solved by a semismooth Newton method on one unknown per cell.
enum class CavitationModel { None, SwiftStieber, MassConserving };
inline constexpr std::array<Named<CavitationModel>, 3> kCavitationModels{
    {{"jfo", CavitationModel::MassConserving}, {"swift-stieber", CavitationModel::SwiftStieber}, {"none", CavitationModel::None}}};
inline constexpr std::array<Named<LinearSolverKind>, 3> kLinearSolvers{{{"cholmod", LinearSolverKind::Cholmod},
                                                                        {"umfpack", LinearSolverKind::Umfpack},
                                                                        {"cg", LinearSolverKind::ConjugateGradient}}};

struct FilmOptions {
  LinearSolverKind linear_solver = LinearSolverKind::Cholmod;
  // Average-flow model with flow factors (true) or smooth surfaces (false:
  // sigma treated as 0, the full-film equation, seed 2.11).
  bool flow_factors = true;
  CavitationModel cavitation = CavitationModel::None;
  int max_newton_iterations = 60;       // JFO semismooth Newton; also the density Newton fallback
  // JFO: when at most this many cells change side between Newton iterations,
  // the full-film block's factorisation is updated row by row (CHOLMOD
  // rowdel/rowadd) instead of recomputed; 0 always refactorises.
  int jfo_row_update_limit = 64;
  // JFO: the linear responses (squeeze and gap modes) from the
  // complementarity Jacobian at the solution's cavity set (exact); off: from
  // the full-film system, which lets the cavity cells' pressures move.
  bool jfo_exact_responses = true;
  double newton_tolerance = 1e-9;       // max cell mass imbalance / sum of |patch mass flows|
  int max_clamp_iterations = 60;        // Swift-Stieber re-solves
  int max_picard_iterations = 60;       // density (and table) updates
  double picard_tolerance = 1e-9;       // max |dp| / pressure scale between iterations
  double cg_relative_tolerance = 1e-12; // of ||b|| for the iterative solver
  int cg_max_iterations = 20000;
  double h_floor_sigma_fraction = 0.01; // h >= this * sigma inside the solver (docs/model.md §2)
  double h_floor_m = 1e-9;              // and >= this (m)

  bool IsValid(std::string* error) const;
};

enum class SolveStatus { Converged, NotConverged, LinearSolverFailed, InvalidInput };
inline constexpr std::array<Named<SolveStatus>, 4> kSolveStatuses{{{"converged", SolveStatus::Converged},
                                                                   {"not converged", SolveStatus::NotConverged},
                                                                   {"linear solver failed", SolveStatus::LinearSolverFailed},
                                                                   {"invalid input", SolveStatus::InvalidInput}}};
inline const char* to_string(SolveStatus s) { return name_of(kSolveStatuses, s).data(); }  // (literals: 0-terminated)

struct FilmSummary {
  SolveStatus status = SolveStatus::InvalidInput;
  std::string message;
  int unknowns = 0;
  int picard_iterations = 0;
  int linear_iterations = 0;            // CG iterations (sum), 0 for direct solvers
  int newton_iterations = 0;            // JFO iterations (or Swift-Stieber re-solves)
  int jfo_row_updates = 0;              // JFO iterations whose factorisation was updated row by row
  int cavitated_cells = 0;
  double residual = 0;                  // max cell mass imbalance / mass-flow scale
  // assembly: of the Poiseuille matrix (0 if it was not needed: a warm JFO solve)
  double assembly_time_s = 0, factorization_time_s = 0,
         solve_time_s = 0, wall_time_s = 0;
  bool ok() const { return status == SolveStatus::Converged; }
  std::string BriefReport() const;
};

inline constexpr int kFilmCell = -1;
inline constexpr int kWallCell = -2;    // no flow through its faces

struct FilmProblem {
  const StructuredGrid* grid = nullptr;
  // Per cell: kFilmCell (unknown), a patch id >= 0 (Dirichlet: the patch's
  // pressure on the faces it shares with film cells), or kWallCell.
  std::vector<int> cell_patch;
  // Domain edges, per face: a patch id (Dirichlet at the face) or kWallCell.
  // edge_xi_lo/hi have n_eta entries; edge_eta_lo/hi n_xi (unused if periodic).
  std::vector<int> edge_xi_lo, edge_xi_hi, edge_eta_lo, edge_eta_hi;
  std::vector<double> patch_pressure_pa;          // absolute
  std::vector<double> edge_xi_hi_pressure_pa;     // optional per-face override; NaN = patch value
  std::vector<double> h_m;                        // nominal gap per cell
  std::vector<double> dhdt_m_per_s;               // dh/dt at fixed points of surface 2 (may be empty = 0)
  std::vector<double> u_xi_m_per_s, u_eta_m_per_s;  // velocity of surface 1 per cell (may be empty = 0)
  // Optional cut cells, 4 per cell (xi-, xi+, eta-, eta+): for a film cell
  // whose neighbour across that side is a Dirichlet cell, the true boundary's
  // position as a fraction of the centre-to-centre distance (NaN or empty: the
  // shared face). The patch pressure is applied there, and the film cell's
  // area includes the strip between its face and the boundary.
  std::vector<double> boundary_fraction;
  // Optional warm start of the JFO iteration: fluid fraction per cell from a
  // previous solve (cells < 1 start in the cavity).
  std::vector<double> initial_theta;
  // Optional JFO warm start of the pressure (Pa, every cell), with
  // initial_theta: the previous solution's p and theta give the Newton
  // iteration its start directly, and the full-film (non-cavitating) solve it
  // otherwise starts from is skipped (it is still done, and the solve
  // repeated from it, if the warm-started iteration fails).
  std::vector<double> initial_pressure_pa;
  Fluid fluid;
  // Reference temperature (K): the Kirchhoff table is built at it, and it is
  // every cell's temperature unless temperature_k_cell is set.
  double temperature_k = 323.15;
  // Optional per-cell film temperature (K), e.g. from the energy equation
  // (egm/thermal.hpp); empty = temperature_k everywhere. Density and viscosity
  // follow it: rho(p, T_c), mu(p, T_c), and the Poiseuille conductance of cell
  // c carries the factor g_c = (rho/mu)(p_atm, T_c) / (rho/mu)(p_atm, T_ref),
  // so that the flux is -g_c k grad Psi_ref(p) with one Kirchhoff table at
  // T_ref. Exact when rho/mu separates into f(p) g(T) (the oil and jet-fuel
  // laws: Walther x Barus, rho_0(T)(1 + f(p))); for water the bulk modulus's
  // weak temperature dependence makes it an approximation (< 0.1 % at 200 bar).
  std::vector<double> temperature_k_cell;
  double cell_temperature_k(int c) const { return temperature_k_cell.empty() ? temperature_k : temperature_k_cell[c]; }
  double sigma1_m = 0, sigma2_m = 0;              // RMS roughness of moving / still surface

  // A rectangle/annulus with every cell film and all edges walls; set what differs.
  static FilmProblem all_film(const StructuredGrid& g, const Fluid& f, double h_m);
  std::string check() const;                      // "" if consistent, else what is wrong
  double film_area(int c) const;                  // cell area incl. cut-cell strips (m^2), >= kMinFilmAreaFraction of the cell
  static constexpr double kMinFilmAreaFraction = 0.05;
};

struct FilmSolution {
  std::vector<double> p_pa;                       // every cell (Dirichlet cells: their patch value)
  std::vector<double> rho_kg_per_m3, mu_pa_s;     // film cells (others: at their pressure)
  std::vector<double> theta;                      // fluid fraction (1 in the full film; JFO only < 1)
  std::vector<char> cavitated;                    // 1 where the cavitation index C1 is 0 (p = p_cav, cavity)
  std::vector<double> dpdxi_pa_per_m, dpdeta_pa_per_m;  // physical gradient components per film cell
  std::vector<double> patch_mass_flow_kg_per_s;   // out of the film into each patch (outflow > 0)
  std::vector<double> patch_volume_flow_m3_per_s;
  std::vector<double> patch_pressure_flow_w;      // sum over the patch's faces of p_face Q_face (W)
  // Pressure response (Pa per unit rate) to each squeeze mode passed to
  // solve_film: dp/dr_k with dh/dt = base + sum_k r_k mode_k, from the same
  // factorisation (exactly linear for fixed density and no cavity; with
  // cavitation, the full-film block's response).
  std::vector<std::vector<double>> squeeze_response_pa;
  // Pressure response (Pa per m) to each gap mode passed to solve_film: dp/dh_k
  // with h = base + sum_k h_k mode_k (rates held), by the discrete sensitivity
  // equation with the same factorisation.
  std::vector<std::vector<double>> gap_response_pa;
  // Mass flow out of each film cell across its four sides (xi-, xi+, eta-,
  // eta+), Poiseuille + Couette (the Couette part carries the upstream theta),
  // 4 entries per cell, 0 at walls and for non-film cells. The discrete mass
  // balance of cell c is sum of its four + its squeeze rate = 0 (to the
  // solver tolerance): the fluxes the energy equation convects with.
  std::vector<double> face_mass_flow_kg_per_s;
  // Squeeze mass rate per film cell, rho theta phi_c dh/dt A (kg/s).
  std::vector<double> cell_squeeze_mass_kg_per_s;
  // Pressure-flow (Poiseuille) dissipation per film cell (W): for every face
  // its pressure-driven volume flow times the pressure drop across it, half
  // to each film cell of an interior face, all to the film cell at a patch.
  // Sums to the Poiseuille part of the hydraulic power the gap dissipates.
  std::vector<double> poiseuille_dissipation_w;
  double squeeze_mass_rate_kg_per_s = 0;          // sum over film of d(rho h_T)/dt dA
  double net_mass_error_kg_per_s = 0;             // sum of patch outflows + squeeze rate
  FilmSummary summary;
};

// squeeze_modes (optional): per-cell dh/dt fields (m/s per unit rate) whose
// pressure responses are returned in squeeze_response_pa.
// gap_modes (optional): per-cell dh fields (m per unit h_k) whose pressure
// sensitivities are returned in gap_response_pa.
FilmSolution solve_film(const FilmProblem& problem, const FilmOptions& options = {},
                        const std::vector<std::vector<double>>* squeeze_modes = nullptr,
                        const std::vector<std::vector<double>>* gap_modes = nullptr);

// Mean shear stress on the moving surface (docs/model.md §8, seed 3.27-3.28):
// tau = -(h/2) phi_fp grad p - mu (phi_f - phi_fs) U / h, per film cell (Pa).
struct ShearField {
  std::vector<double> tau_xi_pa, tau_eta_pa;
  double power_loss_w = 0;                        // -sum tau . U dA  (> 0)
};
ShearField film_shear(const FilmProblem& problem, const FilmSolution& sol, const FilmOptions& options = {});

// The film thickness's range over the film region, its boundary included:
// the cell-centre values, and at each film cell's boundary faces (a Dirichlet
// or wall neighbour, or the domain's edge: at the cut-cell position if
// boundary_fraction gives one, else at the face) the value extrapolated
// linearly from the cell and its film neighbour on the opposite side, and at
// a corner (boundaries across both a xi and an eta side) both changes. The
// part `held_m` of h_m (per cell, or empty: none; e.g. the gear's shaping: a
// step has no slope to extrapolate) is held at the cell's value, the rest
// (the rigid plane, the deformation) extrapolated. A cell-centre minimum is half
// a cell inside a boundary where the gap is thinnest (the tilted bushing's
// lowest corner), first-order in the cell size; this is second order.
struct FilmThicknessRange { double min_m = 0, max_m = 0; };
FilmThicknessRange film_thickness_range(const FilmProblem& problem, const std::vector<double>& held_m = {});

// Film force: sum over film cells of (p - p_ref) dA (N) and its centroid in
// grid coordinates (xi, eta as Cartesian x, y; for polar grids, x = r cos t, y = r sin t).
struct FilmForce { double force_n = 0; double x_m = 0, y_m = 0; };
FilmForce film_force(const FilmProblem& problem, const FilmSolution& sol, double p_ref_pa);

}  // namespace egm
