#include "balance/bushing_balance.hpp"

#include <algorithm>
#include <cmath>

namespace egm::march {

template <int N>
BushingBalance<N>::BushingBalance(const Design& d, const OperatingCondition& op, const Plane& plane, double arm) {
  const Balance& b = d.bushing.balance;
  const double fh = (op.outlet_pressure_pa - op.case_pressure_pa) * b.hp_area_m2;
  // the LP area at the inlet pressure, or part way to the outlet (a nose pressure, seed §7.2.4)
  const double p_lp = op.inlet_pressure_pa + b.lp_pressure_fraction * (op.outlet_pressure_pa - op.inlet_pressure_pa);
  const double fl = (p_lp - op.case_pressure_pa) * b.lp_area_m2;
  balance_ = Vec3(fh + fl, fh * b.hp_point_m.y + fl * b.lp_point_m.y, fh * b.hp_point_m.x + fl * b.lp_point_m.x);
  // force and moment scales for the residual norm
  scale_.template head<3>() = Vec3(std::abs(balance_[0]), std::abs(balance_[0]) * arm, std::abs(balance_[0]) * arm);
  if constexpr (N == 4) scale_[3] = std::abs(balance_[0]);  // the gears' axial force balance
  for (int k = 0; k < N; ++k) scale_[k] = std::max(scale_[k], 1.0);
  // casing friction of a bearing block (docs/model.md §11, Eqs. 3.41-3.42)
  if (d.bushing.type == BushingType::BearingBlock && d.bushing.friction) {
    friction_ = friction_law(*d.bushing.friction, op);
    const Vec2 c = d.bushing.outline_m.centroid();
    const auto Nc = plane.N(c);
    friction_N_ = Vec3(Nc[0], Nc[1], Nc[2]);
    friction_w_ = Vec3(1.0, c.y, c.x);
  }
}

template class BushingBalance<3>;
template class BushingBalance<4>;

}  // namespace egm::march
