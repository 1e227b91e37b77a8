#pragma once
// Stribeck friction of a bearing block on its casing (docs/model.md §11; seed
// §3.4, Eqs. 3.41-3.42, Table 3.2, after ref. [99]):
//
//   F(v) = sqrt(2e) (F_brk - F_C) exp(-(v/v_St)^2) (v/v_St)   Stribeck hump
//        + F_C tanh(v / v_Coul)                               Coulomb
//        + f v                                                viscous
//
// with F_brk = 2.5 F_C, v_St = v_brk sqrt 2, v_Coul = v_brk / 10. F is the
// force that resists a velocity v (same sign as v); it is smooth and odd,
// F(0) = 0, so there is no true sticking: at |v| << v_Coul it acts as a stiff
// viscous damper of slope F'(0) = sqrt(2e)(F_brk - F_C)/v_St + F_C/v_Coul + f.
// The Stribeck term alone peaks at v = v_St/sqrt 2 = v_brk with the value
// F_brk - F_C, so with the (there saturated) Coulomb term F(v_brk) ~ F_brk.
#include "egm/design.hpp"

namespace egm {

struct StribeckFriction {
  double coulomb_force_n = 0;               // F_C >= 0 (Eq. 3.42)
  double breakaway_velocity_m_per_s = 1e-3; // v_brk > 0
  double viscous_n_s_per_m = 0;             // f >= 0

  double breakaway_force_n() const { return 2.5 * coulomb_force_n; }                     // F_brk
  double stribeck_velocity_m_per_s() const { return breakaway_velocity_m_per_s * 1.4142135623730951; }  // v_St
  double coulomb_velocity_m_per_s() const { return breakaway_velocity_m_per_s / 10; }   // v_Coul
  // F(v) (N) at velocity v (m/s), Eq. 3.41.
  double force_n(double v) const;
  // dF/dv (N s/m) at v: what the implicit step's Newton Jacobian needs.
  double derivative_n_s_per_m(double v) const;
};

// The law of a design's [bushing.friction] at an operating condition (Eq. 3.42):
// F_C = mu_f ((p_HP - p_LP) Area_LP + F_Rd + F_Rs), p_HP the outlet and p_LP
// the inlet pressure, Area_LP the design's radial LP area, F_Rd and F_Rs the
// journal loads of the drive and driven gear on this bearing block, each
// proportional to p_HP - p_LP (FrictionSpec).
StribeckFriction friction_law(const FrictionSpec& f, const OperatingCondition& op);

}  // namespace egm
