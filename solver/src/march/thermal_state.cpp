#include "march/thermal_state.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace egm::march {

template <int N>
bool ThermalState<N>::solve(const StepEval<N>& E, bool contact, Thermals& out, std::string* msg) {
  const auto t0 = std::chrono::steady_clock::now();
  bool ok = true;
  for (int f = 0; f < kFaces<N>; ++f) {
    const int g = f % 2;
    const bool gap_b = f >= 2;
    const FilmProblem& pr = E.problem(f);
    const FilmSolution& S = E.film(f);
    const std::vector<double>& pc = E.contact_p(f);
    std::vector<double> heat;
    if (contact) {
      heat.assign(pc.size(), 0.0);
      for (std::size_t c = 0; c < heat.size(); ++c)
        heat[c] = d_.contact.friction_coefficient * pc[c] * std::abs(pr.u_eta_m_per_s[c]);
    }
    const ThermalProblem tp =
        make_gap_thermal_problem(d_, op_, pr, S, o_.film, heat.empty() ? nullptr : &heat, o_.thermal_options);
    out[f] = solve_film_temperature(tp, o_.thermal_options);
    if (!gap_b) {
      bushing_conductance_ = tp.bushing_conductance_w_per_m2k;
      gear_conductance_ = tp.gear_conductance_w_per_m2k;
    }
    if (!out[f].ok()) {  // the first failure is the one reported
      if (ok)
        *msg = std::string(gap_b ? "gap B (solid bearing), " : "") + (g == 0 ? "drive" : "driven") +
               " gear thermal: " + out[f].message;
      ok = false;
    }
  }
  time_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return ok;
}

template <int N>
double ThermalState<N>::set(int step, const Thermals& T, double relax, StepGeometries& geometry) {
  double dT = 0;
  for (int f = 0; f < kFaces<N>; ++f) {
    const GapGrid& gg = *geometry.at(step).gg[f % 2];
    const std::size_t n = gg.cell_patch.size();
    std::vector<double>& cur = T_[step][f];
    if (cur.size() != n) cur.assign(n, op_.temperature_k);
    for (std::size_t c = 0; c < n; ++c) {
      if (gg.cell_patch[c] != kFilmCell || !std::isfinite(T[f].temperature_k[c])) continue;
      dT = std::max(dT, std::abs(T[f].temperature_k[c] - cur[c]));
      cur[c] += relax * (T[f].temperature_k[c] - cur[c]);
    }
  }
  return dT;
}

template <int N>
void ThermalState<N>::append_change(int step, const Thermals& T, StepGeometries& geometry,
                                    std::vector<double>* r) const {
  for (int f = 0; f < kFaces<N>; ++f) {
    const GapGrid& gg = *geometry.at(step).gg[f % 2];
    const std::vector<double>& cur = T_[step][f];
    for (std::size_t c = 0; c < gg.cell_patch.size(); ++c) {
      if (gg.cell_patch[c] != kFilmCell || !std::isfinite(T[f].temperature_k[c])) continue;
      r->push_back(T[f].temperature_k[c] - (cur.size() == gg.cell_patch.size() ? cur[c] : op_.temperature_k));
    }
  }
}

template <int N>
void ThermalState<N>::copy(int to, int from, StepGeometries& geometry) {
  for (int f = 0; f < kFaces<N>; ++f) {
    const int g = f % 2;
    const GapGrid& gt = *geometry.at(to).gg[g];
    const StructuredGrid& G = gt.grid;
    const std::vector<double>& src = T_[from][f];
    if (src.size() != static_cast<std::size_t>(G.cells())) continue;
    std::vector<double>& dst = T_[to][f];
    turned(src, G, geometry.turn_cells(g, G, to - from), &dst);
    for (int c = 0; c < G.cells(); ++c)
      if (gt.cell_patch[c] != kFilmCell) dst[c] = op_.temperature_k;
  }
}

template class ThermalState<3>;
template class ThermalState<4>;

}  // namespace egm::march
