#include "egmopt/pareto.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace egmopt {

bool dominates(const std::vector<double>& a, const std::vector<double>& b) {
  bool strictly = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] > b[i]) return false;
    if (a[i] < b[i]) strictly = true;
  }
  return strictly;
}

namespace {

// Hypervolume of points (all strictly below ref) by slicing along the last
// objective (HSO, While et al. 2006): exact, fine for the small fronts here.
double hso(std::vector<std::vector<double>> pts, const std::vector<double>& ref, std::size_t m) {
  if (pts.empty()) return 0.0;
  if (m == 1) {
    double best = ref[0];
    for (const auto& p : pts) best = std::min(best, p[0]);
    return ref[0] - best;
  }
  if (m == 2) {
    std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) { return a[0] < b[0] || (a[0] == b[0] && a[1] < b[1]); });
    double v = 0, y = ref[1];
    for (const auto& p : pts) {
      if (p[1] < y) {
        v += (ref[0] - p[0]) * (y - p[1]);
        y = p[1];
      }
    }
    return v;
  }
  std::sort(pts.begin(), pts.end(), [m](const auto& a, const auto& b) { return a[m - 1] < b[m - 1]; });
  double v = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double lo = pts[i][m - 1];
    const double hi = i + 1 < pts.size() ? pts[i + 1][m - 1] : ref[m - 1];
    if (hi <= lo) continue;
    std::vector<std::vector<double>> slice(pts.begin(), pts.begin() + static_cast<std::ptrdiff_t>(i) + 1);
    v += (hi - lo) * hso(std::move(slice), ref, m - 1);
  }
  return v;
}

}  // namespace

double hypervolume(std::vector<std::vector<double>> points, const std::vector<double>& ref) {
  const std::size_t m = ref.size();
  if (m == 0) throw std::invalid_argument("hypervolume: empty reference point");
  std::vector<std::vector<double>> inside;
  for (auto& p : points) {
    if (p.size() != m)
      throw std::invalid_argument("hypervolume: point has " + std::to_string(p.size()) + " objectives, reference has " +
                                  std::to_string(m));
    bool below = true;
    for (std::size_t i = 0; i < m; ++i) below = below && std::isfinite(p[i]) && p[i] < ref[i];
    if (below) inside.push_back(std::move(p));
  }
  // Drop dominated points so the slicing stays small.
  std::vector<std::vector<double>> nd;
  for (std::size_t i = 0; i < inside.size(); ++i) {
    bool dom = false;
    for (std::size_t j = 0; j < inside.size() && !dom; ++j)
      dom = j != i && (dominates(inside[j], inside[i]) || (j < i && inside[j] == inside[i]));
    if (!dom) nd.push_back(inside[i]);
  }
  return hso(std::move(nd), ref, m);
}

bool ParetoArchive::insert(const std::vector<double>& u, const Fitness& f) {
  const std::size_t order = seen_++;
  if (!f.feasible()) return false;
  if (!insert_non_dominated(front_, ArchivePoint{u, f, order},
                            [](const ArchivePoint& p) -> const std::vector<double>& { return p.fitness.objectives; }))
    return false;
  std::sort(front_.begin(), front_.end(), [](const ArchivePoint& a, const ArchivePoint& b) {
    return a.fitness.objectives < b.fitness.objectives;
  });
  return true;
}

double ParetoArchive::hypervolume(const std::vector<double>& ref) const {
  std::vector<std::vector<double>> pts;
  for (const auto& p : front_) pts.push_back(p.fitness.objectives);
  return egmopt::hypervolume(std::move(pts), ref);
}

}  // namespace egmopt
