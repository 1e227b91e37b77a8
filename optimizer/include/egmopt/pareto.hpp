#pragma once
// The non-dominated set of feasible evaluated points, and its hypervolume.
#include <cstddef>
#include <vector>

#include "egmopt/problem.hpp"

namespace egmopt {

// a dominates b (minimisation): a <= b in every objective and < in one.
bool dominates(const std::vector<double>& a, const std::vector<double>& b);

// Hypervolume dominated by points (each of size m) and bounded by ref
// (points not strictly better than ref in every objective contribute nothing).
// Exact: sweep for m = 2, recursive slicing (HSO) for m > 2.
double hypervolume(std::vector<std::vector<double>> points, const std::vector<double>& ref);

struct ArchivePoint {
  std::vector<double> u;          // normalised design vector
  Fitness fitness;
  std::size_t order = 0;          // evaluation order (first seen)
};

class ParetoArchive {
 public:
  // Offers a point; keeps it if feasible and not dominated by (or equal in
  // objectives to) a member, and drops the members it dominates.
  // Returns true if the point entered the front.
  bool insert(const std::vector<double>& u, const Fitness& f);
  const std::vector<ArchivePoint>& front() const { return front_; }
  std::size_t size() const { return front_.size(); }
  double hypervolume(const std::vector<double>& ref) const;

 private:
  std::vector<ArchivePoint> front_;
  std::size_t seen_ = 0;
};

}  // namespace egmopt
