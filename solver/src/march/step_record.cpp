#include "march/step_record.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "egm/zoom.hpp"

namespace egm::march {

namespace {
AxialLoad axial_load(const Vec3& v) { return {v[0], v[1], v[2]}; }

// A gap's film and contact force on the gears' faces.
void gear_forces(const GapEval& G, GapStep& g) {
  g.film_force_n = G.film_load[0];
  g.contact_force_n = G.contact_load[0];
}
}  // namespace

template <int N>
StepRecord StepRecorder<N>::record(int period, int s, const VecN<N>& h, const VecN<N>& rate, const StepEval<N>& E,
                                   int iters, const typename ThermalState<N>::Thermals* T,
                                   std::array<FixedGapResult, kGaps<N>>& fixed, KeptFilms* kept) {
  StepRecord rec;
  rec.period = period;
  rec.phi_deg = M.steps.phi(s) * 180 / kPi;
  for (int k = 0; k < 3; ++k) { rec.h_m[k] = h[k]; rec.dh_m_per_s[k] = rate[k]; }
  if constexpr (N == 4) {
    rec.hb_m = h[N - 1];
    rec.dhb_m_per_s = rate[N - 1];
  }
  rec.gaps.resize(kGaps<N>);
  record_loads(s, h, rate, E, rec);
  rec.iterations = iters;
  for (int gap = 0; gap < kGaps<N>; ++gap) fixed[gap] = summarize(s, E.gap[gap]);
  if (kept)  // (copies: E's films are still the next step's warm start)
    for (int f = 0; f < kFaces<N>; ++f) (*kept)[f] = kept_for_zoom(E.problem(f), E.film(f));
  for (int gap = 0; gap < kGaps<N>; ++gap) record_gap(s, E, gap, fixed[gap], rec.gaps[gap]);
  if (T) record_temperatures(E, *T, fixed, rec);
  return rec;
}

// The loads of the step's last evaluation -- or, with verify_step_equilibrium,
// of one more at the step's final state and rates (E is the last evaluation,
// before a last small accepted correction) -- and the residuals.
template <int N>
void StepRecorder<N>::record_loads(int s, const VecN<N>& h, const VecN<N>& rate, const StepEval<N>& E,
                                   StepRecord& rec) {
  const GapEval& A = E.gap[0];
  rec.film = axial_load(A.film_load);
  rec.contact = axial_load(A.contact_load);
  rec.face = axial_load(M.geometry.built(s).ext);
  rec.balance = axial_load(M.balance.load());
  rec.friction = axial_load(M.balance.friction_force(rate) * M.balance.friction_lever());
  rec.residual = M.balance.norm(E.residual);
  gear_forces(A, rec.gaps[0]);
  if (M.o.verify_step_equilibrium) {
    const StepEval<N> V = M.steps.eval(s, h, rate, false);  // (a check: the deformation stays)
    if (V.ok) {
      rec.verified_residual = M.balance.norm(V.residual);
      rec.block_residual = M.balance.block_norm(V.residual);
      rec.gear_residual = M.balance.gear_norm(V.residual);
      rec.film = axial_load(V.gap[0].film_load);
      rec.contact = axial_load(V.gap[0].contact_load);
      gear_forces(V.gap[0], rec.gaps[0]);
      if constexpr (N == 4) gear_forces(V.gap[1], rec.gaps[1]);
    } else {
      rec.verified_residual = std::numeric_limits<double>::infinity();
    }
  } else if constexpr (N == 4) {
    gear_forces(E.gap[1], rec.gaps[1]);
    rec.block_residual = M.balance.block_norm(E.residual);
    rec.gear_residual = M.balance.gear_norm(E.residual);
  }
}

// A gap's films as the fixed-gap evaluation summarizes them: patch flows,
// leakage power, shear, torque, film force, cavitated area, net flow error.
template <int N>
FixedGapResult StepRecorder<N>::summarize(int s, const GapEval& G) const {
  FixedGapResult f;
  f.interfaces = M.d.interfaces;
  for (int g = 0; g < 2; ++g) {
    GearGapResult& R = f.gears[g];
    R.gap = M.geometry.built(s).gg[g];
    R.problem = G.problem[g];
    R.film = G.film[g];
    summarize_gear_gap(M.pair, M.op, M.o.film, R);
  }
  combine_gears(f);
  return f;
}

// Gap `gap`'s thickness range, areas, flows and powers at step s (its
// forces on the gears are the loads').
template <int N>
void StepRecorder<N>::record_gap(int s, const StepEval<N>& E, int gap, const FixedGapResult& summary,
                                 GapStep& g) const {
  const GapEval& G = E.gap[gap];
  const FilmThicknessRange range = M.steps.film_range(E, s, gap);
  g.h_min_m = range.min_m;
  g.h_max_m = range.max_m;
  g.h_avg_m = G.h_avg;
  g.gni = (range.max_m - range.min_m) / (2 * G.h_avg);
  g.contact_area_percent = 100 * G.contact_area;
  g.drain_leakage_m3_per_s = summary.drain_leakage_m3_per_s;
  g.leakage_power_w = g.face_grid_leakage_power_w = summary.leakage_power_w;
  g.shear_power_w = summary.shear_power_w + G.contact_friction_power;
  g.contact_friction_power_w = G.contact_friction_power;
  g.torque_n_m = summary.torque_n_m + G.contact_friction_power / M.op.speed_rad_per_s;
  g.cavitated_area_percent = summary.cavitated_area_percent;
  g.net_flow_error = summary.net_flow_error;
}

// Each gap's film temperatures (max over cells, mean film-area weighted), the
// heat balance, and the solutions kept with the snapshot's summary.
template <int N>
void StepRecorder<N>::record_temperatures(const StepEval<N>& E, const typename ThermalState<N>::Thermals& T,
                                          std::array<FixedGapResult, kGaps<N>>& fixed, StepRecord& rec) {
  for (int gap = 0; gap < kGaps<N>; ++gap) {
    const GapEval& G = E.gap[gap];
    double area = 0, tsum = 0, tmax = 0;
    for (int g = 0; g < 2; ++g) {
      const ThermalSolution& Ts = T[2 * gap + g];
      fixed[gap].gears[g].thermal = Ts;
      double a = 0;
      for (int c = 0; c < static_cast<int>(G.problem[g].cell_patch.size()); ++c)
        if (G.problem[g].cell_patch[c] == kFilmCell) a += G.problem[g].film_area(c);
      area += a;
      tsum += a * Ts.mean_temperature_k;
      tmax = std::max(tmax, Ts.max_temperature_k);
      rec.gaps[gap].heat_generated_w += Ts.generated_w();
      rec.gaps[gap].heat_convected_w += Ts.enthalpy_outflow_w + Ts.squeeze_enthalpy_w;
      rec.gaps[gap].heat_to_solids_w += Ts.bushing_heat_w + Ts.gear_heat_w;
    }
    rec.gaps[gap].max_film_temperature_k = tmax;
    rec.gaps[gap].mean_film_temperature_k = area > 0 ? tsum / area : 0;
  }
}

template struct StepRecorder<3>;
template struct StepRecorder<4>;

}  // namespace egm::march
