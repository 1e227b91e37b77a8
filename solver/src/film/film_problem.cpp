// The film problem's checks and cell areas (the cut cells of docs/model.md
// §1), the film thickness's range over the film and its edge (§2), the
// options' checks and the summary's report (egm/film.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "egm/film.hpp"

namespace egm {

bool FilmOptions::IsValid(std::string* e) const {
  auto bad = [&](const char* m) { if (e) *e = m; return false; };
  if (max_picard_iterations < 1) return bad("max_picard_iterations must be >= 1");
  if (max_newton_iterations < 1) return bad("max_newton_iterations must be >= 1");
  if (jfo_row_update_limit < 0) return bad("jfo_row_update_limit must be >= 0");
  if (!(newton_tolerance > 0)) return bad("newton_tolerance must be > 0");
  if (max_clamp_iterations < 1) return bad("max_clamp_iterations must be >= 1");
  if (!(picard_tolerance > 0)) return bad("picard_tolerance must be > 0");
  if (!(cg_relative_tolerance > 0 && cg_relative_tolerance < 1)) return bad("cg_relative_tolerance must be in (0, 1)");
  if (cg_max_iterations < 1) return bad("cg_max_iterations must be >= 1");
  if (!(h_floor_m > 0)) return bad("h_floor_m must be > 0");
  if (!(h_floor_sigma_fraction >= 0)) return bad("h_floor_sigma_fraction must be >= 0");
  return true;
}

std::string FilmSummary::BriefReport() const {
  char b[400];
  std::snprintf(b, sizeof b,
                "film solve: %s, %d unknowns, %d Picard, %d linear, %d cavitation iterations, %d cavitated cells, "
                "residual %.2e, %.2f ms%s%s",
                to_string(status), unknowns, picard_iterations, linear_iterations, newton_iterations, cavitated_cells,
                residual, wall_time_s * 1e3, message.empty() ? "" : ": ", message.c_str());
  return b;
}

FilmProblem FilmProblem::all_film(const StructuredGrid& g, const Fluid& f, double h) {
  FilmProblem p;
  p.grid = &g;
  p.cell_patch.assign(g.cells(), kFilmCell);
  p.edge_xi_lo.assign(g.n_eta, kWallCell);
  p.edge_xi_hi.assign(g.n_eta, kWallCell);
  p.edge_eta_lo.assign(g.n_xi(), kWallCell);
  p.edge_eta_hi.assign(g.n_xi(), kWallCell);
  p.h_m.assign(g.cells(), h);
  p.fluid = f;
  return p;
}

std::string FilmProblem::check() const {
  if (!grid) return "no grid";
  const std::size_t n = grid->cells();
  if (grid->n_xi() < 1 || grid->n_eta < 1) return "empty grid";
  if (cell_patch.size() != n) return "cell_patch has " + std::to_string(cell_patch.size()) + " entries, grid has " + std::to_string(n) + " cells";
  if (h_m.size() != n) return "h_m has " + std::to_string(h_m.size()) + " entries, grid has " + std::to_string(n) + " cells";
  for (auto* v : {&dhdt_m_per_s, &u_xi_m_per_s, &u_eta_m_per_s})
    if (!v->empty() && v->size() != n) return "a per-cell field (dhdt/u_xi/u_eta) has the wrong size";
  if (edge_xi_lo.size() != static_cast<std::size_t>(grid->n_eta) || edge_xi_hi.size() != static_cast<std::size_t>(grid->n_eta))
    return "edge_xi_lo/hi need n_eta entries";
  if (!grid->periodic_eta && (edge_eta_lo.size() != static_cast<std::size_t>(grid->n_xi()) ||
                              edge_eta_hi.size() != static_cast<std::size_t>(grid->n_xi())))
    return "edge_eta_lo/hi need n_xi entries";
  if (!boundary_fraction.empty() && boundary_fraction.size() != 4 * n) return "boundary_fraction needs 4 entries per cell";
  if (!edge_xi_hi_pressure_pa.empty() && edge_xi_hi_pressure_pa.size() != static_cast<std::size_t>(grid->n_eta))
    return "edge_xi_hi_pressure_pa needs n_eta entries";
  const int np = static_cast<int>(patch_pressure_pa.size());
  auto ok_label = [&](int l) { return l == kWallCell || (l >= 0 && l < np) || l == kFilmCell; };
  for (int l : cell_patch) if (!ok_label(l)) return "cell label " + std::to_string(l) + " is not a patch (have " + std::to_string(np) + ")";
  for (const auto* e : {&edge_xi_lo, &edge_xi_hi, &edge_eta_lo, &edge_eta_hi})
    for (int l : *e) if (l == kFilmCell || !ok_label(l)) return "edge label " + std::to_string(l) + " is not a patch or wall";
  for (double p : patch_pressure_pa) if (!std::isfinite(p)) return "non-finite patch pressure";
  for (std::size_t c = 0; c < n; ++c)
    if (cell_patch[c] == kFilmCell && !std::isfinite(h_m[c])) return "non-finite film thickness at cell " + std::to_string(c);
  if (!(temperature_k > 0)) return "temperature must be > 0 K";
  if (!temperature_k_cell.empty()) {
    if (temperature_k_cell.size() != n) return "temperature_k_cell has " + std::to_string(temperature_k_cell.size()) + " entries, grid has " + std::to_string(n) + " cells";
    for (double t : temperature_k_cell) if (!(t > 0) || !std::isfinite(t)) return "temperature_k_cell: non-positive or non-finite temperature";
  }
  if (sigma1_m < 0 || sigma2_m < 0) return "roughness must be >= 0";
  return "";
}

double FilmProblem::film_area(int c) const {
  const StructuredGrid& G = *grid;
  const double cell = G.area(c % G.n_xi());
  if (boundary_fraction.empty()) return cell;
  double a = cell;
  for (int s = 0; s < 4; ++s) {
    const double f = boundary_fraction[4 * static_cast<std::size_t>(c) + s];
    if (!std::isnan(f)) a += cut_strip_area(G, c, s, f);
  }
  // Each side's strip is taken on its own: where the boundary cuts deep into
  // a cell from two or three sides the strips can remove more than the cell
  // (a few cells of a tooth's corner per pitch, down to -0.35 of the cell).
  // A negative area would turn the cell's storage, shear and heat sources
  // over (a film temperature below 0 K at Case 1B, 100 bar, 500 rpm); such a
  // cell keeps kMinFilmAreaFraction of its own area (docs/model.md §1).
  return std::max(a, kMinFilmAreaFraction * cell);
}

FilmThicknessRange film_thickness_range(const FilmProblem& pr, const std::vector<double>& held) {
  const StructuredGrid& G = *pr.grid;
  const int nx = G.n_xi();
  FilmThicknessRange r{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  auto film = [&](int c) { return c >= 0 && pr.cell_patch[c] == kFilmCell; };
  for (int c = 0; c < G.cells(); ++c) {
    if (!film(c)) continue;
    const double h = pr.h_m[c];
    r.min_m = std::min(r.min_m, h);
    r.max_m = std::max(r.max_m, h);
    const int i = c % nx;
    double delta[4];  // per side: the extrapolated change to the boundary, NaN where none
    for (int side = 0; side < 4; ++side) {
      delta[side] = std::numeric_limits<double>::quiet_NaN();
      // the neighbour across `side` and across the opposite side (-1: none),
      // and the centre-to-centre distances to them
      const int nb = G.neighbour(c, side), op = G.neighbour(c, side ^ 1);
      double d_nb, d_op, d_face;  // d_face: centre to the shared face (or the domain's edge)
      if (side < 2) {
        d_nb = nb >= 0 ? 0.5 * (G.d_xi(i) + G.d_xi(nb % nx)) : 0.0;
        d_op = op >= 0 ? 0.5 * (G.d_xi(i) + G.d_xi(op % nx)) : 0.0;
        d_face = 0.5 * G.d_xi(i);
      } else {
        d_nb = d_op = G.eta_spacing(i);
        d_face = 0.5 * G.eta_spacing(i);
      }
      if (film(nb) || !film(op)) continue;  // not a boundary face, or nothing to extrapolate from
      double dP = d_face;  // the centre to the boundary
      if (nb >= 0 && !pr.boundary_fraction.empty()) {
        const double bf = pr.boundary_fraction[4 * static_cast<std::size_t>(c) + side];
        if (!std::isnan(bf)) dP = bf * d_nb;
      }
      const double dh = pr.h_m[c] - pr.h_m[op] - (held.empty() ? 0.0 : held[c] - held[op]);
      delta[side] = dh * dP / d_op;  // (dh: the extrapolated part's difference)
      r.min_m = std::min(r.min_m, h + delta[side]);
      r.max_m = std::max(r.max_m, h + delta[side]);
    }
    // a corner of the film (boundaries across a xi side and an eta side): both
    for (int sx = 0; sx < 2; ++sx)
      for (int se = 2; se < 4; ++se)
        if (!std::isnan(delta[sx]) && !std::isnan(delta[se])) {
          r.min_m = std::min(r.min_m, h + delta[sx] + delta[se]);
          r.max_m = std::max(r.max_m, h + delta[sx] + delta[se]);
        }
  }
  return r;
}

}  // namespace egm
