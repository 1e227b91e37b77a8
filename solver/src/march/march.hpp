#pragma once
// Everything one evaluation's march holds (docs/model.md §11-§12), each
// part owning one state: the steps' geometry, the JFO warm starts, the
// elastic deformation, the film temperatures and the thermal shape of every
// step of the period, the bushing's balance, and the step evaluator that
// brings them together.
#include <string>

#include "balance/bushing_balance.hpp"
#include "balance/plane.hpp"
#include "balance/step_evaluator.hpp"
#include "balance/step_geometry.hpp"
#include "egm/evaluate.hpp"
#include "march/deformation_state.hpp"
#include "march/thermal_shape.hpp"
#include "march/thermal_state.hpp"
#include "march/warm_starts.hpp"

namespace egm::march {

// The options the march runs with: with elastic deformation the JFO's exact
// responses made the march slower (Case 1B 200 bar 2000 rpm isothermal: 1975
// film solves against 1352, the same metrics; the period map's residual
// stalled near its noise), and with the settling's changes it could land on
// the bushing's other equilibrium: the elastic march keeps the full-film
// responses.
ModelOptions march_options(const ModelOptions& o);

template <int N>
struct March {
  March(const Design& d, const OperatingCondition& op, const ModelOptions& o);
  // What the steps carry from one period to the next (MarchState), and back
  // for a restart ("" if it fits this march, else why not).
  void export_fields(MarchState* st) const;
  std::string import_fields(const MarchState& st);

  const Design& d;
  OperatingCondition op;
  ModelOptions o;
  GearPair pair;
  Plane plane;
  int nsteps;
  double period_s, dt;  // a tooth period and a step (s)
  StepGeometries geometry;
  WarmStarts warm;
  DeformationState<N> deformation;
  ThermalState<N> thermal;
  ThermalShape<N> shape;
  BushingBalance<N> balance;
  StepEvaluator<N> steps;
};

}  // namespace egm::march
