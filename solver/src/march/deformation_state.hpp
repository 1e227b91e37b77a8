#pragma once
// The elastic deformation each step of the period carries (docs/model.md §9,
// §11): u per face and cell, moved inside each implicit step by Anderson
// acceleration of the fixed point u <- K p(u) (egm/ehd.hpp), with what is
// needed to go back when an update's evaluation fails.
#include <vector>

#include "balance/step_geometry.hpp"
#include "egm/ehd.hpp"
#include "march/march_types.hpp"

namespace egm::march {

template <int N>
class DeformationState {
 public:
  using Faces = FaceFields<N>;
  DeformationState(int steps, double relaxation);
  Faces& at(int step) { return u_[step]; }
  const Faces& at(int step) const { return u_[step]; }
  const std::vector<Faces>& all() const { return u_; }
  bool has(int step) const { return !u_[step][0].empty(); }
  // The relaxed fixed-point update u <- u + relax (u_new - u) (the settling);
  // returns max |u_new - u|.
  double relax_towards(int step, const Faces& u_new, double relax, bool apply);
  // The implicit step's update: Anderson acceleration of u <- u_new, the
  // deformation of the pressures evaluated at u (the map must be u's alone:
  // the step brings h to its equilibrium at the current u first).
  void accelerate(int step, const Faces& u_new);
  // Back to the deformation before the last update (the last one evaluated).
  void undo_update(int step);
  // After an update whose evaluation failed: half way back to the last
  // deformation that evaluated, the acceleration restarted from there;
  // false once there is nothing to go back to.
  bool retreat(int step);
  // A new iteration (an implicit step, a settling) starts its acceleration afresh.
  void reset_acceleration(int step);
  // Step `to`'s deformation from step `from`'s, turned with the gear (the
  // bushing's bending, bushing-fixed, dominates it). A film cell of `to`
  // whose turned source is not a film cell (a groove or outline edge has
  // moved across it) takes the nearest film cell of its row in `from`.
  // Does nothing without a deformation at `from`.
  void copy(int to, int from, StepGeometries& geometry);

 private:
  std::vector<Faces> u_;                          // per step of the period
  std::vector<AndersonAccelerator> history_;      // of the EHD update, per step
  std::vector<Faces> good_;                       // u before the last EHD update, per step
};

}  // namespace egm::march
