#pragma once
// The Poiseuille matrix of the Kirchhoff-transformed Reynolds equation
// (docs/model.md §4): the conductances of the faces between the unknowns and
// to the Dirichlet patches. It depends on h only, so that one factorisation
// serves the density iteration and the linear responses.
#include <Eigen/Sparse>
#include <memory>
#include <string>

#include "egm/film.hpp"
#include "film/discretization.hpp"
#include "film/linear_solvers.hpp"

namespace egm::film {

// Assembled and factorised when first needed: a warm-started JFO solve with
// its exact responses never uses it (a sixth of its time, and the cached
// factor's memory).
class PoiseuilleMatrix {
 public:
  PoiseuilleMatrix(const Discretization& D, const FilmOptions& o) : D_(D), o_(o) {}
  // Assemble and factorise, once (the times go to sum); false with *err on failure.
  bool factor(FilmSummary& sum, std::string* err);
  // x = A^-1 b, after factor(); CG iterations are added to *iters.
  bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& x, int* iters, std::string* err) {
    return solver_->solve(b, x, iters, err);
  }

 private:
  const Discretization& D_;
  const FilmOptions& o_;
  SpMat A_;  // (declared first, so that it outlives the solver: UMFPACK and CG keep a reference to it)
  std::shared_ptr<LinearSolver> solver_;
  bool factored_ = false;
};

}  // namespace egm::film
