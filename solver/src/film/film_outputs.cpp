// Outputs of a film solution: the shear on the moving surface and the film
// force (egm/film.hpp).
#include <algorithm>
#include <cmath>
#include <limits>

#include "egm/film.hpp"
#include "egm/flow_factors.hpp"
#include "film/discretization.hpp"

namespace egm {

ShearField film_shear(const FilmProblem& pr, const FilmSolution& S, const FilmOptions& o) {
  const StructuredGrid& G = *pr.grid;
  ShearField F;
  F.tau_xi_pa.assign(G.cells(), 0.0);
  F.tau_eta_pa.assign(G.cells(), 0.0);
  const film::SolverRoughness rough = film::solver_roughness(pr, o);
  const double sigma = rough.sigma_m, ratio = rough.ratio, floor = rough.h_floor_m;
  for (int c = 0; c < G.cells(); ++c) {
    if (pr.cell_patch[c] != kFilmCell) continue;
    const double h = std::max(pr.h_m[c], floor);
    const double H = sigma > 0 ? h / sigma : std::numeric_limits<double>::infinity();
    const double fp = flow::phi_fp(H), ff = flow::phi_f(H), ffs = ratio * flow::Phi_fs(H);
    const double mu = S.mu_pa_s[c];
    const double ux = pr.u_xi_m_per_s.empty() ? 0.0 : pr.u_xi_m_per_s[c];
    const double ue = pr.u_eta_m_per_s.empty() ? 0.0 : pr.u_eta_m_per_s[c];
    F.tau_xi_pa[c] = -0.5 * h * fp * S.dpdxi_pa_per_m[c] - mu * (ff - ffs) * ux / h;
    F.tau_eta_pa[c] = -0.5 * h * fp * S.dpdeta_pa_per_m[c] - mu * (ff - ffs) * ue / h;
    F.power_loss_w -= (F.tau_xi_pa[c] * ux + F.tau_eta_pa[c] * ue) * pr.film_area(c);
  }
  return F;
}

FilmForce film_force(const FilmProblem& pr, const FilmSolution& S, double p_ref) {
  const StructuredGrid& G = *pr.grid;
  const int nx = G.n_xi();
  FilmForce f;
  for (int c = 0; c < G.cells(); ++c) {
    if (pr.cell_patch[c] != kFilmCell) continue;
    const int i = c % nx, j = c / nx;
    const double dF = (S.p_pa[c] - p_ref) * pr.film_area(c);
    double x = G.xi_c(i), y = G.eta_c(j);
    if (G.coords == Coords::Polar) { const double r = x; x = r * std::cos(y); y = r * std::sin(y); }
    f.force_n += dF;
    f.x_m += dF * x;
    f.y_m += dF * y;
  }
  if (f.force_n != 0) { f.x_m /= f.force_n; f.y_m /= f.force_n; }
  return f;
}

}  // namespace egm
