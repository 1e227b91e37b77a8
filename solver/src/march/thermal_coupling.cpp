#include "march/thermal_coupling.hpp"

#include <algorithm>
#include <cmath>

namespace egm::march {

template <int N>
typename ThermalCoupling<N>::Change ThermalCoupling<N>::update(March<N>& M, const std::vector<Thermals>& T,
                                                               Metrics& m) {
  const ModelOptions& o = M.o;
  Change c;
  std::vector<double> r;
  for (int s = 0; s < M.nsteps; ++s) M.thermal.append_change(s, T[s], M.geometry, &r);
  for (double v : r) c.temperature_k = std::max(c.temperature_k, std::abs(v));
  const double kb = M.thermal.bushing_conductance(), kg = M.thermal.gear_conductance();
  if (frozen_) {
    c.shape_m = M.shape.update(1.0, kb, kg, M.geometry, &m, nullptr, false);
    if (c.temperature_k > o.thermal_tolerance_k || c.shape_m > o.thermal_deformation_tolerance_m) frozen_ = false;
  }
  if (!frozen_) {
    c.temperature_k = 0;
    if (aitken_r_.size() == r.size() && !r.empty()) {
      double num = 0, den = 0;
      for (std::size_t k = 0; k < r.size(); ++k) {
        const double dr = r[k] - aitken_r_[k];
        num += aitken_r_[k] * dr;
        den += dr * dr;
      }
      if (den > 0) omega_ = std::clamp(-omega_ * num / den, 0.5 * o.thermal_relaxation, 1.0);
    }
    aitken_r_ = std::move(r);
    ++version_;  // the next period marches through a changed map
    for (int s = 0; s < M.nsteps; ++s) c.temperature_k = std::max(c.temperature_k, M.thermal.set(s, T[s], omega_, M.geometry));
    c.shape_m = M.shape.update(omega_, kb, kg, M.geometry, &m);
    frozen_ = c.temperature_k <= o.thermal_tolerance_k && c.shape_m <= o.thermal_deformation_tolerance_m;
  }
  m.thermal_updates++;
  m.temperature_change_k = c.temperature_k;
  return c;
}

template <int N>
typename ThermalCoupling<N>::Change ThermalCoupling<N>::plain_update(March<N>& M, const std::vector<Thermals>& T,
                                                                     Metrics& m) {
  const ModelOptions& o = M.o;
  Change c;
  for (int s = 0; s < M.nsteps; ++s)
    c.temperature_k = std::max(c.temperature_k, M.thermal.set(s, T[s], o.thermal_relaxation, M.geometry));
  c.shape_m = M.shape.update(o.thermal_relaxation, M.thermal.bushing_conductance(), M.thermal.gear_conductance(),
                             M.geometry, &m);
  m.thermal_updates++;
  m.temperature_change_k = c.temperature_k;
  return c;
}

template class ThermalCoupling<3>;
template class ThermalCoupling<4>;

}  // namespace egm::march
