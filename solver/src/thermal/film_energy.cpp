// The film energy equation (docs/model.md §10): see egm/thermal.hpp for the
// equation, the boundary conditions and the discrete energy balance.
#include "egm/thermal.hpp"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/Sparse>
#include <Eigen/UmfPackSupport>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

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

namespace {

// What makes the problem or the options unusable ("" if nothing).
std::string input_error(const ThermalProblem& tp, const ThermalOptions& o) {
  std::string err;
  if (!o.IsValid(&err)) return "options: " + err;
  if (!tp.film || !tp.solution || !tp.film->grid) return "no film problem or solution";
  const FilmProblem& pr = *tp.film;
  const FilmSolution& S = *tp.solution;
  const int n = pr.grid->cells();
  if (S.face_mass_flow_kg_per_s.size() != 4 * static_cast<std::size_t>(n) || S.mu_pa_s.size() != static_cast<std::size_t>(n) ||
      S.poiseuille_dissipation_w.size() != static_cast<std::size_t>(n))
    return "film solution has no face fluxes (solve failed?)";
  if (tp.patch_temperature_k.size() != pr.patch_pressure_pa.size())
    return "patch_temperature_k needs one entry per patch (" + std::to_string(pr.patch_pressure_pa.size()) + ")";
  if (!tp.contact_heat_w_per_m2.empty() && tp.contact_heat_w_per_m2.size() != static_cast<std::size_t>(n))
    return "contact_heat_w_per_m2 has the wrong size";
  return "";
}

// The discrete energy equation K T = b of one film (egm/thermal.hpp,
// docs/model.md §10) on its film cells (the unknowns, in cell order): laid
// out row by row, solved, and the temperatures, wall fluxes and energy
// balance it gives.
class FilmEnergy {
 public:
  FilmEnergy(const ThermalProblem& tp, const ThermalOptions& o)
      : tp_(tp), o_(o), pr_(*tp.film), S_(*tp.solution), G_(*pr_.grid), n_(G_.cells()), nx_(G_.n_xi()),
        cp_(fluid_specific_heat_j_per_kgk(pr_.fluid)), kf_(fluid_thermal_conductivity_w_per_mk(pr_.fluid)),
        sigma_(tp.flow_factors ? std::hypot(pr_.sigma1_m, pr_.sigma2_m) : 0.0),
        ratio_(tp.flow_factors ? flow::roughness_ratio(pr_.sigma1_m, pr_.sigma2_m) : 0.0),
        floor_(std::max(tp.h_floor_m, tp.h_floor_sigma_fraction * sigma_)), unk_(n_, -1) {
    for (int c = 0; c < n_; ++c)
      if (pr_.cell_patch[c] == kFilmCell) { unk_[c] = static_cast<int>(cell_of_.size()); cell_of_.push_back(c); }
    nu_ = static_cast<int>(cell_of_.size());
  }

  int unknowns() const { return nu_; }

  // Patch cells at their patch's temperature, walls NaN; no wall flux yet.
  void initial_fields(ThermalSolution& T) const {
    T.temperature_k.assign(n_, std::numeric_limits<double>::quiet_NaN());
    for (int c = 0; c < n_; ++c)
      if (pr_.cell_patch[c] >= 0) T.temperature_k[c] = tp_.patch_temperature_k[pr_.cell_patch[c]];
    T.bushing_heat_flux_w_per_m2.assign(n_, 0.0);
    T.gear_heat_flux_w_per_m2.assign(n_, 0.0);
  }

  // K row by row, laid out in place (each row: its film neighbours' entries
  // in the order made, then the diagonal; sorted and repeated columns summed
  // in that order, as setFromTriplets would); the sources' totals into T.
  void assemble(ThermalSolution& T) {
    K_.resize(nu_, nu_);
    K_.resizeNonZeros(9 * static_cast<Eigen::Index>(nu_));  // at most 2 per side and the diagonal
    k_outer_ = K_.outerIndexPtr();
    k_inner_ = K_.innerIndexPtr();
    k_value_ = K_.valuePtr();
    kn_ = 0;
    b_ = Eigen::VectorXd::Zero(nu_);
    diag_ = Eigen::VectorXd::Zero(nu_);
    gb_.assign(n_, 0.0);
    gg_.assign(n_, 0.0);
    area_.assign(n_, 0.0);
    for (int u = 0; u < nu_; ++u) {
      const int c = cell_of_[u];
      Row row;
      const double A = pr_.film_area(c);
      area_[c] = A;
      const double h = h_cell(c);
      sources(u, c, A, h, T);
      wall_sinks(u, c, A, h);
      convection_and_conduction(u, c, h, row);
      row.add(u, diag_[u]);
      append_row(u, row);
    }
    k_outer_[nu_] = kn_;
    K_.resizeNonZeros(kn_);
  }

  // The matrix is an M-matrix, strongly diagonally dominant where the walls
  // conduct: BiCGSTAB with a Jacobi preconditioner converges in a few tens of
  // iterations (to a residual far below the energy-balance tolerance);
  // UMFPACK when it does not (adiabatic or nearly adiabatic walls).
  bool solve(Eigen::VectorXd& x, ThermalSolution& T) const { return solve_iterative(x) || solve_direct(x, T); }

  // The film cells' temperatures, the wall fluxes and their totals, the
  // film's maximum and area-weighted mean temperature.
  void temperatures_and_wall_fluxes(const Eigen::VectorXd& x, ThermalSolution& T) const {
    double asum = 0, tsum = 0;
    T.max_temperature_k = -std::numeric_limits<double>::infinity();
    for (int u = 0; u < nu_; ++u) {
      const int c = cell_of_[u];
      const double Tc = x[u];
      T.temperature_k[c] = Tc;
      T.max_temperature_k = std::max(T.max_temperature_k, Tc);
      asum += area_[c];
      tsum += area_[c] * Tc;
      const double qb = gb_[c] * (Tc - tp_.bushing_temperature_k), qg = gg_[c] * (Tc - tp_.gear_temperature_k);
      T.bushing_heat_w += qb;
      T.gear_heat_w += qg;
      T.bushing_heat_flux_w_per_m2[c] = qb / area_[c];
      T.gear_heat_flux_w_per_m2[c] = qg / area_[c];
    }
    T.mean_temperature_k = tsum / asum;
  }

  // The enthalpy carried out through the patch faces and by the squeeze
  // (relative to T_ref), and the balance's relative error.
  void energy_balance(ThermalSolution& T) const {
    const double Tref = tp_.reference_temperature_k;
    for (int u = 0; u < nu_; ++u) {
      const int c = cell_of_[u];
      double net_out = 0;
      for (int s = 0; s < 4; ++s) {
        const double m = S_.face_mass_flow_kg_per_s[4 * static_cast<std::size_t>(c) + s];
        net_out += m;
        int edge = kWallCell;
        const int N = neighbour(c, s, &edge);
        if (N >= 0 && pr_.cell_patch[N] == kFilmCell) continue;
        const int label = N >= 0 ? pr_.cell_patch[N] : edge;
        const double Tin = label >= 0 ? tp_.patch_temperature_k[label] : Tref;
        T.enthalpy_outflow_w += cp_ * m * ((m > 0 ? T.temperature_k[c] : Tin) - Tref);
      }
      T.squeeze_enthalpy_w += cp_ * (-net_out) * (T.temperature_k[c] - Tref);
    }
    T.viscous_heat_w = T.couette_heat_w + T.poiseuille_heat_w;
    const double gen = T.generated_w();
    const double out = T.enthalpy_outflow_w + T.squeeze_enthalpy_w + T.bushing_heat_w + T.gear_heat_w;
    T.balance_error = gen > 0 ? std::abs(gen - out) / gen : std::abs(out);
  }

 private:
  using Matrix = Eigen::SparseMatrix<double, Eigen::RowMajor>;
  // One row's entries (column, value) in the order made.
  struct Row {
    std::pair<int, double> entry[9];
    int n = 0;
    void add(int col, double value) { entry[n++] = {col, value}; }
  };

  double h_cell(int c) const { return std::max(pr_.h_m[c], floor_); }

  // Neighbour across side s of cell c (-1: domain edge) and the edge's label.
  int neighbour(int c, int s, int* edge_label) const {
    const int nb = G_.neighbour(c, s), i = c % nx_, j = c / nx_;
    *edge_label = nb >= 0 ? kWallCell
                  : s == 0 ? pr_.edge_xi_lo[j] : s == 1 ? pr_.edge_xi_hi[j] : s == 2 ? pr_.edge_eta_lo[i] : pr_.edge_eta_hi[i];
    return nb;
  }

  // Sources: Couette shear dissipation, pressure-flow dissipation, contact friction heat.
  void sources(int u, int c, double A, double h, ThermalSolution& T) {
    const double H = sigma_ > 0 ? h / sigma_ : std::numeric_limits<double>::infinity();
    const double ff = tp_.flow_factors ? flow::phi_f(H) - ratio_ * flow::Phi_fs(H) : 1.0;
    const double ux = pr_.u_xi_m_per_s.empty() ? 0.0 : pr_.u_xi_m_per_s[c];
    const double ue = pr_.u_eta_m_per_s.empty() ? 0.0 : pr_.u_eta_m_per_s[c];
    const double qc = S_.mu_pa_s[c] * ff * (ux * ux + ue * ue) / h * A;
    const double qp = S_.poiseuille_dissipation_w[c];
    const double qa = tp_.contact_heat_w_per_m2.empty() ? 0.0 : tp_.contact_heat_w_per_m2[c] * A;
    T.couette_heat_w += qc;
    T.poiseuille_heat_w += qp;
    T.contact_heat_w += qa;
    b_[u] += qc + qp + qa;
  }

  // Sinks: the two walls, film-to-wall 6 k_f / h in series with the solid's k_w / L_w.
  void wall_sinks(int u, int c, double A, double h) {
    auto wall = [&](double Cw) { return Cw > 0 ? A / (h / (6 * kf_) + 1 / Cw) : 0.0; };
    gb_[c] = wall(tp_.bushing_conductance_w_per_m2k);
    gg_[c] = wall(tp_.gear_conductance_w_per_m2k);
    diag_[u] += gb_[c] + gg_[c];
    b_[u] += gb_[c] * tp_.bushing_temperature_k + gg_[c] * tp_.gear_temperature_k;
  }

  // Convection (upwind, inflow faces) and conduction (film neighbours).
  void convection_and_conduction(int u, int c, double h, Row& row) {
    const int i = c % nx_;
    for (int s = 0; s < 4; ++s) {
      const double m = S_.face_mass_flow_kg_per_s[4 * static_cast<std::size_t>(c) + s];
      int edge = kWallCell;
      const int N = neighbour(c, s, &edge);
      const bool film_nb = N >= 0 && pr_.cell_patch[N] == kFilmCell;
      if (film_nb) {
        if (m < 0) { diag_[u] += -cp_ * m; row.add(unk_[N], cp_ * m); }
        if (o_.inplane_conduction) {
          double L, dist;
          if (s < 2) {
            const int in = N % nx_;
            L = G_.xi_face_length(s == 0 ? i : i + 1);
            dist = 0.5 * (G_.d_xi(i) + G_.d_xi(in));
          } else {
            L = G_.eta_face_length(i);
            dist = G_.eta_spacing(i);
          }
          const double kap = kf_ * 0.5 * (h + h_cell(N)) * L / dist;
          diag_[u] += kap;
          row.add(unk_[N], -kap);
        }
      } else if (m < 0) {  // inflow from a patch at its temperature
        const int label = N >= 0 ? pr_.cell_patch[N] : edge;
        const double Tin = label >= 0 ? tp_.patch_temperature_k[label] : tp_.reference_temperature_k;
        diag_[u] += -cp_ * m;
        b_[u] += -cp_ * m * Tin;
      }
    }
  }

  // Row u into K: its entries sorted by column (stable: repeated columns keep
  // their order), repeated columns summed.
  void append_row(int u, Row& row) {
    for (int q = 1; q < row.n; ++q)
      for (int r = q; r > 0 && row.entry[r].first < row.entry[r - 1].first; --r) std::swap(row.entry[r], row.entry[r - 1]);
    k_outer_[u] = kn_;
    for (int q = 0; q < row.n; ++q) {
      if (q > 0 && row.entry[q].first == row.entry[q - 1].first) { k_value_[kn_ - 1] += row.entry[q].second; continue; }
      k_inner_[kn_] = row.entry[q].first;
      k_value_[kn_++] = row.entry[q].second;
    }
  }

  // From the temperatures the film was solved with, where it has them (the
  // march's last field of this step: fewer iterations to the same
  // tolerance); else from the solids' mean.
  Eigen::VectorXd initial_guess() const {
    Eigen::VectorXd x0 = Eigen::VectorXd::Constant(nu_, 0.5 * (tp_.bushing_temperature_k + tp_.gear_temperature_k));
    if (pr_.temperature_k_cell.size() == static_cast<std::size_t>(n_))
      for (int u = 0; u < nu_; ++u)
        if (std::isfinite(pr_.temperature_k_cell[cell_of_[u]])) x0[u] = pr_.temperature_k_cell[cell_of_[u]];
    return x0;
  }

  bool solve_iterative(Eigen::VectorXd& x) const {
    Eigen::BiCGSTAB<Matrix, Eigen::DiagonalPreconditioner<double>> it;
    it.setTolerance(o_.iterative_tolerance);
    it.setMaxIterations(200);
    it.compute(K_);
    if (it.info() != Eigen::Success) return false;
    x = it.solveWithGuess(b_, initial_guess());
    return it.info() == Eigen::Success && x.allFinite();
  }

  bool solve_direct(Eigen::VectorXd& x, ThermalSolution& T) const {
    Eigen::SparseMatrix<double> Kc = K_;
    Eigen::UmfPackLU<Eigen::SparseMatrix<double>> lu;
    lu.compute(Kc);
    if (lu.info() != Eigen::Success) {
      T.status = SolveStatus::LinearSolverFailed;
      T.message = "UMFPACK factorization of the energy equation failed (a film cell with no flow and adiabatic walls?)";
      return false;
    }
    x = lu.solve(b_);
    if (lu.info() != Eigen::Success || !x.allFinite()) {
      T.status = SolveStatus::LinearSolverFailed;
      T.message = "energy equation solve failed";
      return false;
    }
    return true;
  }

  const ThermalProblem& tp_;
  const ThermalOptions& o_;
  const FilmProblem& pr_;
  const FilmSolution& S_;
  const StructuredGrid& G_;
  const int n_, nx_;
  const double cp_, kf_;     // the fluid's specific heat (J/(kg K)) and conductivity (W/(m K))
  const double sigma_, ratio_;  // combined roughness (m, 0 without flow factors) and roughness ratio
  const double floor_;       // the film thickness floor (m)
  std::vector<int> unk_, cell_of_;  // cell -> unknown (-1: none), unknown -> cell
  int nu_ = 0;
  Matrix K_;
  int *k_outer_ = nullptr, *k_inner_ = nullptr;
  double* k_value_ = nullptr;
  int kn_ = 0;               // entries of K laid out so far
  Eigen::VectorXd b_, diag_;
  std::vector<double> gb_, gg_, area_;  // wall conductances (W/K) per cell, film areas (m^2)
};

}  // namespace

ThermalSolution solve_film_temperature(const ThermalProblem& tp, const ThermalOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  ThermalSolution T;
  T.message = input_error(tp, o);
  if (!T.message.empty()) return T;
  FilmEnergy eq(tp, o);
  eq.initial_fields(T);
  if (eq.unknowns() == 0) { T.status = SolveStatus::Converged; T.message = "no film cells"; return T; }
  eq.assemble(T);
  Eigen::VectorXd x;
  if (!eq.solve(x, T)) return T;
  eq.temperatures_and_wall_fluxes(x, T);
  eq.energy_balance(T);
  T.status = SolveStatus::Converged;
  T.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return T;
}

}  // namespace egm
