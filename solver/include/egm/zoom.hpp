#pragma once
// Local refinement of the film's boundary flows where two patches come
// closer than a few cells (the mesh zone: tooth spaces crossing the relief
// grooves' edges). There a land between a tooth space and a groove narrows to
// a wedge whose apex part is narrower than a cell of the face grid and holds
// no film cell, yet passes the most flow per unit length (q ~ h^3 dp / w);
// the leakage power (the net of the boundaries' p Q, docs/model.md §7) misses
// it at the default grid (README, "Accuracy").
//
// A zone is a box of face-grid cells around those places. It is solved again
// on a grid `factor` times finer in both directions (the same film equation,
// cavitation model and flow factors, the film's exact labels and boundary
// positions at that resolution), with the face grid's solution as Dirichlet
// pressures on the box's edges (a submodel: the coarse solution is not
// changed). The boundary faces inside the box then count with their fine
// p Q instead of their coarse p Q. Only the leakage power is corrected: the
// film force, the flows into the drain and every other metric converge on the
// face grid already.
#include <string>
#include <utility>
#include <vector>

#include "egm/design.hpp"
#include "egm/film.hpp"
#include "egm/gap.hpp"
#include "egm/gear.hpp"

namespace egm {

struct ZoomOptions {
  bool enabled = true;
  int factor = 2;        // fine cells per parent cell along r and along theta, each level (2..16)
  int margin = 2;        // parent cells added around the flagged cells (1..8)
  // The smallest cell (m): a level is refined no further once its zones'
  // cells would be smaller. Near a wedge's apex, where two patch pressures
  // meet, the Reynolds flow's dissipation grows as the log of the smallest
  // resolved land width (README, "Accuracy"); lubrication theory holds only
  // for lands much wider than the film (a few um), so the flow is cut there.
  double min_cell_m = 5e-6;
  int max_levels = 8;    // levels of refinement at most (1..12)
  // Cells are flagged where the patches (and tip faces) of a 3x3 block differ
  // by more than this fraction of the gap's patch pressure range and film is
  // there: where they are equal no flow passes between them.
  double pressure_jump_fraction = 0.01;
  bool IsValid(std::string* error) const;
};

struct ZoomZone {
  int i0 = 0, i1 = 0;    // parent columns (r), inclusive
  int j0 = 0, nj = 0;    // parent rows (theta) j0 .. j0 + nj - 1, modulo n_eta if periodic
};

struct ZoomResult {
  bool ok = false;
  std::string message;                   // why not ok
  std::vector<ZoomZone> zones;           // the face grid's zones (level 1)
  int levels = 0;                        // the deepest level solved
  int fine_solves = 0;                   // fine film solves, all levels
  int fine_cells = 0;                    // their film unknowns
  // film cells on the zones' edges that the parent level had cavitated (JFO):
  // there the fine solve's edge lets in full film; 0 in the cases measured
  int cavitated_edge_cells = 0;
  double face_grid_leakage_power_w = 0;  // from the face grid alone
  double correction_w = 0;               // the zones' refined terms less the face grid's
  double leakage_power_w = 0;            // the gear's leakage power with the zones refined
  double wall_time_s = 0;
};

// The leakage power as a sum of local terms, from the discrete mass balance
// of every film cell weighted by its p/rho (exact to the solver's tolerance):
//   -sum_boundary p_face m/rho_P = sum_interior m (p_P/rho_P - p_N/rho_N)
//       + sum_boundary m (p_P - p_face)/rho_P + sum_cells p/rho x squeeze mass rate
// (the pressure flow's dissipation, the Couette flow's work against the
// pressure and the squeeze's: the continuous form is
// int (-q . grad p + p dh/dt) dA). Unlike the boundary sum, a net 8-16x
// smaller than its terms, each term is local, so a part of the face can be
// replaced by its refined solve. With zones: the terms' part inside them (a
// face across a box's edge split at the edge); without: all of them.
double leakage_power_terms(const FilmProblem& pr, const FilmSolution& sol, const std::vector<ZoomZone>* zones);

// The leakage power of one gear's gap with its zones refined, level by level
// (each fine solve's own zones refined again, until min_cell_m or
// max_levels). `pr` and `sol` are the face grid's solved film (on gg's grid),
// omega the shaft speed (rad/s). Not with Swift-Stieber cavitation (ok false).
ZoomResult zoom_leakage_power(const Design& d, const GearPair& pair, const GapGrid& gg, const FilmProblem& pr,
                              const FilmSolution& sol, const FilmOptions& fo, double omega_rad_per_s,
                              const ZoomOptions& zo = {});

// A copy of what zoom_leakage_power reads of a solved film (no warm starts,
// responses or other fields), less the labels and boundary fractions, which it
// then takes from the gap grid: to keep a period's films for it at less
// memory. (The problem must have had the gap grid's own labels and boundaries.)
std::pair<FilmProblem, FilmSolution> kept_for_zoom(const FilmProblem& pr, const FilmSolution& sol);

}  // namespace egm
