// Direct MultiSearch (Custodio, Madeira, Vaz & Vicente, SIAM J. Optim. 21(3),
// 2011): a list of non-dominated points, each with its own step size alpha;
// an iteration polls a few of them along the coordinate directions +-e_i
// (a positive spanning set) at distance alpha; a poll that adds a point to the
// list is a success (alpha kept), otherwise the centre's alpha is halved.
// Constraints by the extreme barrier (infeasible or failed points never enter
// the list). All in normalised coordinates [0, 1]^n; trial points outside are
// projected onto the box.
//
// Choices beyond the paper, each for a reason:
// - the poll centres are the list points with the largest crowding distance
//   in objective space (ties: larger alpha, then older) so that gaps in the
//   front are filled first (as in the paper's "spread" variants);
// - `poll_centres` centres per iteration, polled completely in one batch, so
//   the 2n x centres x conditions evaluations keep every core busy;
// - the list starts from the nominal design plus a seeded Latin hypercube;
// - with no feasible point yet, the least-violating point is polled and
//   replaced by any point of smaller violation (a simple barrier start).
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "egmopt/algorithm.hpp"

namespace egmopt {

namespace {

struct Entry {
  std::vector<double> u;
  Fitness f;
  double alpha = 0;
  std::size_t order = 0;
};

class Dms : public Algorithm {
 public:
  explicit Dms(const AlgorithmSettings& s) : s_(s.dms), seed_(s.seed) {
    std::string error;
    if (!s_.IsValid(&error)) throw std::invalid_argument("dms: " + error);
  }
  std::string name() const override { return "dms"; }
  void run(Session& s) override;

 private:
  DmsSettings s_;
  std::uint64_t seed_;
  std::vector<Entry> list_;
  std::size_t order_ = 0;
  bool feasible_mode_ = false;

  // Inserts a feasible point into the non-dominated list; true if it entered.
  bool offer(const std::vector<double>& u, const Fitness& f, double alpha) {
    if (!f.feasible()) return false;
    const bool entered = insert_non_dominated(list_, Entry{u, f, alpha, order_},
                                              [](const Entry& e) -> const std::vector<double>& { return e.f.objectives; });
    if (entered) ++order_;
    return entered;
  }
  std::vector<std::size_t> choose_centres() const;
};

// Crowding distance (Deb et al. 2002) of each list entry, objectives scaled by
// their range over the list; extremes get +inf.
std::vector<double> crowding(const std::vector<Entry>& L) {
  const std::size_t n = L.size();
  std::vector<double> d(n, 0.0);
  if (n == 0) return d;
  const std::size_t m = L[0].f.objectives.size();
  std::vector<std::size_t> idx(n);
  for (std::size_t k = 0; k < m; ++k) {
    for (std::size_t i = 0; i < n; ++i) idx[i] = i;
    std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
      return L[a].f.objectives[k] < L[b].f.objectives[k] || (L[a].f.objectives[k] == L[b].f.objectives[k] && a < b);
    });
    const double range = L[idx.back()].f.objectives[k] - L[idx.front()].f.objectives[k];
    d[idx.front()] = d[idx.back()] = std::numeric_limits<double>::infinity();
    if (range <= 0) continue;
    for (std::size_t j = 1; j + 1 < n; ++j)
      d[idx[j]] += (L[idx[j + 1]].f.objectives[k] - L[idx[j - 1]].f.objectives[k]) / range;
  }
  return d;
}

std::vector<std::size_t> Dms::choose_centres() const {
  std::vector<std::size_t> cand;
  for (std::size_t i = 0; i < list_.size(); ++i)
    if (list_[i].alpha >= s_.min_step) cand.push_back(i);
  const std::vector<double> cd = feasible_mode_ ? crowding(list_) : std::vector<double>(list_.size(), 0.0);
  std::sort(cand.begin(), cand.end(), [&](std::size_t a, std::size_t b) {
    if (cd[a] != cd[b]) return cd[a] > cd[b];
    if (list_[a].alpha != list_[b].alpha) return list_[a].alpha > list_[b].alpha;
    return list_[a].order < list_[b].order;
  });
  if (cand.size() > static_cast<std::size_t>(s_.poll_centres)) cand.resize(static_cast<std::size_t>(s_.poll_centres));
  return cand;
}

void Dms::run(Session& s) {
  Problem& p = s.problem();
  const std::size_t n = p.dimension();
  list_.clear();
  order_ = 0;
  feasible_mode_ = false;
  // Start: nominal + Latin hypercube (seeded; portable uniform from the raw bits).
  std::mt19937_64 rng(seed_);
  auto uniform = [&] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  const std::size_t k = s_.initial_points > 0 ? static_cast<std::size_t>(s_.initial_points) : 2 * n;
  std::vector<std::vector<double>> start{p.start()};
  std::vector<std::vector<std::size_t>> perm(n);
  for (std::size_t j = 0; j < n; ++j) {
    perm[j].resize(k);
    for (std::size_t i = 0; i < k; ++i) perm[j][i] = i;
    for (std::size_t i = k; i > 1; --i) std::swap(perm[j][i - 1], perm[j][static_cast<std::size_t>(uniform() * static_cast<double>(i)) % i]);
  }
  for (std::size_t i = 0; i < k; ++i) {
    std::vector<double> u(n);
    for (std::size_t j = 0; j < n; ++j) u[j] = (static_cast<double>(perm[j][i]) + uniform()) / static_cast<double>(k);
    start.push_back(u);
  }
  const std::vector<Fitness> f0 = s.evaluate(start);
  for (std::size_t i = 0; i < start.size(); ++i)
    if (offer(start[i], f0[i], s_.initial_step)) feasible_mode_ = true;
  if (!feasible_mode_) {  // barrier start from the least violation
    std::size_t best = 0;
    for (std::size_t i = 1; i < start.size(); ++i)
      if (f0[i].violation() < f0[best].violation()) best = i;
    list_.push_back({start[best], f0[best], s_.initial_step, order_++});
  }
  s.end_iteration();

  while (!s.exhausted()) {
    const std::vector<std::size_t> centres = choose_centres();
    if (centres.empty()) break;  // every step below min_step: converged
    std::vector<std::vector<double>> trials;
    std::vector<std::size_t> owner;
    for (std::size_t ci = 0; ci < centres.size(); ++ci) {
      const Entry& c = list_[centres[ci]];
      for (std::size_t j = 0; j < 2 * n; ++j) {
        std::vector<double> u = c.u;
        u[j / 2] = std::clamp(u[j / 2] + (j % 2 == 0 ? c.alpha : -c.alpha), 0.0, 1.0);
        if (u == c.u || std::find(trials.begin(), trials.end(), u) != trials.end()) continue;
        trials.push_back(u);
        owner.push_back(ci);
      }
    }
    // Copies: offer() edits the list.
    std::vector<Entry> polled;
    for (std::size_t c : centres) polled.push_back(list_[c]);
    std::vector<bool> success(centres.size(), false);
    const std::vector<Fitness> f = s.evaluate(trials);
    for (std::size_t t = 0; t < trials.size(); ++t) {
      if (f[t].not_evaluated) continue;
      const std::size_t ci = owner[t];
      if (feasible_mode_) {
        if (offer(trials[t], f[t], polled[ci].alpha)) success[ci] = true;
      } else if (f[t].feasible()) {
        list_.clear();
        feasible_mode_ = true;
        offer(trials[t], f[t], polled[ci].alpha);
        success[ci] = true;
      } else if (!list_.empty() && f[t].violation() < list_[0].f.violation()) {
        list_[0] = {trials[t], f[t], polled[ci].alpha, order_++};
        success[ci] = true;
      }
    }
    // Unsuccessful centres still in the list: halve their step.
    for (std::size_t ci = 0; ci < centres.size(); ++ci) {
      if (success[ci]) continue;
      for (auto& e : list_)
        if (e.u == polled[ci].u) e.alpha = 0.5 * polled[ci].alpha;
    }
    s.end_iteration();
  }
}

}  // namespace

std::unique_ptr<Algorithm> make_dms(const AlgorithmSettings& s) { return std::make_unique<Dms>(s); }

}  // namespace egmopt
