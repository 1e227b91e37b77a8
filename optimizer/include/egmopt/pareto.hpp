#pragma once
// The non-dominated set of feasible evaluated points, and its hypervolume.
#include <cstddef>
#include <vector>

#include "egmopt/problem.hpp"

namespace egmopt {

// a dominates b (minimisation): a <= b in every objective and < in one.
bool dominates(const std::vector<double>& a, const std::vector<double>& b);

// Offers `item` (feasible) to a non-dominated set: refused if a member
// dominates it or has the same objectives; otherwise the members it dominates
// are dropped and it is appended. objectives(x) gives an element's objective
// vector. Returns true if it entered. Shared by ParetoArchive and DMS's list.
template <class T, class Objectives>
bool insert_non_dominated(std::vector<T>& set, T item, Objectives objectives) {
  const std::vector<double>& f = objectives(item);
  for (const T& e : set)
    if (dominates(objectives(e), f) || objectives(e) == f) return false;
  std::erase_if(set, [&](const T& e) { return dominates(f, objectives(e)); });
  set.push_back(std::move(item));
  return true;
}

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
