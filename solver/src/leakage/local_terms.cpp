// The leakage power as a sum of local terms (egm/zoom.hpp, docs/model.md §7).
#include <algorithm>
#include <cmath>

#include "leakage/refinement.hpp"

namespace egm {

namespace zoom {

std::vector<char> zone_mask(const StructuredGrid& G, const std::vector<ZoomZone>& zones) {
  std::vector<char> in(G.cells(), 0);
  for (const ZoomZone& z : zones)
    for (int jj = 0; jj < z.nj; ++jj)
      for (int i = z.i0; i <= z.i1; ++i) in[G.index(i, (z.j0 + jj) % G.n_eta)] = 1;
  return in;
}

double local_power(const FilmProblem& pr, const FilmSolution& sol, const std::vector<char>& in) {
  const StructuredGrid& G = *pr.grid;
  auto inside = [&](int c) { return in.empty() || in[c]; };
  double w = 0;
  for (int c = 0; c < G.cells(); ++c) {
    if (pr.cell_patch[c] != kFilmCell) continue;
    const double pc = sol.p_pa[c] / sol.rho_kg_per_m3[c];  // p / rho of the cell
    const bool ic = inside(c);
    if (ic) w += pc * sol.cell_squeeze_mass_kg_per_s[c];
    for (int s = 0; s < 4; ++s) {
      const double m = sol.face_mass_flow_kg_per_s[4 * static_cast<std::size_t>(c) + s];
      if (m == 0) continue;
      const int nb = G.neighbour(c, s);
      if (nb >= 0 && pr.cell_patch[nb] == kFilmCell) {  // interior face, half from each side
        const int n_in = ic + inside(nb);
        if (n_in) w += 0.25 * n_in * m * (pc - sol.p_pa[nb] / sol.rho_kg_per_m3[nb]);
        continue;
      }
      const double p_face = nb >= 0 ? pr.patch_pressure_pa[pr.cell_patch[nb]] : edge_pressure(pr, c, s);
      if (std::isnan(p_face)) continue;
      double part = ic ? 1.0 : 0.0;
      if (nb >= 0 && inside(nb) != ic) {  // the boundary face crosses the box's edge
        double fr = pr.boundary_fraction.empty() ? 0.5 : pr.boundary_fraction[4 * static_cast<std::size_t>(c) + s];
        if (std::isnan(fr)) fr = 0.5;
        part = ic ? std::min(fr, 0.5) / fr : std::max(0.0, fr - 0.5) / fr;
      }
      if (part > 0) w += part * m * (sol.p_pa[c] - p_face) / sol.rho_kg_per_m3[c];
    }
  }
  return w;
}

}  // namespace zoom

double leakage_power_terms(const FilmProblem& pr, const FilmSolution& sol, const std::vector<ZoomZone>* zones) {
  return zoom::local_power(pr, sol, zones ? zoom::zone_mask(*pr.grid, *zones) : std::vector<char>{});
}

}  // namespace egm
