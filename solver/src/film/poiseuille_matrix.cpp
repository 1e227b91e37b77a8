// The Poiseuille matrix of the film (docs/model.md §4): see poiseuille_matrix.hpp.
#include "film/poiseuille_matrix.hpp"

#include <algorithm>
#include <vector>

#include "film/stopwatch.hpp"

namespace egm::film {

bool PoiseuilleMatrix::factor(FilmSummary& sum, std::string* err) {
  if (factored_) return true;
  const Discretization& D = D_;
  const int nu = static_cast<int>(D.cell_of.size());
  const auto tf = Clock::now();
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(nu + 2 * D.inner.size());
  std::vector<double> diag(nu, 0.0);
  for (const InteriorFace& f : D.inner) {
    const int a = D.unknown[f.P], b = D.unknown[f.N];
    diag[a] += f.a;
    diag[b] += f.a;
    // lower triangle only for CHOLMOD; full for the others
    if (o_.linear_solver == LinearSolverKind::Cholmod) trip.emplace_back(std::max(a, b), std::min(a, b), -f.a);
    else { trip.emplace_back(a, b, -f.a); trip.emplace_back(b, a, -f.a); }
  }
  for (const BoundaryFace& f : D.bnd) diag[D.unknown[f.P]] += f.a;
  for (int u = 0; u < nu; ++u) trip.emplace_back(u, u, diag[u]);
  A_.resize(nu, nu);
  A_.setFromTriplets(trip.begin(), trip.end());
  sum.assembly_time_s = seconds_since(tf);
  if (o_.linear_solver == LinearSolverKind::Cholmod) solver_ = cached_cholmod(pattern_key(D));
  else solver_ = make_solver(o_);
  const auto tfac = Clock::now();
  if (!solver_->factor(A_, err)) return false;
  factored_ = true;
  sum.factorization_time_s = seconds_since(tfac);
  return true;
}

}  // namespace egm::film
