#pragma once
// The bushing's rigid plane through its three tracking points (docs/model.md
// §0, Eq. 2.14) as shape functions: h(x, y) = sum_k N_k(x, y) h_k.
#include <array>

#include "egm/types.hpp"

namespace egm::march {

struct Plane {
  double d, R;  // centre distance, tip radius (m)
  std::array<double, 3> N(Vec2 p) const {
    const double ax = p.x / (2 * (d + R)), ay = p.y / (2 * R);
    return {0.5 - ax - ay, 0.5 - ax + ay, 2 * ax};
  }
};

}  // namespace egm::march
