// Stribeck friction law (egm/friction.hpp, seed Eqs. 3.41-3.42).
#include "egm/friction.hpp"

#include <algorithm>
#include <cmath>

namespace egm {

namespace {
const double kSqrt2e = std::sqrt(2.0 * std::exp(1.0));
}  // namespace

double StribeckFriction::force_n(double v) const {
  const double vst = stribeck_velocity_m_per_s(), vc = coulomb_velocity_m_per_s();
  const double x = v / vst;
  const double stribeck = kSqrt2e * (breakaway_force_n() - coulomb_force_n) * std::exp(-x * x) * x;
  const double coulomb = coulomb_force_n * std::tanh(v / vc);
  return stribeck + coulomb + viscous_n_s_per_m * v;
}

double StribeckFriction::derivative_n_s_per_m(double v) const {
  const double vst = stribeck_velocity_m_per_s(), vc = coulomb_velocity_m_per_s();
  const double x = v / vst;
  // d/dv [x exp(-x^2)] = (1 - 2 x^2) exp(-x^2) / v_St;  d/dv tanh(v/vc) = sech^2(v/vc) / vc
  const double stribeck = kSqrt2e * (breakaway_force_n() - coulomb_force_n) * (1 - 2 * x * x) * std::exp(-x * x) / vst;
  const double c = std::cosh(v / vc);
  const double coulomb = std::isfinite(c) ? coulomb_force_n / (vc * c * c) : 0.0;
  return stribeck + coulomb + viscous_n_s_per_m;
}

StribeckFriction friction_law(const FrictionSpec& f, const OperatingCondition& op) {
  const double dp = op.outlet_pressure_pa - op.inlet_pressure_pa;
  StribeckFriction s;
  const double radial = dp * f.radial_area_m2 + dp * (f.journal_load_drive_n_per_pa + f.journal_load_driven_n_per_pa);
  s.coulomb_force_n = f.coefficient * std::max(radial, 0.0);
  s.breakaway_velocity_m_per_s = f.breakaway_velocity_m_per_s;
  s.viscous_n_s_per_m = f.viscous_n_s_per_m;
  return s;
}

}  // namespace egm
