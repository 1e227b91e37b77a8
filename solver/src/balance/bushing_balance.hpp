#pragma once
// What holds the bushing against its face load (docs/model.md §11): the
// balance areas' force and moments, the casing friction of a bearing block,
// and the scales of the equilibrium's residual (the balance force, and the
// balance force x (d + R) for the moments; N = 4: the gears' axial balance
// by the balance force too).
#include <optional>

#include "balance/plane.hpp"
#include "egm/design.hpp"
#include "egm/friction.hpp"
#include "march/march_types.hpp"

namespace egm::march {

template <int N>
class BushingBalance {
 public:
  using Vec = VecN<N>;
  BushingBalance(const Design& d, const OperatingCondition& op, const Plane& plane, double arm_m);
  // The balance areas' load, [F, sum F y, sum F x].
  const Vec3& load() const { return balance_; }
  // Relative size of a residual: max over its components of |R_k| / scale_k.
  double norm(const Vec& R) const { return R.cwiseQuotient(scale_).template lpNorm<Eigen::Infinity>(); }
  // the bushing's (rows 0-2) and, N = 4, the gears' (row 3) relative residuals
  double block_norm(const Vec& R) const {
    return R.template head<3>().cwiseQuotient(scale_.template head<3>()).template lpNorm<Eigen::Infinity>();
  }
  double gear_norm(const Vec& R) const { return N == 4 ? std::abs(R[N - 1]) / scale_[N - 1] : 0.0; }
  bool has_friction() const { return friction_.has_value(); }
  const StribeckFriction& friction() const { return *friction_; }
  // The floating block's absolute axial velocity at its face centroid (m/s):
  // the plane's rate there, plus dh_B/dt for N = 4.
  double block_velocity(const Vec& r) const {
    if constexpr (N == 3) return friction_N_.dot(r);
    else return friction_N_.dot(r.template head<3>()) + r[3];
  }
  // casing friction at rates r (0 without): at the step's final rates, which a
  // last small Newton correction may have moved from the evaluated ones
  double friction_force(const Vec& r) const { return friction_ ? friction_->force_n(block_velocity(r)) : 0.0; }
  // (1, y, x) of the point the casing friction acts at, and the plane's
  // weights there (zero without friction)
  const Vec3& friction_lever() const { return friction_w_; }
  const Vec3& friction_weights() const { return friction_N_; }

 private:
  Vec3 balance_;
  Vec scale_;
  std::optional<StribeckFriction> friction_;  // bearing block with [bushing.friction]
  Vec3 friction_N_ = Vec3::Zero(), friction_w_ = Vec3::Zero();
};

}  // namespace egm::march
