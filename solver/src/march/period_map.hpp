#pragma once
// Newton on the period map G(h_start) = h_end - h_start = 0 (docs/model.md
// §12). The bushing settles slowly (squeeze damping >> stiffness x period),
// so G itself is small even far from the periodic state: convergence is
// judged on the Newton correction too, the estimated distance to it. Its
// Jacobian is the monodromy matrix M - I, propagated exactly (to the
// linearisation) through the implicit steps, plus the secant condition of
// the last step (Broyden), which corrects what the linearisation misses
// along that direction (both periods through the same map: a temperature
// update between them would be read as the map's slope).
#include <limits>

#include "march/march_types.hpp"

namespace egm::march {

template <int N>
class PeriodMap {
 public:
  using Vec = VecN<N>;
  using Mat = MatN<N>;
  // The correction of the period's start from its map value G, the
  // monodromy and the version of the fields it was marched with.
  Vec correction(const Vec& G, const Vec& h_start, const Mat& monodromy, int version);
  // The next start: a backtracking line search on |G| (Newton overshoots on
  // this non-smooth map, where contact and cavitation switch on and off, and
  // can cycle: if the last correction made |G| grow, go back along it by
  // halves, at most twice, before accepting a worse start), else the start
  // plus the correction, never much further than the march itself went.
  Vec next_start(const Vec& G, const Vec& h_start, Vec step, double hbar, int version);

 private:
  Mat B_ = Mat::Zero();
  Vec last_G_ = Vec::Zero(), last_start_ = Vec::Zero();
  int last_version_ = -1;
  bool marched_ = false;
  // the last accepted start, its residual and the correction taken from it
  double accepted_gnorm_ = std::numeric_limits<double>::infinity();
  Vec accepted_start_ = Vec::Zero(), accepted_step_ = Vec::Zero();
  int accepted_version_ = -1, halvings_ = 0;
  double lm_damping_ = kLmDamping;  // the step's damping, relative to |B|

 public:
  // the Levenberg-Marquardt damping, relative to |B|: its start (and value
  // after a step that did not reduce |G|) and its least
  static constexpr double kLmDamping = 0.05, kLmDampingMin = 1e-3;
};

}  // namespace egm::march
