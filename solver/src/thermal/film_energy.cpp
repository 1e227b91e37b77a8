// Film energy equation: see egm/thermal.hpp for the equation, the boundary
// conditions and the discrete energy balance.
#include "egm/thermal.hpp"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/Sparse>
#include <Eigen/UmfPackSupport>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "egm/flow_factors.hpp"

namespace egm {

bool ThermalOptions::IsValid(std::string* e) const {
  auto bad = [&](const char* m) { if (e) *e = m; return false; };
  if (!std::isnan(bushing_conduction_length_m) && !(bushing_conduction_length_m > 0))
    return bad("bushing_conduction_length_m must be > 0 (or NaN for the bushing thickness)");
  if (!std::isnan(gear_conduction_length_m) && !(gear_conduction_length_m > 0))
    return bad("gear_conduction_length_m must be > 0 (or NaN for the module)");
  return true;
}

ThermalSolution solve_film_temperature(const ThermalProblem& tp, const ThermalOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  ThermalSolution T;
  std::string err;
  if (!o.IsValid(&err)) { T.message = "options: " + err; return T; }
  if (!tp.film || !tp.solution || !tp.film->grid) { T.message = "no film problem or solution"; return T; }
  const FilmProblem& pr = *tp.film;
  const FilmSolution& S = *tp.solution;
  const StructuredGrid& G = *pr.grid;
  const int n = G.cells(), nx = G.n_xi();
  if (S.face_mass_flow_kg_per_s.size() != 4 * static_cast<std::size_t>(n) || S.mu_pa_s.size() != static_cast<std::size_t>(n) ||
      S.poiseuille_dissipation_w.size() != static_cast<std::size_t>(n)) {
    T.message = "film solution has no face fluxes (solve failed?)";
    return T;
  }
  if (tp.patch_temperature_k.size() != pr.patch_pressure_pa.size()) {
    T.message = "patch_temperature_k needs one entry per patch (" + std::to_string(pr.patch_pressure_pa.size()) + ")";
    return T;
  }
  if (!tp.contact_heat_w_per_m2.empty() && tp.contact_heat_w_per_m2.size() != static_cast<std::size_t>(n)) {
    T.message = "contact_heat_w_per_m2 has the wrong size";
    return T;
  }
  const double cp = fluid_specific_heat_j_per_kgk(pr.fluid);
  const double kf = fluid_thermal_conductivity_w_per_mk(pr.fluid);
  const double sigma = tp.flow_factors ? std::hypot(pr.sigma1_m, pr.sigma2_m) : 0.0;
  const double ratio = tp.flow_factors ? flow::roughness_ratio(pr.sigma1_m, pr.sigma2_m) : 0.0;
  const double floor = std::max(tp.h_floor_m, tp.h_floor_sigma_fraction * sigma);
  auto hcell = [&](int c) { return std::max(pr.h_m[c], floor); };

  std::vector<int> unk(n, -1), cell_of;
  for (int c = 0; c < n; ++c)
    if (pr.cell_patch[c] == kFilmCell) { unk[c] = static_cast<int>(cell_of.size()); cell_of.push_back(c); }
  const int nu = static_cast<int>(cell_of.size());
  T.temperature_k.assign(n, std::numeric_limits<double>::quiet_NaN());
  for (int c = 0; c < n; ++c)
    if (pr.cell_patch[c] >= 0) T.temperature_k[c] = tp.patch_temperature_k[pr.cell_patch[c]];
  T.bushing_heat_flux_w_per_m2.assign(n, 0.0);
  T.gear_heat_flux_w_per_m2.assign(n, 0.0);
  if (nu == 0) { T.status = SolveStatus::Converged; T.message = "no film cells"; return T; }

  // Neighbour across side s of cell c (-1: domain edge) and the edge's label.
  auto neighbour = [&](int c, int s, int* edge_label) {
    const int nb = G.neighbour(c, s), i = c % nx, j = c / nx;
    *edge_label = nb >= 0 ? kWallCell
                  : s == 0 ? pr.edge_xi_lo[j] : s == 1 ? pr.edge_xi_hi[j] : s == 2 ? pr.edge_eta_lo[i] : pr.edge_eta_hi[i];
    return nb;
  };

  // K row by row, laid out in place (each row: its film neighbours' entries
  // in the order made, then the diagonal; sorted and repeated columns summed
  // in that order, as setFromTriplets would)
  Eigen::SparseMatrix<double, Eigen::RowMajor> K(nu, nu);
  K.resizeNonZeros(9 * static_cast<Eigen::Index>(nu));  // at most 2 per side and the diagonal
  int *k_outer = K.outerIndexPtr(), *k_inner = K.innerIndexPtr();
  double* k_value = K.valuePtr();
  int kn = 0;
  Eigen::VectorXd b = Eigen::VectorXd::Zero(nu), diag = Eigen::VectorXd::Zero(nu);
  std::vector<double> gb(n, 0.0), gg(n, 0.0), area(n, 0.0);  // wall conductances (W/K) per cell
  for (int u = 0; u < nu; ++u) {
    const int c = cell_of[u];
    const int i = c % nx;
    std::pair<int, double> row[9];  // this row's entries
    int nr = 0;
    const double A = pr.film_area(c);
    area[c] = A;
    const double h = hcell(c);
    // sources: Couette shear dissipation, pressure-flow dissipation, contact friction heat
    const double H = sigma > 0 ? h / sigma : std::numeric_limits<double>::infinity();
    const double ff = tp.flow_factors ? flow::phi_f(H) - ratio * flow::Phi_fs(H) : 1.0;
    const double ux = pr.u_xi_m_per_s.empty() ? 0.0 : pr.u_xi_m_per_s[c];
    const double ue = pr.u_eta_m_per_s.empty() ? 0.0 : pr.u_eta_m_per_s[c];
    const double qc = S.mu_pa_s[c] * ff * (ux * ux + ue * ue) / h * A;
    const double qp = S.poiseuille_dissipation_w[c];
    const double qa = tp.contact_heat_w_per_m2.empty() ? 0.0 : tp.contact_heat_w_per_m2[c] * A;
    T.couette_heat_w += qc;
    T.poiseuille_heat_w += qp;
    T.contact_heat_w += qa;
    b[u] += qc + qp + qa;
    // sinks: the two walls, film-to-wall 6 k_f / h in series with the solid's k_w / L_w
    auto wall = [&](double Cw) { return Cw > 0 ? A / (h / (6 * kf) + 1 / Cw) : 0.0; };
    gb[c] = wall(tp.bushing_conductance_w_per_m2k);
    gg[c] = wall(tp.gear_conductance_w_per_m2k);
    diag[u] += gb[c] + gg[c];
    b[u] += gb[c] * tp.bushing_temperature_k + gg[c] * tp.gear_temperature_k;
    // convection (upwind, inflow faces) and conduction (film neighbours)
    for (int s = 0; s < 4; ++s) {
      const double m = S.face_mass_flow_kg_per_s[4 * static_cast<std::size_t>(c) + s];
      int edge = kWallCell;
      const int N = neighbour(c, s, &edge);
      const bool film_nb = N >= 0 && pr.cell_patch[N] == kFilmCell;
      if (film_nb) {
        if (m < 0) { diag[u] += -cp * m; row[nr++] = {unk[N], cp * m}; }
        if (o.inplane_conduction) {
          double L, dist;
          if (s < 2) {
            const int in = N % nx;
            L = G.xi_face_length(s == 0 ? i : i + 1);
            dist = 0.5 * (G.d_xi(i) + G.d_xi(in));
          } else {
            L = G.eta_face_length(i);
            dist = G.eta_spacing(i);
          }
          const double kap = kf * 0.5 * (h + hcell(N)) * L / dist;
          diag[u] += kap;
          row[nr++] = {unk[N], -kap};
        }
      } else if (m < 0) {  // inflow from a patch at its temperature
        const int label = N >= 0 ? pr.cell_patch[N] : edge;
        const double Tin = label >= 0 ? tp.patch_temperature_k[label] : tp.reference_temperature_k;
        diag[u] += -cp * m;
        b[u] += -cp * m * Tin;
      }
    }
    row[nr++] = {u, diag[u]};
    for (int q = 1; q < nr; ++q)  // (stable: repeated columns keep their order)
      for (int r = q; r > 0 && row[r].first < row[r - 1].first; --r) std::swap(row[r], row[r - 1]);
    k_outer[u] = kn;
    for (int q = 0; q < nr; ++q) {
      if (q > 0 && row[q].first == row[q - 1].first) { k_value[kn - 1] += row[q].second; continue; }
      k_inner[kn] = row[q].first;
      k_value[kn++] = row[q].second;
    }
  }
  k_outer[nu] = kn;
  K.resizeNonZeros(kn);
  // The matrix is an M-matrix, strongly diagonally dominant where the walls
  // conduct: BiCGSTAB with a Jacobi preconditioner converges in a few tens of iterations
  // (to a residual far below the energy-balance tolerance); UMFPACK when
  // it does not (adiabatic or nearly adiabatic walls).
  Eigen::VectorXd x;
  bool solved = false;
  {
    Eigen::BiCGSTAB<Eigen::SparseMatrix<double, Eigen::RowMajor>, Eigen::DiagonalPreconditioner<double>> it;
    it.setTolerance(o.iterative_tolerance);
    it.setMaxIterations(200);
    it.compute(K);
    if (it.info() == Eigen::Success) {
      // From the temperatures the film was solved with, where it has them
      // (the march's last field of this step: fewer iterations to the same
      // tolerance); else from the solids' mean.
      Eigen::VectorXd x0 = Eigen::VectorXd::Constant(nu, 0.5 * (tp.bushing_temperature_k + tp.gear_temperature_k));
      if (pr.temperature_k_cell.size() == static_cast<std::size_t>(n))
        for (int u = 0; u < nu; ++u)
          if (std::isfinite(pr.temperature_k_cell[cell_of[u]])) x0[u] = pr.temperature_k_cell[cell_of[u]];
      x = it.solveWithGuess(b, x0);
      solved = it.info() == Eigen::Success && x.allFinite();
    }
  }
  if (!solved) {
    Eigen::SparseMatrix<double> Kc = K;
    Eigen::UmfPackLU<Eigen::SparseMatrix<double>> lu;
    lu.compute(Kc);
    if (lu.info() != Eigen::Success) {
      T.status = SolveStatus::LinearSolverFailed;
      T.message = "UMFPACK factorization of the energy equation failed (a film cell with no flow and adiabatic walls?)";
      return T;
    }
    x = lu.solve(b);
    if (lu.info() != Eigen::Success || !x.allFinite()) {
      T.status = SolveStatus::LinearSolverFailed;
      T.message = "energy equation solve failed";
      return T;
    }
  }
  // Temperatures, wall fluxes and the energy balance.
  double asum = 0, tsum = 0;
  T.max_temperature_k = -std::numeric_limits<double>::infinity();
  for (int u = 0; u < nu; ++u) {
    const int c = cell_of[u];
    const double Tc = x[u];
    T.temperature_k[c] = Tc;
    T.max_temperature_k = std::max(T.max_temperature_k, Tc);
    asum += area[c];
    tsum += area[c] * Tc;
    const double qb = gb[c] * (Tc - tp.bushing_temperature_k), qg = gg[c] * (Tc - tp.gear_temperature_k);
    T.bushing_heat_w += qb;
    T.gear_heat_w += qg;
    T.bushing_heat_flux_w_per_m2[c] = qb / area[c];
    T.gear_heat_flux_w_per_m2[c] = qg / area[c];
  }
  T.mean_temperature_k = tsum / asum;
  const double Tref = tp.reference_temperature_k;
  for (int u = 0; u < nu; ++u) {
    const int c = cell_of[u];
    double net_out = 0;
    for (int s = 0; s < 4; ++s) {
      const double m = S.face_mass_flow_kg_per_s[4 * static_cast<std::size_t>(c) + s];
      net_out += m;
      int edge = kWallCell;
      const int N = neighbour(c, s, &edge);
      if (N >= 0 && pr.cell_patch[N] == kFilmCell) continue;
      const int label = N >= 0 ? pr.cell_patch[N] : edge;
      const double Tin = label >= 0 ? tp.patch_temperature_k[label] : Tref;
      T.enthalpy_outflow_w += cp * m * ((m > 0 ? T.temperature_k[c] : Tin) - Tref);
    }
    T.squeeze_enthalpy_w += cp * (-net_out) * (T.temperature_k[c] - Tref);
  }
  T.viscous_heat_w = T.couette_heat_w + T.poiseuille_heat_w;
  const double gen = T.generated_w();
  const double out = T.enthalpy_outflow_w + T.squeeze_enthalpy_w + T.bushing_heat_w + T.gear_heat_w;
  T.balance_error = gen > 0 ? std::abs(gen - out) / gen : std::abs(out);
  T.status = SolveStatus::Converged;
  T.wall_time_in_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return T;
}

}  // namespace egm
