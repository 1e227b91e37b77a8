#pragma once
// The mass-conserving cavitation model of the film solver (docs/model.md §5).
#include <Eigen/Dense>
#include <algorithm>
#include <string>
#include <vector>

#include "cavitation/jfo_pattern.hpp"
#include "cavitation/jfo_schur.hpp"
#include "egm/film.hpp"
#include "film/discretization.hpp"
#include "film/kirchhoff_table.hpp"

namespace egm::cavitation {

struct JfoResult { bool converged = false; int iterations = 0, row_updates = 0; std::string message; };

// JFO / Elrod-Adams complementarity by a semismooth Newton method on one
// unknown phi per film cell (after Giacopini et al. 2010 / Woloszynski et al.
// 2015): Psi = Psi_cav + max(phi, 0), theta = 1 + min(phi, 0) / c_theta. The
// residual is the cell mass balance with the Couette flux carrying theta from
// the upstream cell (Ausas et al. 2007); it is piecewise linear in phi, so
// Newton converges in one step once the cavity boundary is found. Density is
// lagged (updated after each step).
class JfoSolver {
 public:
  // x: the Kirchhoff variable per unknown of the start (the full-film
  // solution, or a warm start), rho per cell at it; theta per cell. On a
  // converged solve they hold the solution (x, theta) and its density.
  JfoSolver(const FilmProblem& pr, const film::Discretization& D, const film::PsiTable& table, const FilmOptions& o,
            std::vector<double>& rho, Eigen::VectorXd& x, std::vector<double>& theta);

  // keep_jacobian: on convergence the factorisations are brought to the
  // solution's cavity set, for solve_linearised. Not converged: the result's
  // message says why.
  JfoResult solve(bool keep_jacobian);

  // After a converged solve(true): X = J^-1 B (the columns of B solved
  // together) with the final Newton system's Jacobian (the cavity set of the
  // solution, the final density): the linearisation of the complementarity
  // problem at fixed cavity set, for the linear responses. False (err says
  // why) if the result is not finite.
  bool solve_linearised(const Eigen::MatrixXd& B, Eigen::MatrixXd& X, std::string* err);

 private:
  // The unknown phi's pressure part (Psi above Psi_cav) and fluid fraction, and their slopes.
  struct PhiMap {
    double psi_cav, c_theta;
    double psi(double phi) const { return psi_cav + std::max(phi, 0.0); }
    double theta(double phi) const { return 1.0 + std::min(phi, 0.0) / c_theta; }
    static double dpsi(double phi) { return phi >= 0 ? 1.0 : 0.0; }
    double dtheta(double phi) const { return phi >= 0 ? 0.0 : 1.0 / c_theta; }
  };
  // Full steps (a primal-dual active-set iteration, which converges in a few
  // steps for such piecewise-linear complementarity systems); after
  // kUndamped iterations without convergence, backtracking on ||R||_2 as a
  // safeguard against cycling.
  static constexpr int kUndamped = 12;

  void initial_guess();
  void residual(const Eigen::VectorXd& ph, Eigen::VectorXd& R, bool jacobian);
  void newton_step(int it);
  void extend_reformation_front(int it);
  void update_density();
  void finish(JfoResult& res);

  const FilmProblem& pr_;
  const film::Discretization& D_;
  const film::PsiTable& table_;
  const FilmOptions& o_;
  std::vector<double>& rho_;
  Eigen::VectorXd& x_;
  std::vector<double>& theta_;
  const int nu_;
  const PhiMap map_;
  std::vector<double> psi_d_;  // Psi of each boundary face's pressure
  double scale_ = 0;           // mass-flow scale of the residual
  Eigen::VectorXd phi_, R_, Rn_, step_, trial_;
  JfoPattern pattern_;  // J and the full-film block L, assembled in place on their pattern
  JfoSchur schur_;
  int crawl_ = 0;             // consecutive steps that only turned cavity cells full
  std::vector<int> upwind_;   // each unknown's upstream neighbour, built when first needed
};

}  // namespace egm::cavitation
