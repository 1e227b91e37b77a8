// The zoom: one gear's leakage power with its mesh zones refined level by
// level (egm/zoom.hpp, docs/model.md §7 "The leakage power at the mesh").
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "leakage/refinement.hpp"

namespace egm {

bool ZoomOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* m) { if (error) *error = m; return false; };
  if (factor < 2 || factor > 16) return fail("zoom factor: expected an integer in [2, 16]");
  if (margin < 1 || margin > 8) return fail("zoom margin: expected an integer in [1, 8]");
  if (!(min_cell_m > 0)) return fail("zoom min_cell_m: expected a length > 0");
  if (max_levels < 1 || max_levels > 12) return fail("zoom max_levels: expected an integer in [1, 12]");
  if (!(pressure_jump_fraction >= 0 && pressure_jump_fraction < 1))
    return fail("zoom pressure_jump_fraction: expected a value in [0, 1)");
  return true;
}

namespace zoom {

namespace {

double refined_correction(const Context& X, const Level& L);

// The fine problem of one zone of level L, solved; returns its terms (with
// its own zones refined) less the level's terms inside the zone.
double zone_correction(const Context& X, const Level& L, const ZoomZone& z) {
  const GapGrid fine_gap = zone_gap_grid(X, L, z);
  X.R->cavitated_edge_cells += cavitated_edge_cells(L, z);
  const FilmProblem fp = zone_problem(X, L, z, fine_gap);
  const FilmSolution fs = solve_film(fp, X.fo);
  if (!fs.summary.ok()) {
    X.R->ok = false;
    X.R->message = "a zone's fine film solve (level " + std::to_string(L.depth + 1) + "): " + fs.summary.BriefReport();
    return 0;
  }
  X.R->fine_cells += fs.summary.unknowns;
  X.R->levels = std::max(X.R->levels, L.depth + 1);
  ++X.R->fine_solves;
  const Level fine{fine_gap, fp, fs, L.depth + 1};
  const double fine_terms = local_power(fp, fs, {}) + refined_correction(X, fine);
  return fine_terms - local_power(L.pr, L.sol, zone_mask(L.gg.grid, {z}));
}

// The correction of level L's leakage power terms by its zones' refinement
// (none below the smallest cell or past the deepest level).
double refined_correction(const Context& X, const Level& L) {
  if (!X.R->ok || L.depth >= X.zo.max_levels) return 0;
  const StructuredGrid& G = L.gg.grid;
  std::vector<ZoomZone> zones = find_zones(X, L);
  // each zone refined while its cells (the smaller side of the smallest)
  // stay at least min_cell_m
  zones.erase(std::remove_if(zones.begin(), zones.end(),
                             [&](const ZoomZone& z) {
                               double cell = std::numeric_limits<double>::infinity();
                               for (int i = z.i0; i <= z.i1; ++i)
                                 cell = std::min({cell, G.d_xi(i), G.xi_faces[i] * G.d_eta()});
                               return cell / X.zo.factor < X.zo.min_cell_m;
                             }),
              zones.end());
  if (L.depth == 0) X.R->zones = zones;
  double corr = 0;
  for (const ZoomZone& z : zones) {
    if (G.periodic_eta && 2 * z.nj > G.n_eta) {
      X.R->ok = false;
      X.R->message = "a zone spans " + std::to_string(z.nj) + " of the " + std::to_string(G.n_eta) + " theta rows";
      return 0;
    }
    corr += zone_correction(X, L, z);
    if (!X.R->ok) return 0;
  }
  return corr;
}

}  // namespace

}  // namespace zoom

std::pair<FilmProblem, FilmSolution> kept_for_zoom(const FilmProblem& pr, const FilmSolution& sol) {
  std::pair<FilmProblem, FilmSolution> k;
  FilmProblem& p = k.first;
  p.grid = pr.grid;
  p.edge_xi_lo = pr.edge_xi_lo;
  p.edge_xi_hi = pr.edge_xi_hi;
  p.edge_eta_lo = pr.edge_eta_lo;
  p.edge_eta_hi = pr.edge_eta_hi;
  p.patch_pressure_pa = pr.patch_pressure_pa;
  p.edge_xi_hi_pressure_pa = pr.edge_xi_hi_pressure_pa;
  p.h_m = pr.h_m;
  p.dhdt_m_per_s = pr.dhdt_m_per_s;
  p.fluid = pr.fluid;
  p.temperature_k = pr.temperature_k;
  p.temperature_k_cell = pr.temperature_k_cell;
  p.sigma1_m = pr.sigma1_m;
  p.sigma2_m = pr.sigma2_m;
  FilmSolution& q = k.second;
  q.p_pa = sol.p_pa;
  q.rho_kg_per_m3 = sol.rho_kg_per_m3;
  q.theta = sol.theta;
  q.patch_pressure_flow_w = sol.patch_pressure_flow_w;
  q.face_mass_flow_kg_per_s = sol.face_mass_flow_kg_per_s;
  q.cell_squeeze_mass_kg_per_s = sol.cell_squeeze_mass_kg_per_s;
  q.summary = sol.summary;
  return k;
}

ZoomResult zoom_leakage_power(const Design& d, const GearPair& pair, const GapGrid& gg, const FilmProblem& pr,
                              const FilmSolution& sol, const FilmOptions& fo, double omega, const ZoomOptions& zo) {
  const auto t_start = std::chrono::steady_clock::now();
  ZoomResult R;
  std::string err;
  if (!zo.IsValid(&err)) { R.message = err; return R; }
  const StructuredGrid& G = gg.grid;
  if (pr.cell_patch.empty()) {  // kept by kept_for_zoom: the labels and boundaries are the gap grid's
    FilmProblem full = pr;
    full.cell_patch = gg.cell_patch;
    full.boundary_fraction = gg.boundary_fraction;
    return zoom_leakage_power(d, pair, gg, full, sol, fo, omega, zo);
  }
  if (pr.grid != &gg.grid || sol.face_mass_flow_kg_per_s.size() != 4 * static_cast<std::size_t>(G.cells()) ||
      sol.p_pa.size() != static_cast<std::size_t>(G.cells())) {
    R.message = "the face grid's film has no solution on this grid";
    return R;
  }
  double total = 0;
  for (double v : sol.patch_pressure_flow_w) total -= v;
  R.face_grid_leakage_power_w = R.leakage_power_w = total;
  if (!zo.enabled) { R.ok = true; return R; }
  if (fo.cavitation == CavitationModel::SwiftStieber) {
    // its clamped cells are Dirichlet cells in the last solve but film cells
    // in the problem: the local terms would not sum to the boundary sum
    R.message = "not with Swift-Stieber cavitation (use jfo or none)";
    return R;
  }
  R.ok = true;
  double p_lo = std::numeric_limits<double>::infinity(), p_hi = -p_lo;
  for (std::size_t k = 0; k < gg.patches.size(); ++k) {
    p_lo = std::min(p_lo, pr.patch_pressure_pa[k]);
    p_hi = std::max(p_hi, pr.patch_pressure_pa[k]);
  }
  zoom::Context X{d, pair, fo, zo, pair.angular_velocity(gg.gear, omega), zo.pressure_jump_fraction * (p_hi - p_lo), {}, &R};
  X.space_pa.resize(gg.teeth);
  for (int k = 0; k < gg.teeth; ++k) X.space_pa[k] = pr.patch_pressure_pa[gg.space_patch(k)];
  const double corr = zoom::refined_correction(X, zoom::Level{gg, pr, sol, 0});
  if (R.ok) R.leakage_power_w = total + corr;
  else R.leakage_power_w = total;
  R.correction_w = R.ok ? corr : 0;
  R.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return R;
}

}  // namespace egm
