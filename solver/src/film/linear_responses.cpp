// The linear responses of the film to squeeze and gap modes (docs/model.md
// §4, §11): see linear_responses.hpp.
#include "film/linear_responses.hpp"

#include <utility>

namespace egm::film {
namespace {

// squeeze modes: the squeeze term's change
void squeeze_rhs(const Discretization& D, const FilmState& s, const std::vector<double>& mode, Eigen::Index k,
                 Eigen::MatrixXd& B) {
  const int nu = static_cast<int>(D.cell_of.size());
  for (int u = 0; u < nu; ++u) {
    const int c = D.cell_of[u];
    B(u, k) = -s.rho[c] * D.coef[c].phic * mode[c] * D.area[u] * s.theta[c];
  }
}

// gap modes: d(residual)/dh . mode, from the face and cell coefficient
// derivatives (r; A dPsi = -that)
void gap_residual_change(const FilmProblem& pr, const Discretization& D, const PsiTable& table, const FilmState& s,
                         const std::vector<double>& mode, Eigen::VectorXd& r) {
  const int nu = static_cast<int>(D.cell_of.size());
  const Eigen::VectorXd& x = s.x;
  const std::vector<double>& rho = s.rho;
  const std::vector<double>& theta = s.theta;
  r.setZero();
  for (const InteriorFace& f : D.inner) {
    const CellCoef &P = D.coef[f.P], &N = D.coef[f.N];
    const double wP = f.dP / P.k, wN = f.dN / N.k, W = wP + wN;
    const double dkP = P.dk * mode[f.P], dkN = N.dk * mode[f.N];
    const double da = f.a * f.a / f.L * (f.dP / (P.k * P.k) * dkP + f.dN / (N.k * N.k) * dkN);
    const double htf = (wP * P.ht + wN * N.ht) / W;
    const double dwP = -f.dP / (P.k * P.k) * dkP, dwN = -f.dN / (N.k * N.k) * dkN;
    const double dht = (wP * P.dht * mode[f.P] + wN * N.dht * mode[f.N] + dwP * (P.ht - htf) + dwN * (N.ht - htf)) / W;
    const int a = D.unknown[f.P], bn = D.unknown[f.N];
    const double th = f.couette >= 0 ? theta[f.P] : theta[f.N];
    const double m = da * (x[a] - x[bn]) + 0.5 * (rho[f.P] + rho[f.N]) * 0.5 * f.un * f.L * dht * th;
    r[a] += m;
    r[bn] -= m;
  }
  for (const BoundaryFace& f : D.bnd) {
    const CellCoef& P = D.coef[f.P];
    const int a = D.unknown[f.P];
    const double da = f.L * P.dk * mode[f.P] / f.dP;
    const double th = f.couette >= 0 ? theta[f.P] : 1.0;
    r[a] += da * (x[a] - table.psi(f.p_face)) + rho[f.P] * 0.5 * f.un * f.L * P.dht * mode[f.P] * th;
  }
  for (int u = 0; u < nu; ++u) {
    const int c = D.cell_of[u];
    const double dh = pr.dhdt_m_per_s.empty() ? 0.0 : pr.dhdt_m_per_s[c];
    r[u] += rho[c] * D.coef[c].dphic * mode[c] * dh * D.area[u] * theta[c];
  }
}

}  // namespace

const char* mode_size_error(const ResponseModes& modes, int cells) {
  const std::size_t n_sq = modes.n_squeeze(), n_gap = modes.n_gap();
  for (std::size_t k = 0; k < n_sq + n_gap; ++k)
    if ((k < n_sq ? (*modes.squeeze)[k] : (*modes.gap)[k - n_sq]).size() != static_cast<std::size_t>(cells))
      return k < n_sq ? "squeeze mode has the wrong size" : "gap mode has the wrong size";
  return nullptr;
}

void response_rhs(const FilmProblem& pr, const Discretization& D, const PsiTable& table, const FilmState& s,
                  const ResponseModes& modes, Eigen::MatrixXd& B) {
  const int nu = static_cast<int>(D.cell_of.size());
  const std::size_t n_sq = modes.n_squeeze(), n_gap = modes.n_gap();
  B.resize(nu, static_cast<Eigen::Index>(n_sq + n_gap));
  for (std::size_t k = 0; k < n_sq; ++k) squeeze_rhs(D, s, (*modes.squeeze)[k], static_cast<Eigen::Index>(k), B);
  Eigen::VectorXd r(nu);
  for (std::size_t k = 0; k < n_gap; ++k) {
    gap_residual_change(pr, D, table, s, (*modes.gap)[k], r);
    B.col(static_cast<Eigen::Index>(n_sq + k)) = -r;
  }
}

void response_pressures(const Discretization& D, const PsiTable& table, const FilmState& s,
                        const ResponseModes& modes, const Eigen::MatrixXd& X, int cells, FilmSolution& S) {
  const int nu = static_cast<int>(D.cell_of.size());
  const std::size_t n_sq = modes.n_squeeze(), n_gap = modes.n_gap();
  std::vector<double> mu_over_rho(nu);  // dp/dPsi per unknown
  for (int u = 0; u < nu; ++u) mu_over_rho[u] = 1.0 / table.slope_at(table.p(s.x[u]));
  for (std::size_t k = 0; k < n_sq + n_gap; ++k) {
    std::vector<double> dp(cells, 0.0);
    for (int u = 0; u < nu; ++u) {
      const int c = D.cell_of[u];
      if (s.theta[c] < 1 - 1e-12) continue;  // cavity: p held at p_cav
      dp[c] = X(u, static_cast<Eigen::Index>(k)) * mu_over_rho[u];
    }
    (k < n_sq ? S.squeeze_response_pa : S.gap_response_pa).push_back(std::move(dp));
  }
}

}  // namespace egm::film
