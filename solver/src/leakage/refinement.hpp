#pragma once
// Internal to leakage/: the pieces of the zoom's level-by-level refinement of
// the leakage power (egm/zoom.hpp, docs/model.md §7 "The leakage power at the
// mesh"): the local terms, the zones of a level, a zone's fine film problem.
#include <cmath>
#include <limits>
#include <vector>

#include "egm/zoom.hpp"

namespace egm::zoom {

// One level of the refinement: its grid's labels, problem and solution.
struct Level {
  const GapGrid& gg;
  const FilmProblem& pr;
  const FilmSolution& sol;
  int depth;  // 0 = the face grid
};

// What every level of one gear's refinement shares.
struct Context {
  const Design& d;
  const GearPair& pair;
  const FilmOptions& fo;
  const ZoomOptions& zo;
  double wg;                   // the gear's angular velocity (rad/s)
  double pressure_jump_pa;     // two patches (or a patch and the tip) differ if by more
  std::vector<double> space_pa;
  ZoomResult* R;
};

// The zones of level L (docs/model.md §7): its cells whose 3x3 block holds two
// Dirichlet values that differ and film, grown by the margin, as boxes.
std::vector<ZoomZone> find_zones(const Context& X, const Level& L);

// Zone z's gap grid: its level cells each `factor` x `factor` fine cells,
// labelled at that resolution (build_gap_subgrid).
GapGrid zone_gap_grid(const Context& X, const Level& L, const ZoomZone& z);
// The fine film problem of zone z of level L on its gap grid `fine_gap`: the
// level's h and dh/dt less the shaping (smooth) interpolated bilinearly, the
// shaping exact, the level's pressures on the box's edges.
FilmProblem zone_problem(const Context& X, const Level& L, const ZoomZone& z, const GapGrid& fine_gap);
// The film cells on zone z's edges that level L has cavitated (JFO): there
// the fine solve's Dirichlet faces let in full film (theta = 1).
int cavitated_edge_cells(const Level& L, const ZoomZone& z);

// The cells of the zones, as a mask over the grid.
std::vector<char> zone_mask(const StructuredGrid& G, const std::vector<ZoomZone>& zones);

// The leakage power's local terms (zoom.hpp) weighted by the part of each
// term inside the cells marked `in` (empty: all). A face between a cell inside
// and one outside is cut by the box's edge halfway between their centres; a
// boundary face's term spans its film cell's centre to the located boundary.
double local_power(const FilmProblem& pr, const FilmSolution& sol, const std::vector<char>& in);

// The Dirichlet pressure (Pa) on the domain edge beside cell c across side s
// (s is an edge side of c), NaN at a wall.
inline double edge_pressure(const FilmProblem& pr, int c, int s) {
  const StructuredGrid& G = *pr.grid;
  const int nx = G.n_xi(), j = c / nx, i = c % nx;
  const int patch = s == 0 ? pr.edge_xi_lo[j] : s == 1 ? pr.edge_xi_hi[j] : s == 2 ? pr.edge_eta_lo[i] : pr.edge_eta_hi[i];
  if (patch < 0) return std::numeric_limits<double>::quiet_NaN();
  if (s == 1 && !pr.edge_xi_hi_pressure_pa.empty() && !std::isnan(pr.edge_xi_hi_pressure_pa[j]))
    return pr.edge_xi_hi_pressure_pa[j];
  return pr.patch_pressure_pa[patch];
}

}  // namespace egm::zoom
