#pragma once
// The hydrostatic push of the lateral gap on the bushing, from which a
// designer sizes the balance (docs/model.md §11): at a uniform rigid gap, the
// film's load plus the face's outside the film (tooth spaces, grooves),
// averaged over the angles of one tooth pitch, per Pa of delivery pressure
// above the case. The HP balance area that carries it, A_eq = F / (p_out -
// p_case), at the load's centre (X, Y), balances it exactly; a real bushing is
// over-balanced a little (pressed towards the gears).
#include "egm/design.hpp"
#include "egm/fixed_gap.hpp"

namespace egm {

struct FaceLoad {
  double equivalent_area_m2 = 0;        // mean load / (p_out - p_case)
  Vec2 centre_m;                        // where the mean load acts (bushing frame)
  double min_area_m2 = 0, max_area_m2 = 0;  // the same of the angles' loads: how much it varies over a pitch
  bool ok = false;
  std::string message;                  // why not ok (a film solve failed)
};

// At the uniform gap h_m (rigid, isothermal, full film: the hydrostatic
// pressure field) and `angles` shaft angles evenly over one pitch.
FaceLoad hydrostatic_face_load(const Design& d, const OperatingCondition& op, double h_m, int angles,
                               const GridOptions& grid = {});

}  // namespace egm
