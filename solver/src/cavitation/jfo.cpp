// The JFO cavitation solver (docs/model.md §5): see jfo.hpp.
#include "cavitation/jfo.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <utility>

namespace egm::cavitation {

using film::BoundaryFace;
using film::InteriorFace;

namespace {

// The unknowns of each interior face (the Jacobian's pattern).
std::vector<std::pair<int, int>> face_unknowns(const film::Discretization& D) {
  std::vector<std::pair<int, int>> faces(D.inner.size());
  for (std::size_t k = 0; k < D.inner.size(); ++k) faces[k] = {D.unknown[D.inner[k].P], D.unknown[D.inner[k].N]};
  return faces;
}

}  // namespace

JfoSolver::JfoSolver(const FilmProblem& pr, const film::Discretization& D, const film::PsiTable& table,
                     const FilmOptions& o, std::vector<double>& rho, Eigen::VectorXd& x, std::vector<double>& theta)
    : pr_(pr), D_(D), table_(table), o_(o), rho_(rho), x_(x), theta_(theta), nu_(static_cast<int>(D.cell_of.size())),
      map_{table.psi(pr.fluid.cavitation_pressure_pa),
           pr.fluid.density_kg_per_m3(pr.fluid.cavitation_pressure_pa, pr.temperature_k) /
               pr.fluid.viscosity_pa_s(pr.fluid.cavitation_pressure_pa, pr.temperature_k) * 1e5},
      psi_d_(D.bnd.size()), phi_(nu_), R_(nu_), Rn_(nu_), step_(nu_), trial_(nu_),
      pattern_(face_unknowns(D), nu_), schur_(D, pattern_, o) {
  for (std::size_t k = 0; k < D.bnd.size(); ++k) psi_d_[k] = table.psi(D.bnd[k].p_face);
}

JfoResult JfoSolver::solve(bool keep_jacobian) {
  JfoResult res;
  initial_guess();
  for (int it = 0; it < o_.max_newton_iterations; ++it) {
    res.iterations = it + 1;
    // the Jacobian's entries are needed only for a new cavity set (J_FF and
    // the Schur blocks are kept while the set holds)
    const bool new_set = schur_.classify(phi_);
    residual(phi_, R_, new_set);
    // Converged. With a Jacobian wanted, the factorisations are first brought
    // to the solution's cavity set (usually that of the last step).
    const bool done = R_.lpNorm<Eigen::Infinity>() / scale_ <= o_.newton_tolerance;
    if (done && !keep_jacobian) { res.converged = true; break; }
    if (new_set && !schur_.factorize(&res.message)) {
      res.row_updates = schur_.row_updates();
      return res;
    }
    if (done) { res.converged = true; break; }
    newton_step(it);
    extend_reformation_front(it);
    phi_ = trial_;
    update_density();
  }
  res.row_updates = schur_.row_updates();
  finish(res);
  return res;
}

bool JfoSolver::solve_linearised(const Eigen::MatrixXd& B, Eigen::MatrixXd& X, std::string* err) {
  schur_.solve(B, X);
  if (X.allFinite()) return true;
  if (err) *err = "JFO linear responses: the solve with the complementarity Jacobian gave non-finite values";
  return false;
}

// Start from the full-film solution: where it falls below p_cav, a cavity
// (theta from the shortfall, held in [0.5, 1)), elsewhere the full film.
void JfoSolver::initial_guess() {
  const film::Discretization& D = D_;
  const double psi_cav = map_.psi_cav, c_theta = map_.c_theta;
  for (int u = 0; u < nu_; ++u) phi_[u] = std::max(x_[u] - psi_cav, -0.5 * c_theta);
  if (pr_.initial_theta.size() == pr_.cell_patch.size())  // warm start: the previous cavity
    for (int u = 0; u < nu_; ++u) {
      const double tg = pr_.initial_theta[D.cell_of[u]];
      if (tg < 1 - 1e-12) phi_[u] = std::min(phi_[u], (std::max(tg, 0.0) - 1) * c_theta);
      else phi_[u] = std::max(phi_[u], 0.0);
    }
  double scale = 0;  // mass-flow scale: boundary fluxes of the start (the full-film solution or the warm start)
  for (std::size_t k = 0; k < D.bnd.size(); ++k) {
    const BoundaryFace& f = D.bnd[k];
    scale += std::abs(f.a * (x_[D.unknown[f.P]] - psi_d_[k]) + rho_[f.P] * f.couette);
  }
  scale_ = std::max(scale, 1e-300);
}

// The cell mass balances R(ph) and, with `jacobian`, their Jacobian (the
// values of pattern_.J): the Couette flux carries theta from the upstream
// cell.
void JfoSolver::residual(const Eigen::VectorXd& ph, Eigen::VectorXd& R, bool jacobian) {
  const film::Discretization& D = D_;
  const PhiMap map = map_;
  const std::vector<double>& rho = rho_;
  const int nu = nu_;
  SpMat& J = pattern_.J;
  double* const jv = J.valuePtr();
  const std::array<int, 2>* const j_face = pattern_.j_face.data();
  const int* const j_diag = pattern_.j_diag.data();
  R.setZero(nu);
  if (jacobian) std::fill(jv, jv + J.nonZeros(), 0.0);
  for (std::size_t k = 0; k < D.inner.size(); ++k) {
    const InteriorFace& f = D.inner[k];
    const int a = D.unknown[f.P], b = D.unknown[f.N];
    const double rc = 0.5 * (rho[f.P] + rho[f.N]) * f.couette;
    const bool out = f.couette >= 0;  // from P to N: P is upstream
    const double m = f.a * (map.psi(ph[a]) - map.psi(ph[b])) + rc * (out ? map.theta(ph[a]) : map.theta(ph[b]));
    R[a] += m;
    R[b] -= m;
    if (jacobian) {
      const double ja = f.a * PhiMap::dpsi(ph[a]) + (out ? rc * map.dtheta(ph[a]) : 0.0);
      const double jb = -f.a * PhiMap::dpsi(ph[b]) + (out ? 0.0 : rc * map.dtheta(ph[b]));
      jv[j_diag[a]] += ja; jv[j_face[k][0]] += jb;
      jv[j_face[k][1]] -= ja; jv[j_diag[b]] -= jb;
    }
  }
  for (std::size_t k = 0; k < D.bnd.size(); ++k) {
    const BoundaryFace& f = D.bnd[k];
    const int a = D.unknown[f.P];
    const double rc = rho[f.P] * f.couette;
    const bool out = f.couette >= 0;  // inflow from a patch is liquid (theta = 1)
    R[a] += f.a * (map.psi(ph[a]) - psi_d_[k]) + rc * (out ? map.theta(ph[a]) : 1.0);
    if (jacobian) jv[j_diag[a]] += f.a * PhiMap::dpsi(ph[a]) + (out ? rc * map.dtheta(ph[a]) : 0.0);
  }
  for (int u = 0; u < nu; ++u) {
    const double rs = rho[D.cell_of[u]] * D.squeeze[u];
    R[u] += rs * map.theta(ph[u]);
    if (jacobian) jv[j_diag[u]] += rs * map.dtheta(ph[u]);
  }
}

// trial = phi + t step, step = -J^-1 R (kUndamped full steps, then backtracking).
void JfoSolver::newton_step(int it) {
  schur_.solve(-R_, step_);
  const double r0 = R_.norm();
  double t = 1;
  trial_ = phi_ + step_;
  if (it >= kUndamped) {
    for (int ls = 0; ls < 12; ++ls) {
      trial_ = phi_ + t * step_;
      residual(trial_, Rn_, false);
      if (Rn_.norm() <= (1 - 1e-4 * t) * r0) break;
      t *= 0.5;
    }
  }
}

// A reformation front moves one cell per step (information from the full
// film reaches only the cavity cell next to it); when steps keep only turning
// cavity cells full (and none back), extend each such switch upstream along
// the Couette flow by 2, 4, 8, ... cells. An overshoot is undone at once by
// the next step (full-film cells below p_cav all turn cavity together), so
// the front is bracketed in O(log n) steps instead of n.
void JfoSolver::extend_reformation_front(int it) {
  const film::Discretization& D = D_;
  const std::vector<int>& cidx = schur_.cavity().index;
  const int nu = nu_;
  Eigen::VectorXd& trial = trial_;
  int to_film = 0, to_cavity = 0;
  for (int u = 0; u < nu; ++u) {
    const bool was_cav = cidx[u] >= 0, now_cav = trial[u] < 0;
    to_film += was_cav && !now_cav;
    to_cavity += !was_cav && now_cav;
  }
  crawl_ = (to_film > 0 && to_cavity == 0) ? crawl_ + 1 : 0;
  if (!(crawl_ >= 2 && it < kUndamped)) return;
  if (upwind_.empty()) {  // each unknown's upstream neighbour: the face with the largest Couette inflow
    upwind_.assign(nu, -1);
    std::vector<double> best(nu, 0.0);
    for (const InteriorFace& f : D.inner) {
      const int a = D.unknown[f.P], b = D.unknown[f.N];
      if (f.couette > best[b]) { best[b] = f.couette; upwind_[b] = a; }
      if (-f.couette > best[a]) { best[a] = -f.couette; upwind_[a] = b; }
    }
  }
  const std::vector<int>& upwind = upwind_;
  const int extend = 1 << std::min(crawl_ - 1, 12);
  for (int u = 0; u < nu; ++u) {
    if (!(cidx[u] >= 0 && trial[u] >= 0)) continue;
    int v = upwind[u];
    for (int k = 0; k < extend && v >= 0 && trial[v] < 0 && cidx[v] >= 0; ++k, v = upwind[v]) trial[v] = 0.0;
  }
}

// lagged density at the new pressures
void JfoSolver::update_density() {
  const film::Discretization& D = D_;
  for (int u = 0; u < nu_; ++u) {
    const double p = table_.p(map_.psi(phi_[u]));
    rho_[D.cell_of[u]] = pr_.fluid.density_kg_per_m3(std::max(p, 0.0), pr_.cell_temperature_k(D.cell_of[u]));
  }
}

// The solution (x, theta) from phi, and why it is not one if it is not.
void JfoSolver::finish(JfoResult& res) {
  const film::Discretization& D = D_;
  for (int u = 0; u < nu_; ++u) {
    x_[u] = map_.psi(phi_[u]);
    theta_[D.cell_of[u]] = map_.theta(phi_[u]);
  }
  if (!res.converged) {
    char m[200];
    std::snprintf(m, sizeof m, "JFO Newton not converged after %d iterations (mass residual %.3g of the flow)",
                  res.iterations, R_.lpNorm<Eigen::Infinity>() / scale_);
    res.message = m;
  }
  double tmin = 1;
  for (int c : D.cell_of) tmin = std::min(tmin, theta_[c]);
  if (res.converged && tmin < -1e-8) {
    res.converged = false;
    res.message = "JFO: negative film fraction " + std::to_string(tmin) + " (starved film?)";
  }
}

}  // namespace egm::cavitation
