#pragma once
// The thermal model's coupling with the march (docs/model.md §10, §12): once
// per period the temperatures (and the thermal shape) of that period's films
// for the next, relaxed by Aitken's dynamic factor across the periods (Irons
// & Tuck 1969; Kuettler & Wall 2008): with r_n = F(T_n) - T_n,
//   omega_n = -omega_{n-1} r_{n-1}.(r_n - r_{n-1}) / |r_n - r_{n-1}|^2,
// clipped to [thermal_relaxation / 2, 1], the first update relaxed by
// sqrt(thermal_relaxation) (a full one overshoots at high load). Once the
// temperatures and the thermal shape hold still they are frozen, so that the
// period-map Newton converges on a fixed map; a frozen field is still checked
// every period against that period's films (the unrelaxed change must stay
// within the tolerances), and thawed if it moved.
#include <vector>

#include "march/march.hpp"

namespace egm::march {

template <int N>
class ThermalCoupling {
 public:
  using Thermals = typename ThermalState<N>::Thermals;
  explicit ThermalCoupling(const ModelOptions& o) : omega_(std::sqrt(o.thermal_relaxation)) {}
  struct Change {
    double temperature_k = 0, shape_m = 0;  // the largest change of a cell's temperature and thermal displacement
  };
  // The Newton march's update from a period's temperatures.
  Change update(March<N>& M, const std::vector<Thermals>& temperatures, Metrics& m);
  // The plain march's (the motion in time): relaxed by thermal_relaxation.
  Change plain_update(March<N>& M, const std::vector<Thermals>& temperatures, Metrics& m);
  // How many updates changed the fields: periods marched with the same
  // version went through the same map.
  int version() const { return version_; }

 private:
  double omega_;
  std::vector<double> aitken_r_;  // the last period's temperature changes
  bool frozen_ = false;
  int version_ = 0;
};

}  // namespace egm::march
