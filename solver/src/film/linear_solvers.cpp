// The linear-solver wrappers of the film solver: see linear_solvers.hpp.
#include "film/linear_solvers.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/IterativeLinearSolvers>
#include <Eigen/UmfPackSupport>

#include "film/per_thread_cache.hpp"

namespace egm::film {
namespace {

class CholmodSolver final : public LinearSolver {
 public:
  // With `analysed`, the pattern of A is the one analysed before: only the
  // numeric factorisation is redone (the fill-reducing ordering is reused).
  bool factor(const SpMat& A, std::string* err) override {
    if (analysed_) s_.factorize(A);
    else { s_.compute(A); analysed_ = true; }
    if (s_.info() != Eigen::Success) { *err = "CHOLMOD factorization failed (matrix not positive definite?)"; return false; }
    return true;
  }
  bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& x, int*, std::string* err) override {
    x = s_.solve(b);
    if (s_.info() != Eigen::Success) { *err = "CHOLMOD solve failed"; return false; }
    return true;
  }
 private:
  Eigen::CholmodDecomposition<SpMat, Eigen::Lower> s_;
  bool analysed_ = false;
};

class UmfpackSolver final : public LinearSolver {
 public:
  bool factor(const SpMat& A, std::string* err) override {
    s_.compute(A);
    if (s_.info() != Eigen::Success) { *err = "UMFPACK factorization failed (singular matrix?)"; return false; }
    return true;
  }
  bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& x, int*, std::string* err) override {
    x = s_.solve(b);
    if (s_.info() != Eigen::Success) { *err = "UMFPACK solve failed"; return false; }
    return true;
  }
 private:
  Eigen::UmfPackLU<SpMat> s_;
};

class CgSolver final : public LinearSolver {
 public:
  CgSolver(double tol, int maxit) { s_.setTolerance(tol); s_.setMaxIterations(maxit); }
  bool factor(const SpMat& A, std::string* err) override {
    s_.compute(A);
    if (s_.info() != Eigen::Success) { *err = "incomplete Cholesky preconditioner failed"; return false; }
    return true;
  }
  bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& x, int* iters, std::string* err) override {
    if (x.size() == b.size()) x = s_.solveWithGuess(b, x).eval();
    else x = s_.solve(b);
    *iters += static_cast<int>(s_.iterations());
    if (s_.info() != Eigen::Success) {
      *err = "conjugate gradients did not converge in " + std::to_string(s_.iterations()) +
             " iterations (error " + std::to_string(s_.error()) + ")";
      return false;
    }
    return true;
  }
 private:
  Eigen::ConjugateGradient<SpMat, Eigen::Lower | Eigen::Upper, Eigen::IncompleteCholesky<double>> s_;
};

}  // namespace

std::unique_ptr<LinearSolver> make_solver(const FilmOptions& o) {
  switch (o.linear_solver) {
    case LinearSolverKind::Cholmod: return std::make_unique<CholmodSolver>();
    case LinearSolverKind::Umfpack: return std::make_unique<UmfpackSolver>();
    case LinearSolverKind::ConjugateGradient: return std::make_unique<CgSolver>(o.cg_relative_tolerance, o.cg_max_iterations);
  }
  return nullptr;
}

std::shared_ptr<LinearSolver> cached_cholmod(std::uint64_t pattern_key) {
  return per_thread_cached<LinearSolver, CholmodSolver>(pattern_key);
}

}  // namespace egm::film
