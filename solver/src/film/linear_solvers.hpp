#pragma once
// The linear solvers of the Poiseuille system (docs/model.md §4): CHOLMOD
// (the default), UMFPACK and conjugate gradients behind one interface.
#include <Eigen/Sparse>
#include <cstdint>
#include <memory>
#include <string>

#include "egm/film.hpp"

namespace egm::film {

using SpMat = Eigen::SparseMatrix<double>;

class LinearSolver {
 public:
  virtual ~LinearSolver() = default;
  virtual bool factor(const SpMat& A, std::string* err) = 0;
  virtual bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& x, int* iters, std::string* err) = 0;
};

// A new solver of the options' kind (CHOLMOD, UMFPACK, CG with its tolerance).
std::unique_ptr<LinearSolver> make_solver(const FilmOptions& o);

// The march solves the same few patterns (one per step of the period and
// gear) thousands of times: CHOLMOD solvers are cached per thread by a hash of
// the matrix pattern, so the ordering and symbolic analysis are done once.
std::shared_ptr<LinearSolver> cached_cholmod(std::uint64_t pattern_key);

}  // namespace egm::film
