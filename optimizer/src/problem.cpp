#include "egmopt/problem.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace egmopt {

using nlohmann::json;

const std::vector<std::string>& metric_names() {
  static const std::vector<std::string> names = {
      "total_power_w",          "shear_power_w",         "leakage_power_w",       "contact_friction_power_w",
      "machine_total_power_w",  "drain_leakage_lpm",     "machine_drain_leakage_lpm", "gni",
      "gni_max",                "h_min_um",              "h_avg_um",              "h_max_um",
      "lambda",                 "contact_area_percent",  "cavitated_area_percent", "net_flow_error",
      "torque_lateral_n_m",     "t_nd",                  "eta_lat",               "eta_hm"};
  return names;
}

const std::map<std::string, std::string>& renamed_metrics() {
  static const std::map<std::string, std::string> renamed = {{"torque_lateral_nm", "torque_lateral_n_m"}};
  return renamed;
}

// ------------------------------------------------------------------ Evaluator
namespace {
std::string fnv1a_hex(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
  return b;
}

json to_json(const EvalRecord& r) {
  json m = json::object();
  for (const auto& [k, v] : r.metrics) m[k] = std::isfinite(v) ? json(v) : json(nullptr);
  return json{{"ok", r.ok}, {"status", r.status}, {"message", r.message}, {"metrics", m}, {"wall_time_s", r.wall_time_s}};
}

EvalRecord from_json(const json& j) {
  EvalRecord r;
  r.ok = j.at("ok").get<bool>();
  r.status = j.at("status").get<std::string>();
  r.message = j.value("message", "");
  r.wall_time_s = j.value("wall_time_s", j.value("seconds", 0.0));  // ("seconds": a log of an older egmopt)
  for (const auto& [k, v] : j.at("metrics").items()) {
    const auto renamed = renamed_metrics().find(k);  // (a log written before a metric's renaming)
    r.metrics[renamed == renamed_metrics().end() ? k : renamed->second] = v.is_number() ? v.get<double>() : std::numeric_limits<double>::quiet_NaN();
  }
  return r;
}
}  // namespace

std::string Evaluator::key_of(const std::vector<double>& x) {
  std::string s;
  char b[32];
  for (double v : x) {
    std::snprintf(b, sizeof b, "%s%.12g", s.empty() ? "" : ",", v);
    s += b;
  }
  return s;
}

std::string Evaluator::full_key(const std::vector<double>& x, std::size_t c) const {
  return model_key_ + "|" + condition_keys_.at(c) + "|" + key_of(x);
}

Evaluator::Evaluator(EvalFunction f, std::vector<std::string> condition_keys, std::string model_key,
                     std::string log_path, int threads)
    : f_(std::move(f)), condition_keys_(std::move(condition_keys)), model_key_(fnv1a_hex(model_key)),
      log_path_(std::move(log_path)), threads_(threads) {
  for (auto& k : condition_keys_) k = fnv1a_hex(k);
  if (log_path_.empty()) return;
  bool ends_with_newline = true;
  {
    std::ifstream in(log_path_, std::ios::binary);
    std::string line;
    while (std::getline(in, line)) {
      ends_with_newline = !in.eof();
      try {
        const json j = json::parse(line);
        const std::string key = j.at("key").get<std::string>();
        EvalRecord r = from_json(j);
        r.from_cache = true;
        cache_[key] = r;
        from_log_[key] = true;
        ++loaded_;
      } catch (const std::exception&) {
        // A line cut short by a kill (or not ours): skipped, that evaluation is redone.
      }
    }
  }
  log_ = std::make_unique<std::ofstream>(log_path_, std::ios::app | std::ios::binary);
  if (!*log_) throw std::runtime_error(log_path_ + ": cannot open the evaluation log for writing");
  if (!ends_with_newline) *log_ << '\n';  // close a cut line so the next record starts on its own
}

Evaluator::~Evaluator() = default;

std::vector<std::vector<EvalRecord>> Evaluator::evaluate(const std::vector<std::vector<double>>& xs) {
  const std::size_t nc = condition_keys_.size();
  std::vector<std::vector<EvalRecord>> out(xs.size(), std::vector<EvalRecord>(nc));
  struct Job { std::size_t i, c; std::string key; };
  std::vector<Job> jobs;
  {
    std::map<std::string, bool> queued;
    std::lock_guard<std::mutex> lock(mu_);
    for (std::size_t i = 0; i < xs.size(); ++i)
      for (std::size_t c = 0; c < nc; ++c) {
        std::string k = full_key(xs[i], c);
        if (cache_.count(k) || queued.count(k)) continue;
        queued[k] = true;
        jobs.push_back({i, c, std::move(k)});
      }
  }
  const std::size_t total = jobs.size();
  std::size_t done = 0;
  auto run = [&](std::size_t t) {
    const Job& jb = jobs[t];
    const auto t0 = std::chrono::steady_clock::now();
    EvalRecord r;
    try {
      r = f_(xs[jb.i], jb.c);
    } catch (const std::exception& e) {
      r = EvalRecord{};
      r.ok = false;
      r.status = "failed";
      r.message = e.what();
    }
    r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::lock_guard<std::mutex> lock(mu_);
    if (log_) {
      json j = to_json(r);
      j["key"] = jb.key;
      j["x"] = xs[jb.i];
      j["condition"] = jb.c;
      *log_ << j.dump() << '\n';
      log_->flush();
    }
    cache_[jb.key] = r;
    ++runs_;
    busy_time_s_ += r.wall_time_s;
    ++done;
    if (on_evaluation) on_evaluation(done, total);
  };
  if (threads_ == 1 || total <= 1) {
    for (std::size_t t = 0; t < total; ++t) run(t);
  } else {
    tbb::task_arena arena(threads_ > 0 ? threads_ : tbb::task_arena::automatic);
    arena.execute([&] { tbb::parallel_for(std::size_t(0), total, std::size_t(1), run); });
  }
  std::lock_guard<std::mutex> lock(mu_);
  for (std::size_t i = 0; i < xs.size(); ++i)
    for (std::size_t c = 0; c < nc; ++c) {
      const std::string k = full_key(xs[i], c);
      out[i][c] = cache_.at(k);
      if (auto it = from_log_.find(k); it != from_log_.end()) {
        ++reused_;
        from_log_.erase(it);
      }
    }
  return out;
}

// --------------------------------------------------------------- StudyProblem
std::string ObjectiveSpec::label() const { return metric + "[" + aggregate.text + "]"; }

std::string ConstraintSpec::label() const {
  std::string s = metric + "[" + aggregate.text + "]";
  char b[64];
  if (has_min) {
    std::snprintf(b, sizeof b, " >= %g", min);
    s += b;
  }
  if (has_max) {
    std::snprintf(b, sizeof b, "%s <= %g", has_min ? "," : "", max);
    s += b;
  }
  return s;
}

StudyProblem::StudyProblem(DesignSpace space, std::vector<ObjectiveSpec> objectives,
                           std::vector<ConstraintSpec> constraints, std::shared_ptr<Evaluator> evaluator)
    : space_(std::move(space)), objectives_(std::move(objectives)), constraints_(std::move(constraints)),
      evaluator_(std::move(evaluator)) {
  if (objectives_.empty()) throw std::invalid_argument("StudyProblem: no objectives");
  if (!evaluator_) throw std::invalid_argument("StudyProblem: no evaluator");
  auto check = [&](const std::string& m, const Aggregate& a) {
    bool known = false;
    for (const auto& n : metric_names()) known = known || n == m;
    if (!known) throw std::invalid_argument("unknown metric \"" + m + "\"");
    if (a.kind == Aggregate::Kind::Condition && a.condition >= evaluator_->condition_count())
      throw std::invalid_argument("metric \"" + m + "\": condition index out of range");
  };
  for (const auto& o : objectives_) check(o.metric, o.aggregate);
  for (const auto& c : constraints_) check(c.metric, c.aggregate);
}

std::size_t StudyProblem::constraint_count() const {
  std::size_t n = 0;
  for (const auto& c : constraints_) n += c.count();
  return n;
}

std::vector<std::string> StudyProblem::objective_names() const {
  std::vector<std::string> v;
  for (const auto& o : objectives_) v.push_back(o.label());
  return v;
}

std::vector<std::string> StudyProblem::constraint_names() const {
  // each column holds g = (bound - value) / |bound| (or (value - bound) /
  // |bound|), not the metric: <= 0 where the constraint holds; named so
  std::vector<std::string> v;
  for (const auto& c : constraints_) {
    auto name = [&](const char* op, double bound) {
      char b[64];
      std::snprintf(b, sizeof b, "%s%g)", op, bound);
      return "violation(" + c.metric + "[" + c.aggregate.text + "]" + b;
    };
    if (c.has_min) v.push_back(name(">=", c.min));
    if (c.has_max) v.push_back(name("<=", c.max));
  }
  return v;
}

std::vector<double> StudyProblem::start() const {
  std::vector<double> u = space_.to_normalized(space_.nominal());
  for (double& v : u) v = std::clamp(v, 0.0, 1.0);
  return u;
}

namespace {
double aggregate(const std::vector<EvalRecord>& recs, const std::string& metric, const Aggregate& a) {
  auto value = [&](std::size_t c) {
    auto it = recs[c].metrics.find(metric);
    return it == recs[c].metrics.end() ? std::numeric_limits<double>::quiet_NaN() : it->second;
  };
  if (a.kind == Aggregate::Kind::Condition) return value(a.condition);
  double s = 0, mx = -std::numeric_limits<double>::infinity(), mn = std::numeric_limits<double>::infinity();
  for (std::size_t c = 0; c < recs.size(); ++c) {
    const double v = value(c);
    s += v;
    mx = std::max(mx, v);
    mn = std::min(mn, v);
    if (std::isnan(v)) return v;
  }
  switch (a.kind) {
    case Aggregate::Kind::Sum: return s;
    case Aggregate::Kind::Mean: return s / static_cast<double>(recs.size());
    case Aggregate::Kind::Max: return mx;
    case Aggregate::Kind::Min: return mn;
    default: return s;
  }
}
}  // namespace

Fitness StudyProblem::combine(const std::vector<EvalRecord>& recs) const {
  Fitness f;
  for (std::size_t c = 0; c < recs.size(); ++c)
    if (!recs[c].ok) {
      f.ok = false;
      f.message = "condition " + std::to_string(c + 1) + ": " + recs[c].status + ": " + recs[c].message;
      return f;
    }
  f.ok = true;
  for (const auto& o : objectives_) f.objectives.push_back(aggregate(recs, o.metric, o.aggregate));
  for (const auto& c : constraints_) {
    const double v = aggregate(recs, c.metric, c.aggregate);
    if (c.has_min) f.constraints.push_back((c.min - v) / std::max(std::abs(c.min), 1e-12));
    if (c.has_max) f.constraints.push_back((v - c.max) / std::max(std::abs(c.max), 1e-12));
  }
  for (double v : f.objectives)
    if (!std::isfinite(v)) {
      f.ok = false;
      f.message = "objective not finite";
    }
  return f;
}

std::vector<Fitness> StudyProblem::fitness_impl(const std::vector<std::vector<double>>& u) {
  std::vector<std::vector<double>> xs;
  for (const auto& v : u) xs.push_back(space_.to_physical(v));
  const auto recs = evaluator_->evaluate(xs);
  std::vector<Fitness> f;
  for (const auto& r : recs) f.push_back(combine(r));
  return f;
}

}  // namespace egmopt
