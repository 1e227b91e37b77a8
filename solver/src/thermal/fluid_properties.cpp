// The fluids' thermal properties (egm/thermal.hpp, docs/model.md §10).
#include "egm/thermal.hpp"

namespace egm {

// Thermal properties, held constant (their change over 20-150 C is ~10-20 %,
// below the uncertainty of the lumped solid law):
//  ISO VG46 mineral oil: c_p 1900 J/(kg K), k 0.13 W/(m K) (typical mineral
//    oil values near 50 C, e.g. Incropera Table A.8 engine oil 1.9-2.0 kJ/kg K, 0.14 W/m K);
//  water: 4180, 0.64 (IAPWS near 50 C);
//  Jet A: 2010, 0.115 (CRC jet fuel handbook, ~40 C).
double fluid_specific_heat_j_per_kgk(const Fluid& f) {
  switch (f.kind) {
    case FluidKind::IsoVG46: return 1900.0;
    case FluidKind::Water: return 4180.0;
    case FluidKind::JetA: return 2010.0;
    case FluidKind::Constant: return f.constant_specific_heat_j_per_kgk;
  }
  return 2000.0;
}

double fluid_thermal_conductivity_w_per_mk(const Fluid& f) {
  switch (f.kind) {
    case FluidKind::IsoVG46: return 0.13;
    case FluidKind::Water: return 0.64;
    case FluidKind::JetA: return 0.115;
    case FluidKind::Constant: return f.constant_thermal_conductivity_w_per_mk;
  }
  return 0.13;
}

}  // namespace egm
