#include "egmopt/algorithm.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

namespace egmopt {

bool Fitness::feasible() const {
  if (!ok) return false;
  for (double g : constraints)
    if (!(g <= 0)) return false;
  return true;
}

double Fitness::violation() const {
  if (!ok) return std::numeric_limits<double>::infinity();
  double v = 0;
  for (double g : constraints) v += std::isnan(g) ? std::numeric_limits<double>::infinity() : std::max(g, 0.0);
  return v;
}

std::vector<Fitness> Problem::fitness(const std::vector<std::vector<double>>& u) {
  const std::size_t n = dimension();
  for (const auto& x : u) {
    if (x.size() != n)
      throw std::invalid_argument("Problem::fitness: design vector has " + std::to_string(x.size()) +
                                  " entries, the problem has " + std::to_string(n) + " variables");
    for (double v : x)
      if (!(v >= 0 && v <= 1))
        throw std::invalid_argument("Problem::fitness: normalised coordinate " + std::to_string(v) +
                                    " outside [0, 1]");
  }
  std::vector<Fitness> f = fitness_impl(u);
  if (f.size() != u.size())
    throw std::invalid_argument("Problem::fitness: " + std::to_string(f.size()) + " results for " +
                                std::to_string(u.size()) + " design vectors");
  for (const auto& r : f) {
    if (!r.ok && r.objectives.empty()) continue;
    if (r.objectives.size() != objective_count())
      throw std::invalid_argument("Problem::fitness: " + std::to_string(r.objectives.size()) +
                                  " objectives returned, the problem declares " + std::to_string(objective_count()));
    if (r.constraints.size() != constraint_count())
      throw std::invalid_argument("Problem::fitness: " + std::to_string(r.constraints.size()) +
                                  " constraints returned, the problem declares " + std::to_string(constraint_count()));
  }
  return f;
}

Session::Session(Problem& p, std::size_t budget, std::vector<double> ref) : p_(p), budget_(budget), ref_(std::move(ref)) {
  if (!ref_.empty() && ref_.size() != p.objective_count())
    throw std::invalid_argument("Session: hypervolume reference has " + std::to_string(ref_.size()) +
                                " entries, the problem has " + std::to_string(p.objective_count()) + " objectives");
}

std::vector<Fitness> Session::evaluate(const std::vector<std::vector<double>>& u) {
  std::vector<Fitness> out(u.size());
  std::vector<std::vector<double>> todo;
  std::vector<std::size_t> where;
  std::map<std::vector<double>, std::size_t> in_batch;
  std::size_t fresh = 0;
  for (std::size_t i = 0; i < u.size(); ++i) {
    if (auto it = seen_.find(u[i]); it != seen_.end()) {
      out[i] = it->second;
      continue;
    }
    if (in_batch.count(u[i])) continue;  // filled below
    if (used() + fresh >= budget_) {
      out[i].ok = false;
      out[i].message = "budget exhausted";
      out[i].not_evaluated = true;
      continue;
    }
    in_batch[u[i]] = todo.size();
    todo.push_back(u[i]);
    ++fresh;
  }
  if (!todo.empty()) {
    const std::vector<Fitness> f = p_.fitness(todo);
    for (std::size_t k = 0; k < todo.size(); ++k) {
      seen_[todo[k]] = f[k];
      all_.push_back({todo[k], f[k], all_.size()});
      if (ref_.empty() && f[k].feasible()) {
        ref_ = f[k].objectives;
        for (double& r : ref_) r = r > 0 ? 1.1 * r : (r < 0 ? 0.9 * r : 1.0);
      }
      archive_.insert(todo[k], f[k]);
    }
  }
  for (std::size_t i = 0; i < u.size(); ++i)
    if (auto it = in_batch.find(u[i]); it != in_batch.end())
      out[i] = seen_.at(u[i]);
  return out;
}

void Session::end_iteration() {
  ++iteration_;
  HistoryEntry h;
  h.iteration = iteration_;
  h.evaluations = used();
  h.front_size = archive_.size();
  h.hypervolume = ref_.empty() ? 0.0 : archive_.hypervolume(ref_);
  history_.push_back(h);
  if (on_progress) on_progress({iteration_, used(), budget_, archive_.size(), h.hypervolume});
}

namespace {

// "a, b or c": the algorithms' names for a message.
std::string algorithm_names_or() {
  std::string s;
  for (std::size_t i = 0; i < kAlgorithms.size(); ++i)
    s += (i == 0 ? "" : i + 1 == kAlgorithms.size() ? " or " : ", ") + std::string(kAlgorithms[i].name);
  return s;
}

}  // namespace

std::unique_ptr<Algorithm> make_algorithm(const AlgorithmSettings& s) {
  const std::optional<AlgorithmKind> kind = egm::from_name(kAlgorithms, s.name);
  if (!kind) throw std::invalid_argument("algorithm: unknown name \"" + s.name + "\" (expected " + algorithm_names_or() + ")");
  switch (*kind) {
    case AlgorithmKind::Dms: return make_dms(s);
    case AlgorithmKind::Nlopt: return make_nlopt_scalarization(s);
    case AlgorithmKind::Ipopt: return make_ipopt_epsilon(s);
  }
  throw std::invalid_argument("algorithm: unknown kind");  // (unreachable: every kind has its case)
}

}  // namespace egmopt
