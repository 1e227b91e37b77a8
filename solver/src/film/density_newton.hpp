#pragma once
// The density iteration's Newton fallback (docs/model.md §4): where the
// Picard iteration on the density stalls (the Couette flux's density changes
// dominating the pressure flow, compressible films of a few hundred nm),
// Newton on the coupled system, d rho/d Psi = kappa mu, with UMFPACK.
#include <Eigen/Dense>
#include <vector>

#include "egm/film.hpp"
#include "film/discretization.hpp"
#include "film/kirchhoff_table.hpp"

namespace egm::film {

// From x (the Kirchhoff variable per unknown) and rho (per cell, at x),
// Newton steps with backtracking on ||R||_2 until the cell mass imbalance is
// below the Newton tolerance of the boundary flow; each step adds one to
// *iterations. True if converged; x holds the last iterate.
bool density_newton(const FilmProblem& pr, const Discretization& D, const PsiTable& table, const FilmOptions& o,
                    const std::vector<double>& rho, Eigen::VectorXd& x, int* iterations);

}  // namespace egm::film
