// One design x one operating condition -> the periodic behaviour of the gap
// (egm/evaluate.hpp; docs/model.md §11-§13). The evaluation reads:
//   check the inputs; settle the bushing (the quasi-static, period-averaged
//   equilibrium, with the thermal model's first temperatures); march whole
//   periods, each step in equilibrium, the temperatures updated once a
//   period, Newton on the period map moving the period's start, until it is
//   periodic; refine the leakage power at the mesh over the last period;
//   compute the metrics.
#include "egm/evaluate.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "egm/ehd.hpp"
#include "march/leakage_zones.hpp"
#include "march/march.hpp"
#include "march/metrics.hpp"
#include "march/period_map.hpp"
#include "march/period_march.hpp"
#include "march/settling.hpp"
#include "march/thermal_coupling.hpp"

namespace egm {

bool ModelOptions::IsValid(std::string* e) const {
  auto bad = [&](const char* m) { if (e) *e = m; return false; };
  if (steps_per_period < 2) return bad("steps_per_period must be >= 2");
  if ((grid.cells_per_pitch << grid.refine) % steps_per_period != 0)
    return bad("steps_per_period must divide the grid's cells per pitch");
  if (max_periods < 1) return bad("max_periods must be >= 1");
  if (!(periodic_tolerance > 0)) return bad("periodic_tolerance must be > 0");
  if (max_step_iterations < 1) return bad("max_step_iterations must be >= 1");
  if (max_ehd_iterations < 1) return bad("max_ehd_iterations must be >= 1");
  if (!(step_tolerance > 0)) return bad("step_tolerance must be > 0");
  if (!(initial_gap_m > 0)) return bad("initial_gap_m must be > 0");
  // (h0, h1, h2 are the plane's heights at T0, T1, T2, which may lie off the
  // film: a tilted state can have one below zero with the film still open)
  if (initial_state && !(std::isfinite(initial_state->h0_m) && std::isfinite(initial_state->h1_m) &&
                         std::isfinite(initial_state->h2_m) && initial_state->h0_m + initial_state->h1_m + initial_state->h2_m > 0))
    return bad("initial_state: h0, h1, h2 must be finite with a positive sum");
  if (initial_state && !(std::isfinite(initial_state->dh0_m_per_s) && std::isfinite(initial_state->dh1_m_per_s) &&
                         std::isfinite(initial_state->dh2_m_per_s)))
    return bad("initial_state: rates must be finite");
  if (!(thermal_tolerance_k > 0)) return bad("thermal_tolerance_k must be > 0");
  if (max_thermal_settling < 1) return bad("max_thermal_settling must be >= 1");
  if (!(thermal_relaxation > 0 && thermal_relaxation <= 1)) return bad("thermal_relaxation must be in (0, 1]");
  if (!(thermal_deformation_tolerance_m > 0)) return bad("thermal_deformation_tolerance_m must be > 0");
  if (!thermal_options.IsValid(e)) return false;
  return film.IsValid(e);
}

namespace march {

namespace {

using Clock = std::chrono::steady_clock;

// What the design, the options and the condition must be before anything
// runs; "" if fine.
template <int N>
std::string input_error(const Design& d, const ModelOptions& o, const OperatingCondition& op) {
  std::string err;
  if (!(d.bushing.balance.hp_area_m2 > 0)) return "design: no HP balance area (Balance::hp_area_m2 must be > 0)";
  if (!o.IsValid(&err)) return "options: " + err;
  if (!(op.speed_rad_per_s > 0)) return "operating condition: speed must be > 0";
  if constexpr (N == 4) {
    if (o.initial_state && !(std::isfinite(o.initial_state->hb_m) && o.initial_state->hb_m > 0 &&
                             std::isfinite(o.initial_state->dhb_m_per_s)))
      return "options: initial_state: an asymmetric machine needs a finite solid-side gap hb > 0 and rate";
    if (o.deformation && !o.deformation->solid_bearing())
      return "options: deformation: the structure model has no solid bearing (build it from this asymmetric design)";
  }
  return "";
}

// Where the march starts: a restart's state, the given initial state, or the
// uniform gap; and the rates that predict its first step (a carried state's
// motion, when the march starts there without settling).
template <int N>
void start_of(const ModelOptions& o, bool settled, VecN<N>* h, VecN<N>* rate) {
  const std::optional<BushingState> start = o.restart ? std::optional<BushingState>(o.restart->bushing) : o.initial_state;
  h->template head<3>() = start ? Vec3(start->h0_m, start->h1_m, start->h2_m) : Vec3::Constant(o.initial_gap_m);
  if constexpr (N == 4) (*h)[3] = start ? start->hb_m : o.initial_gap_m;
  rate->setZero();
  if (start && !settled) {
    rate->template head<3>() = Vec3(start->dh0_m_per_s, start->dh1_m_per_s, start->dh2_m_per_s);
    if constexpr (N == 4) (*rate)[3] = start->dhb_m_per_s;
  }
}

// The periods' march to the periodic state: Newton on the period map (or the
// plain march, the motion in time), the temperatures updated once a period.
template <int N>
class PeriodicSearch {
 public:
  PeriodicSearch(March<N>& M, Result& res) : M_(M), o_(M.o), res_(res), thermal_(M.o) {}
  // False if a period failed (res says why); else res.status is Converged or
  // still Failed (not periodic within max_periods: the caller says so).
  bool run(VecN<N> h_start, VecN<N> rate);
  PeriodRun<N>& last() { return last_; }
  // what the last period's map value was: where the state still moves
  const VecN<N>& last_drift() const { return last_G_; }

 private:
  bool periodic(double dT, double dU) const {
    return res_.periodic_error <= o_.periodic_tolerance && dT <= o_.thermal_tolerance_k &&
           dU <= o_.thermal_deformation_tolerance_m;
  }
  // The plain march's period (the next starts where this one ended); true when periodic.
  bool plain_period(const VecN<N>& G, double hbar);

  March<N>& M_;
  const ModelOptions& o_;
  Result& res_;
  ThermalCoupling<N> thermal_;
  PeriodMap<N> map_;
  PeriodRun<N> last_;
  VecN<N> last_G_ = VecN<N>::Zero();
};

template <int N>
bool PeriodicSearch<N>::run(VecN<N> h_start, VecN<N> rate) {
  for (int per = 0; per < o_.max_periods; ++per) {
    res_.periods = per + 1;
    const int version = thermal_.version();  // the fields this period is marched with
    last_ = march_period(M_, per, h_start, rate, res_);
    if (!last_.ok) {
      res_.status = EvalStatus::Failed;
      res_.message = last_.message;
      return false;
    }
    const VecN<N> G = last_.h_end - h_start;
    const double hbar = std::max(last_.h_end.mean(), 1e-9);
    if (o_.periodic_solver == ModelOptions::PeriodicSolver::PlainMarch) {
      if (plain_period(G, hbar)) return true;
      h_start = last_.h_end;
      continue;
    }
    const VecN<N> step = map_.correction(G, h_start, last_.monodromy, version);
    res_.periodic_error = std::max(G.template lpNorm<Eigen::Infinity>(), step.template lpNorm<Eigen::Infinity>()) / hbar;
    // once per period: the temperatures of this period's films for the next
    typename ThermalCoupling<N>::Change c;
    if (o_.thermal) c = thermal_.update(M_, last_.temperatures, res_.metrics);
    if (periodic(c.temperature_k, c.shape_m)) {
      res_.status = EvalStatus::Converged;
      return true;
    }
    last_G_ = G;
    h_start = map_.next_start(G, h_start, step, hbar, version);
  }
  return true;
}

// Converged then means "moved less than the tolerance over a period", not
// "at the periodic state": res.message gives the distance to it that the
// linearised period map predicts (reported, not taken: a slowly creeping
// block drifts little per period yet may be far from it).
template <int N>
bool PeriodicSearch<N>::plain_period(const VecN<N>& G, double hbar) {
  res_.periodic_error = G.template lpNorm<Eigen::Infinity>() / hbar;
  last_G_ = G;
  typename ThermalCoupling<N>::Change c;
  if (o_.thermal) c = thermal_.plain_update(M_, last_.temperatures, res_.metrics);
  const MatN<N> Bm = last_.monodromy - MatN<N>::Identity();
  const double mu = 0.05 * std::max(Bm.norm(), 1e-12);
  const VecN<N> est = (Bm.transpose() * Bm + mu * mu * MatN<N>::Identity()).ldlt().solve(-Bm.transpose() * G);
  char b[200];
  std::snprintf(b, sizeof b, "plain march: drift %.2e of the mean gap in the last period; the periodic state is "
                "an estimated %.3g um away (largest of h0, h1, h2%s)", res_.periodic_error,
                est.allFinite() ? est.template lpNorm<Eigen::Infinity>() * 1e6 : std::numeric_limits<double>::infinity(),
                N == 4 ? ", h_B" : "");
  res_.message = b;
  if (!periodic(c.temperature_k, c.shape_m)) return false;
  res_.status = EvalStatus::Converged;
  return true;
}

// Where it is still moving: a gap that keeps opening (or closing) at one
// corner period after period is a moment the balance does not hold.
template <int N>
void say_not_periodic(const VecN<N>& drift, Result& res) {
  res.status = EvalStatus::NotPeriodic;
  const std::string plain = res.message;  // the plain march's estimate, if any
  char b[200];
  std::snprintf(b, sizeof b, "no periodic steady state after %d periods (period-map residual %.2e of the mean gap, "
                "temperature change %.3g K)", res.periods, res.periodic_error, res.metrics.temperature_change_k);
  res.message = b;
  int k = 0;
  for (int i = 1; i < N; ++i)
    if (std::abs(drift[i]) > std::abs(drift[k])) k = i;
  if (k < 3)
    std::snprintf(b, sizeof b, "; the gap at T%d still %s by %.3g um per period", k, drift[k] > 0 ? "opens" : "closes",
                  std::abs(drift[k]) * 1e6);
  else
    std::snprintf(b, sizeof b, "; the solid side's gap h_B still %s by %.3g um per period",
                  drift[k] > 0 ? "opens" : "closes", std::abs(drift[k]) * 1e6);
  res.message += b;
  if (!plain.empty()) res.message += "; " + plain;
}

template <int N>
BushingState as_bushing_state(const VecN<N>& h) {
  BushingState s;
  s.h0_m = h[0];
  s.h1_m = h[1];
  s.h2_m = h[2];
  if constexpr (N == 4) s.hb_m = h[3];
  return s;
}

// The evaluation with an N-dimensional state (N = 3 symmetric, N = 4 asymmetric).
template <int N>
Result evaluate_n(const Design& d, const OperatingCondition& op, const ModelOptions& o) {
  const auto t0 = Clock::now();
  Result res;
  res.message = input_error<N>(d, o, op);
  if (!res.message.empty()) return res;
  try {
    March<N> M(d, op, o);
    auto done = [&]() {
      res.film_solves = M.steps.film_solves();
      res.wall_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
      return res;
    };
    if (o.restart) {
      const std::string why = M.import_fields(*o.restart);
      if (!why.empty()) { res.message = "options: restart: " + why; return res; }
    }
    // the quasi-static settling (not from a restart, which is where a march stopped)
    const bool settled = o.quasi_static_start && !o.restart;
    VecN<N> h, rate;
    start_of<N>(o, settled, &h, &rate);
    if (settled && !settle(M, h, res)) return done();
    res.start_state = as_bushing_state<N>(h);
    PeriodicSearch<N> search(M, res);
    if (!search.run(h, rate)) return done();
    if (res.status != EvalStatus::Converged) say_not_periodic<N>(search.last_drift(), res);
    PeriodRun<N>& last = search.last();
    if (o.zoom.enabled && last.films.size() == last.records.size())
      refine_leakage_zones(M, o.film, last.films, last.records, res);
    res.last_period = last.records;
    res.film_solves = M.steps.film_solves();
    auto end = std::make_shared<MarchState>();
    end->bushing = res.snapshot_state;  // the last step's state and rates: the end of the last period
    M.export_fields(end.get());
    res.end_state = std::move(end);
    compute_metrics(M, res.last_period, res);
  } catch (const std::exception& e) {
    res.status = EvalStatus::Failed;
    res.message = std::string("evaluation aborted: ") + e.what();
  }
  res.wall_time_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return res;
}

}  // namespace
}  // namespace march

Result evaluate(const Design& d, const OperatingCondition& op, const ModelOptions& o) {
  return d.asymmetric() ? march::evaluate_n<4>(d, op, o) : march::evaluate_n<3>(d, op, o);
}

}  // namespace egm
