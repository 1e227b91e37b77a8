// The density iteration's Newton fallback (docs/model.md §4): see density_newton.hpp.
#include "film/density_newton.hpp"

#include <Eigen/Sparse>
#include <Eigen/UmfPackSupport>
#include <algorithm>
#include <cmath>

#include "film/linear_solvers.hpp"

namespace egm::film {
namespace {

class DensityNewton {
 public:
  DensityNewton(const FilmProblem& pr, const Discretization& D, const PsiTable& table, const std::vector<double>& rho)
      : pr_(pr), D_(D), table_(table), nu_(static_cast<int>(D.cell_of.size())), psi_d_(D.bnd.size()),
        rh_(pr.grid->cells()), drh_(pr.grid->cells()) {
    for (std::size_t k = 0; k < D.bnd.size(); ++k) psi_d_[k] = table.psi(D.bnd[k].p_face);
    for (int c = 0; c < pr.grid->cells(); ++c) rh_[c] = rho[c];
  }

  bool run(const FilmOptions& o, Eigen::VectorXd& x, int* iterations) {
    const Discretization& D = D_;
    double flow = 0;
    for (std::size_t k = 0; k < D.bnd.size(); ++k) flow += std::abs(D.bnd[k].a * (x[D.unknown[D.bnd[k].P]] - psi_d_[k]));
    flow = std::max(flow, 1e-300);
    Eigen::UmfPackLU<SpMat> lu;
    Eigen::VectorXd R(nu_), Rt(nu_), xt(nu_);
    for (int it = 0; it < o.max_newton_iterations; ++it) {
      state(x, rh_, drh_);
      residual(x, rh_, R);
      if (R.lpNorm<Eigen::Infinity>() <= o.newton_tolerance * flow) return true;
      SpMat J(nu_, nu_);
      jacobian(J);
      lu.compute(J);
      if (lu.info() != Eigen::Success) break;
      const Eigen::VectorXd mr = -R;
      const Eigen::VectorXd dx = lu.solve(mr);
      double t = 1;
      const double r0 = R.norm();
      for (int ls = 0; ls < 10; ++ls, t *= 0.5) {
        xt = x + t * dx;
        std::vector<double> rt(rh_), dt2(drh_);
        state(xt, rt, dt2);
        residual(xt, rt, Rt);
        if (Rt.norm() < r0) break;
      }
      x = xt;
      ++*iterations;
    }
    return false;
  }

 private:
  // Density and its slope in Psi per film cell at v.
  void state(const Eigen::VectorXd& v, std::vector<double>& rh, std::vector<double>& drh) const {
    const Discretization& D = D_;
    for (int u = 0; u < nu_; ++u) {
      const int c = D.cell_of[u];
      const double p = std::max(table_.p(v[u]), 0.0);
      const double Tc = pr_.cell_temperature_k(c);
      rh[c] = pr_.fluid.density_kg_per_m3(p, Tc);
      drh[c] = pr_.fluid.compressibility_per_pa(p, Tc) * rh[c] / table_.slope_at(p);
    }
  }

  // The cell mass imbalances at v with the density r.
  void residual(const Eigen::VectorXd& v, const std::vector<double>& r, Eigen::VectorXd& R) const {
    const Discretization& D = D_;
    R.setZero(nu_);
    for (const InteriorFace& f : D.inner) {
      const int a = D.unknown[f.P], b2 = D.unknown[f.N];
      const double m = f.a * (v[a] - v[b2]) + 0.5 * (r[f.P] + r[f.N]) * f.couette;
      R[a] += m;
      R[b2] -= m;
    }
    for (std::size_t k = 0; k < D.bnd.size(); ++k) {
      const BoundaryFace& f = D.bnd[k];
      R[D.unknown[f.P]] += f.a * (v[D.unknown[f.P]] - psi_d_[k]) + r[f.P] * f.couette;
    }
    for (int u = 0; u < nu_; ++u) R[u] += r[D.cell_of[u]] * D.squeeze[u];
  }

  // The residual's Jacobian at the last state().
  void jacobian(SpMat& J) {
    const Discretization& D = D_;
    const std::vector<double>& drh = drh_;
    std::vector<Eigen::Triplet<double>>& jt = jt_;
    jt.clear();
    for (const InteriorFace& f : D.inner) {
      const int a = D.unknown[f.P], b2 = D.unknown[f.N];
      const double ja = f.a + 0.5 * f.couette * drh[f.P], jb = -f.a + 0.5 * f.couette * drh[f.N];
      jt.emplace_back(a, a, ja); jt.emplace_back(a, b2, jb);
      jt.emplace_back(b2, a, -ja); jt.emplace_back(b2, b2, -jb);
    }
    for (const BoundaryFace& f : D.bnd) {
      const int a = D.unknown[f.P];
      jt.emplace_back(a, a, f.a + f.couette * drh[f.P]);
    }
    for (int u = 0; u < nu_; ++u) jt.emplace_back(u, u, D.squeeze[u] * drh[D.cell_of[u]]);
    J.setFromTriplets(jt.begin(), jt.end());
  }

  const FilmProblem& pr_;
  const Discretization& D_;
  const PsiTable& table_;
  const int nu_;
  std::vector<double> psi_d_;     // Psi of each boundary face's pressure
  std::vector<double> rh_, drh_;  // density and d rho / d Psi per cell
  std::vector<Eigen::Triplet<double>> jt_;
};

}  // namespace

bool density_newton(const FilmProblem& pr, const Discretization& D, const PsiTable& table, const FilmOptions& o,
                    const std::vector<double>& rho, Eigen::VectorXd& x, int* iterations) {
  return DensityNewton(pr, D, table, rho).run(o, x, iterations);
}

}  // namespace egm::film
