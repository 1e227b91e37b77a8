#pragma once
// The mass-conserving cavitation model of the film solver (docs/model.md §5).
#include <Eigen/Dense>
#include <functional>
#include <string>
#include <vector>

#include "egm/film.hpp"
#include "film/discretization.hpp"
#include "film/kirchhoff_table.hpp"

namespace egm::cavitation {

using film::Discretization;
using film::PsiTable;

// JFO / Elrod-Adams complementarity by a semismooth Newton method on one
// unknown phi per film cell (after Giacopini et al. 2010 / Woloszynski et al.
// 2015): Psi = Psi_cav + max(phi, 0), theta = 1 + min(phi, 0) / c_theta. The
// residual is the cell mass balance with the Couette flux carrying theta from
// the upstream cell (Ausas et al. 2007); it is piecewise linear in phi, so
// Newton converges in one step once the cavity boundary is found. Density is
// lagged (updated after each step). Returns false with a message if not converged.
struct JfoResult { bool converged = false; int iterations = 0, row_updates = 0; std::string message; };

// B -> X with X = J^-1 B (the columns of B solved together) for a kept
// Jacobian J; false on failure (err says why)
using LinearSolve = std::function<bool(const Eigen::MatrixXd& B, Eigen::MatrixXd& X, std::string* err)>;

// with_jacobian (may be null): called once on convergence, after x and theta
// hold the solution, with the solve of the final Newton system's Jacobian
// (the cavity set of the solution, the final density): the linearisation of
// the complementarity problem at fixed cavity set, for the linear responses.
JfoResult solve_jfo(const FilmProblem& pr, const Discretization& D, const PsiTable& table, const FilmOptions& o,
                    std::vector<double>& rho, Eigen::VectorXd& x, std::vector<double>& theta,
                    const std::function<void(const LinearSolve&)>* with_jacobian);

}  // namespace egm::cavitation
