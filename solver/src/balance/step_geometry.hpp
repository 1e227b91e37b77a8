#pragma once
// Everything at one step of the period that does not depend on the bushing's
// state (docs/model.md §1, §6, §11): both gears' gap grids and boundary
// pressures at the step's shaft angle, the rigid plane's modes on each cell,
// the gears' face shaping and its motion, and the load of the tooth spaces
// and grooves under the face. Built on first use, kept for the evaluation.
#include <array>
#include <memory>
#include <vector>

#include "balance/plane.hpp"
#include "egm/design.hpp"
#include "egm/evaluate.hpp"
#include "egm/gap.hpp"
#include "egm/gear.hpp"
#include "march/march_types.hpp"

namespace egm::march {

struct StepGeometry {
  double phi = 0;  // shaft angle at the end of the step (rad)
  std::array<std::shared_ptr<GapGrid>, 2> gg;
  std::array<BoundaryPressures, 2> bp;
  std::array<std::vector<std::vector<double>>, 2> modes;  // dh/dt per unit rate of h_k, per cell
  std::array<std::vector<double>, 2> shape_h, shape_dhdt;  // gear-face shaping and its motion
  std::array<std::vector<std::vector<double>>, 2> mode_b;  // asymmetric: dh_B/dt per unit rate of h_B (ones)
  Vec3 ext = Vec3::Zero();  // tooth spaces and grooves under the face: [F, sum F y, sum F x]
};

class StepGeometries {
 public:
  StepGeometries(const Design& d, const GearPair& pair, const OperatingCondition& op, const ModelOptions& o,
                 const Plane& plane, bool gap_b);
  // The step's geometry, built the first time it is asked for.
  const StepGeometry& at(int step);
  // The step's geometry as built so far (a step the march has evaluated).
  const StepGeometry& built(int step) const { return steps_[step]; }
  int steps() const { return static_cast<int>(steps_.size()); }
  // The gear-grid cells gear g turns through in `steps` march steps (signed
  // with its rotation): how far a bushing-fixed field moves in its frame.
  int turn_cells(int g, const StructuredGrid& G, int steps) const;

 private:
  const Design& d_;
  const GearPair& pair_;
  OperatingCondition op_;
  GridOptions grid_;
  Plane plane_;
  bool gap_b_;
  std::vector<StepGeometry> steps_;
};

// A per-cell field of the gear grid G turned by `shift` cells in eta.
void turned(const std::vector<double>& src, const StructuredGrid& G, int shift, std::vector<double>* dst);

// Loads of the face outside the film at a step: the tooth spaces (their
// pressure) and the grooves (theirs), [F, sum F y, sum F x].
Vec3 external_face_load(const Design& d, const GearPair& pair, const StepGeometry& sg, const OperatingCondition& op,
                        int grid_refine);

}  // namespace egm::march
