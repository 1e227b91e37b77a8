// The thermal problem of one gear's gap (egm/thermal.hpp, docs/model.md §10):
// the patches' inflow temperatures, the solids' bulk temperatures and the
// walls' conductances from the design.
#include <cmath>

#include "egm/thermal.hpp"

namespace egm {

ThermalProblem make_gap_thermal_problem(const Design& d, const OperatingCondition& op, const FilmProblem& pr,
                                        const FilmSolution& sol, const FilmOptions& fo,
                                        const std::vector<double>* contact_heat, const ThermalOptions& o) {
  ThermalProblem tp;
  tp.film = &pr;
  tp.solution = &sol;
  tp.flow_factors = fo.flow_factors;
  tp.h_floor_m = fo.h_floor_m;
  tp.h_floor_sigma_fraction = fo.h_floor_sigma_fraction;
  if (contact_heat) tp.contact_heat_w_per_m2 = *contact_heat;
  const double Tcase = op.case_temperature();
  tp.patch_temperature_k.assign(pr.patch_pressure_pa.size(), op.temperature_k);
  if (!tp.patch_temperature_k.empty()) tp.patch_temperature_k[0] = Tcase;  // GapGrid::kDrain
  tp.bushing_temperature_k = tp.gear_temperature_k = Tcase;
  tp.reference_temperature_k = op.temperature_k;
  const double Lb = std::isnan(o.bushing_conduction_length_m) ? d.bushing.thickness_m : o.bushing_conduction_length_m;
  const double Lg = std::isnan(o.gear_conduction_length_m) ? d.gears.module_m : o.gear_conduction_length_m;
  const double kb = d.bushing.materials.empty() ? 0.0 : d.bushing.materials.back().material.thermal_conductivity_w_per_mk;
  const double kg = d.gears.material.thermal_conductivity_w_per_mk;
  tp.bushing_conductance_w_per_m2k = Lb > 0 ? kb / Lb : 0.0;
  tp.gear_conductance_w_per_m2k = Lg > 0 ? kg / Lg : 0.0;
  return tp;
}

}  // namespace egm
