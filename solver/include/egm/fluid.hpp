#pragma once
// Fluid property models (docs/model.md §3). All pressures are ABSOLUTE in Pa,
// temperatures in K; the laws use the gauge pressure p - kAtmosphere_Pa.
#include <limits>
#include <optional>
#include <string>
#include <string_view>

#include "egm/names.hpp"

namespace egm {

inline constexpr double kAtmosphere_Pa = 101325.0;

// Constant: incompressible, isoviscous (verification problems only; not
// selectable in design files).
enum class FluidKind { IsoVG46, Water, JetA, Constant };

// The fluids a design file may name (the constant fluid is not one of them).
inline constexpr std::array<Named<FluidKind>, 3> kFluids{
    {{"iso_vg46", FluidKind::IsoVG46}, {"water", FluidKind::Water}, {"jet_a", FluidKind::JetA}}};
inline std::string fluid_kind_name(FluidKind kind) {
  return kind == FluidKind::Constant ? "constant" : std::string(name_of(kFluids, kind));
}

// A fluid: density and viscosity as functions of (p, T), and its cavitation
// (saturation) pressure. Cheap to copy.
struct Fluid {
  FluidKind kind = FluidKind::IsoVG46;
  double cavitation_pressure_pa = 0.3e5;  // absolute; an input of the design
  double constant_density_kg_per_m3 = 850;  // FluidKind::Constant only
  double constant_viscosity_pa_s = 0.026;   // FluidKind::Constant only
  double constant_specific_heat_j_per_kgk = 2000;      // FluidKind::Constant only (energy equation)
  double constant_thermal_conductivity_w_per_mk = 0.13;  // FluidKind::Constant only
  // FluidKind::Constant only: with a finite bulk modulus beta the density is
  // rho = rho_0 exp((p - p_0) / beta) (the compressible law of the 1-D
  // cavitation benchmarks, Almqvist et al. 2014); infinite = incompressible.
  double constant_bulk_modulus_pa = std::numeric_limits<double>::infinity();
  double constant_reference_pressure_pa = 0;  // p_0, absolute

  static Fluid constant(double rho_kg_per_m3, double mu_pa_s) {
    Fluid f;
    f.kind = FluidKind::Constant;
    f.constant_density_kg_per_m3 = rho_kg_per_m3;
    f.constant_viscosity_pa_s = mu_pa_s;
    f.cavitation_pressure_pa = 0;
    return f;
  }

  double density_kg_per_m3(double p_abs_pa, double T_K) const;
  double viscosity_pa_s(double p_abs_pa, double T_K) const;
  // The viscosity law in two parts, for callers that evaluate it at many
  // pressures on a temperature field that holds still (the film's output
  // viscosity, once per solve and cell): the temperature part is the dear
  // one (the Walther law's double power). Bit for bit,
  //   viscosity_pa_s(p, T) == viscosity_from_parts(p, density_kg_per_m3(p, T),
  //                                                viscosity_temperature_part(T)).
  double viscosity_temperature_part(double T_K) const;
  double viscosity_from_parts(double p_abs_pa, double rho_kg_per_m3, double temperature_part) const;
  // Isothermal compressibility (1/rho) d rho/dp at (p, T), 1/Pa.
  double compressibility_per_pa(double p_abs_pa, double T_K) const;
};

}  // namespace egm
