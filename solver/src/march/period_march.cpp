#include "march/period_march.hpp"

#include <algorithm>

#include "balance/implicit_step.hpp"
#include "march/period_averages.hpp"

namespace egm::march {

namespace {

// One implicit step from hp to the step's end (the predictor along the last
// rates); a step that does not reach equilibrium is retried as 2, then 4
// substeps (the forcing held at the step's end angle).
template <int N>
bool take_step(March<N>& M, int s, const VecN<N>& hp, const VecN<N>& rate, VecN<N>& h, StepEval<N>& E, int* iters,
               std::string* msg) {
  const double dt = M.dt;
  h = hp + dt * rate;  // predictor
  bool stepped = implicit_step(M.steps, M.deformation, M.balance, M.o, s, dt, hp, h, E, iters, msg);
  for (int sub = 2; !stepped && sub <= 4; sub *= 2) {
    VecN<N> hs = hp;
    stepped = true;
    for (int k = 0; k < sub && stepped; ++k) {
      VecN<N> h_prev_sub = hs;
      stepped = implicit_step(M.steps, M.deformation, M.balance, M.o, s, dt / sub, h_prev_sub, hs, E, iters, msg);
    }
    if (stepped) h = hs;
  }
  return stepped;
}

// The period's last step: its summary, contact pressure, angle and state
// are the result's snapshot.
template <int N>
void keep_snapshot(const March<N>& M, const StepEval<N>& E, const VecN<N>& h, const VecN<N>& rate,
                   std::array<FixedGapResult, kGaps<N>>& fixed, Result& res) {
  for (int g = 0; g < 2; ++g) res.snapshot_contact_pa[g] = E.gap[0].contact_p[g];
  if constexpr (N == 4) {
    res.snapshot_b = std::move(fixed[1]);
    res.snapshot_contact_b_pa = E.gap[1].contact_p;
  }
  res.snapshot = std::move(fixed[0]);
  res.snapshot_phi_rad = M.steps.phi(M.nsteps - 1);
  res.snapshot_state.h0_m = h[0];
  res.snapshot_state.h1_m = h[1];
  res.snapshot_state.h2_m = h[2];
  res.snapshot_state.dh0_m_per_s = rate[0];
  res.snapshot_state.dh1_m_per_s = rate[1];
  res.snapshot_state.dh2_m_per_s = rate[2];
  if constexpr (N == 4) {
    res.snapshot_state.hb_m = h[3];
    res.snapshot_state.dhb_m_per_s = rate[3];
  }
}

}  // namespace

template <int N>
PeriodRun<N> march_period(March<N>& M, int period, const VecN<N>& h_start, VecN<N>& rate, Result& res) {
  const ModelOptions& o = M.o;
  const int nsteps = M.nsteps;
  PeriodRun<N> run;
  run.films.assign(o.zoom.enabled ? nsteps : 0, {});
  run.temperatures.resize(o.thermal ? nsteps : 0);
  PeriodAverages averages(M.geometry, o.thermal);
  StepRecorder<N> recorder{M};
  VecN<N> hp = h_start, h = h_start;
  for (int s = 0; s < nsteps; ++s) {
    StepEval<N> E;
    int iters = 0;
    std::string msg;
    if (!take_step(M, s, hp, rate, h, E, &iters, &msg)) {
      run.message = "period " + std::to_string(period + 1) + ": " + msg;
      return run;
    }
    rate = (h - hp) / M.dt;
    typename ThermalState<N>::Thermals* T = o.thermal ? &run.temperatures[s] : nullptr;
    if (T && !M.thermal.solve(E, M.steps.contact_active(), *T, &msg)) {
      run.message = "period " + std::to_string(period + 1) + ": " + msg;
      return run;
    }
    if (T) M.shape.add_heat(E, s, *T, M.geometry);
    // backward Euler R(h1, (h1 - h0)/dt) = 0  =>  dh1/dh0 = J^-1 C / dt
    {
      const MatN<N> J = E.film_stiffness + E.contact_stiffness + E.damping / M.dt;
      run.monodromy = J.fullPivLu().solve(E.damping / M.dt) * run.monodromy;
    }
    averages.add(s, E.gap[0], T ? T->data() : nullptr);
    std::array<FixedGapResult, kGaps<N>> fixed;
    run.records.push_back(recorder.record(period + 1, s, h, rate, E, iters, T, fixed,
                                          o.zoom.enabled ? &run.films[s] : nullptr));
    res.history.push_back(run.records.back());
    if (s == nsteps - 1) {
      averages.finish(res);
      keep_snapshot(M, E, h, rate, fixed, res);
    }
    hp = h;
    if (o.on_progress)
      o.on_progress(std::min(1.0, 0.2 + 0.8 * (period * nsteps + s + 1.0) / (o.max_periods * nsteps)),
                    "period " + std::to_string(period + 1) + ", step " + std::to_string(s + 1) + "/" +
                        std::to_string(nsteps));
  }
  run.h_end = h;
  run.ok = true;
  return run;
}

template PeriodRun<3> march_period<3>(March<3>&, int, const VecN<3>&, VecN<3>&, Result&);
template PeriodRun<4> march_period<4>(March<4>&, int, const VecN<4>&, VecN<4>&, Result&);

}  // namespace egm::march
