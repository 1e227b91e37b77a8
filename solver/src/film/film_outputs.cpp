// Outputs of a film solution (docs/model.md §7, §8): its mass flows and
// dissipation, the properties and pressure gradient per cell, the shear on
// the moving surface and the film force.
#include <algorithm>
#include <cmath>
#include <limits>

#include "egm/film.hpp"
#include "egm/flow_factors.hpp"
#include "film/discretization.hpp"
#include "film/film_outputs.hpp"

namespace egm::film {

double film_mass_balance(const FilmProblem& pr, const Discretization& D, const PsiTable& table, const FilmState& s,
                         FilmSolution& S) {
  const StructuredGrid& G = *pr.grid;
  const int nu = static_cast<int>(D.cell_of.size());
  const Eigen::VectorXd& x = s.x;
  const std::vector<double>& rho = s.rho;
  const std::vector<double>& theta = s.theta;
  S.patch_mass_flow_kg_per_s.assign(pr.patch_pressure_pa.size(), 0.0);
  S.patch_volume_flow_m3_per_s.assign(pr.patch_pressure_pa.size(), 0.0);
  S.patch_pressure_flow_w.assign(pr.patch_pressure_pa.size(), 0.0);
  std::vector<double> imbalance(nu, 0.0);
  S.face_mass_flow_kg_per_s.assign(4 * static_cast<std::size_t>(G.cells()), 0.0);
  S.poiseuille_dissipation_w.assign(G.cells(), 0.0);
  S.cell_squeeze_mass_kg_per_s.assign(G.cells(), 0.0);
  double scale = 0;
  for (const InteriorFace& f : D.inner) {
    const int a = D.unknown[f.P], bb = D.unknown[f.N];
    const double th = f.couette >= 0 ? theta[f.P] : theta[f.N];
    const double mp = f.a * (x[a] - x[bb]);
    const double m = mp + 0.5 * (rho[f.P] + rho[f.N]) * f.couette * th;
    imbalance[a] += m;
    imbalance[bb] -= m;
    S.face_mass_flow_kg_per_s[4 * static_cast<std::size_t>(f.P) + f.sP] += m;
    S.face_mass_flow_kg_per_s[4 * static_cast<std::size_t>(f.N) + f.sN] -= m;
    const double w = mp / (0.5 * (rho[f.P] + rho[f.N])) * (S.p_pa[f.P] - S.p_pa[f.N]);  // Q_pressure dp >= 0
    S.poiseuille_dissipation_w[f.P] += 0.5 * w;
    S.poiseuille_dissipation_w[f.N] += 0.5 * w;
  }
  for (const BoundaryFace& f : D.bnd) {
    const int u = D.unknown[f.P];
    const double mp = f.a * (x[u] - table.psi(f.p_face));
    const double m = mp + rho[f.P] * f.couette * (f.couette >= 0 ? theta[f.P] : 1.0);
    S.face_mass_flow_kg_per_s[4 * static_cast<std::size_t>(f.P) + f.sP] += m;
    S.poiseuille_dissipation_w[f.P] += mp / rho[f.P] * (S.p_pa[f.P] - f.p_face);
    imbalance[u] += m;
    S.patch_mass_flow_kg_per_s[f.patch] += m;
    S.patch_volume_flow_m3_per_s[f.patch] += m / rho[f.P];
    S.patch_pressure_flow_w[f.patch] += f.p_face * m / rho[f.P];
    scale += std::abs(m);
  }
  double sq_scale = 0;
  for (int u = 0; u < nu; ++u) {
    const double m = rho[D.cell_of[u]] * D.squeeze[u] * theta[D.cell_of[u]];
    imbalance[u] += m;
    S.cell_squeeze_mass_kg_per_s[D.cell_of[u]] = m;
    S.squeeze_mass_rate_kg_per_s += m;
    sq_scale += std::abs(m);
  }
  double net = S.squeeze_mass_rate_kg_per_s;
  for (double m : S.patch_mass_flow_kg_per_s) net += m;
  S.net_mass_error_kg_per_s = net;
  const double flow_scale = std::max(0.5 * scale + sq_scale, 1e-300);
  double rmax = 0;
  for (double r : imbalance) rmax = std::max(rmax, std::abs(r));
  return rmax / flow_scale;
}

void cell_properties(const FilmProblem& pr, const Discretization& D, FilmSolution& S) {
  const StructuredGrid& G = *pr.grid;
  S.rho_kg_per_m3.assign(G.cells(), 0.0);
  S.mu_pa_s.assign(G.cells(), 0.0);
  // (a patch's cells share its pressure and temperature: the laws are
  // evaluated once per run of cells in the same state)
  // (the viscosity law's temperature part: the discretisation's for the
  // film cells with a temperature field, else once per temperature)
  const std::vector<double>* part = D.temperature ? &D.temperature->viscosity_part : nullptr;
  double last_p = std::numeric_limits<double>::quiet_NaN(), last_T = last_p, rho_c = 0, mu_c = 0;
  double part_T = last_p, part_at_T = 0;
  for (int c = 0; c < G.cells(); ++c) {
    const double p = std::max(S.p_pa[c], 0.0);
    const double Tc = pr.cell_temperature_k(c);
    if (!(p == last_p && Tc == last_T)) {
      rho_c = pr.fluid.density_kg_per_m3(p, Tc);
      double part_c;
      if (part && D.unknown[c] >= 0) {
        part_c = (*part)[D.unknown[c]];
      } else {
        if (!(Tc == part_T)) { part_at_T = pr.fluid.viscosity_temperature_part(Tc); part_T = Tc; }
        part_c = part_at_T;
      }
      mu_c = pr.fluid.viscosity_from_parts(p, rho_c, part_c);
      last_p = p;
      last_T = Tc;
    }
    S.rho_kg_per_m3[c] = rho_c;
    S.mu_pa_s[c] = mu_c;
  }
}

void pressure_gradients(const FilmProblem& pr, const Discretization& D, FilmSolution& S) {
  const StructuredGrid& G = *pr.grid;
  const int nx = G.n_xi();
  S.dpdxi_pa_per_m.assign(G.cells(), 0.0);
  S.dpdeta_pa_per_m.assign(G.cells(), 0.0);
  // face pressure towards neighbour: film -> linear interpolation, Dirichlet -> its value, wall -> own
  auto face_p = [&](int c, int N, int edge_label, double dP, double dN, double p_override) {
    if (N >= 0 && pr.cell_patch[N] == kFilmCell) return S.p_pa[c] + (S.p_pa[N] - S.p_pa[c]) * dP / (dP + dN);
    const int label = N >= 0 ? pr.cell_patch[N] : edge_label;
    if (label == kWallCell) return S.p_pa[c];
    return std::isnan(p_override) ? pr.patch_pressure_pa[label] : p_override;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int c : D.cell_of) {
    const int i = c % nx, j = c / nx;
    const double dxi = G.d_xi(i);
    const double p_xi_lo = i > 0 ? face_p(c, c - 1, 0, 0.5 * dxi, 0.5 * G.d_xi(i - 1), nan)
                                 : face_p(c, -1, pr.edge_xi_lo[j], 0, 0, nan);
    const double p_xi_hi = i < nx - 1 ? face_p(c, c + 1, 0, 0.5 * dxi, 0.5 * G.d_xi(i + 1), nan)
                                      : face_p(c, -1, pr.edge_xi_hi[j], 0, 0,
                                               pr.edge_xi_hi_pressure_pa.empty() ? nan : pr.edge_xi_hi_pressure_pa[j]);
    const int Nlo = G.neighbour(c, 2), Nhi = G.neighbour(c, 3);
    const double p_eta_lo = face_p(c, Nlo, Nlo < 0 ? pr.edge_eta_lo[i] : 0, 0.5, 0.5, nan);
    const double p_eta_hi = face_p(c, Nhi, Nhi < 0 ? pr.edge_eta_hi[i] : 0, 0.5, 0.5, nan);
    S.dpdxi_pa_per_m[c] = (p_xi_hi - p_xi_lo) / dxi;
    S.dpdeta_pa_per_m[c] = (p_eta_hi - p_eta_lo) / G.eta_spacing(i);
  }
}

}  // namespace egm::film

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
