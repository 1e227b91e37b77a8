// Fluid property models (docs/model.md §3).
//
// Every law takes the ABSOLUTE pressure p (Pa) and temperature T (K) and works
// with the gauge pressure p_g = p - 1 atm, clipped at p_g >= -1 atm (absolute
// pressure >= 0): below vacuum the properties stay at their p = 0 values and
// the compressibility is 0, consistent with the clipped law.
#include "egm/fluid.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace egm {
namespace {

// ---------------------------------------------------------------------------
// ISO VG46 mineral oil: Purdue group parameter set (docs/model.md §3).
//   nu   = 10^(10^(A - B log10 T_K)) cSt            (Walther form as published,
//          without the usual +0.7 offset: the constants were fitted to this form)
//   mu   = rho nu exp(alpha p_g)                     (Barus)
//   rho  = (r0 + r1 T_K) (1 + a p_g / (1 + b p_g))
// Gives 45.5 cSt at 40 C (nominal 46) and 0.0259 Pa s, 841.7 kg/m^3 at 50 C
// (seed Ch. 4: 0.026 Pa s, 851 kg/m^3).
constexpr double kOilWaltherA = 8.800722708;
constexpr double kOilWaltherB = 3.438322049;
constexpr double kOilBarusAlpha_per_Pa = 2.475e-8;
constexpr double kOilRho0_kg_per_m3 = 956.0192;
constexpr double kOilRhoSlope_kg_per_m3K = -0.35389;
constexpr double kOilRhoA_per_Pa = 0.6e-9;
constexpr double kOilRhoB_per_Pa = 1.17e-9;

// ---------------------------------------------------------------------------
// Water.
// Viscosity (docs/model.md §3, Vogel form): mu = A 10^(B / (T_K - C)), no
// pressure dependence (IAPWS: < 0.5 % change up to 200 bar at 30 C).
// 797.2 uPa s at 30 C (IAPWS 797.2), 544.2 uPa s at 50 C (IAPWS 546.5, -0.4 %).
constexpr double kWaterMuA_Pa_s = 2.414e-5;
constexpr double kWaterMuB_K = 247.8;
constexpr double kWaterMuC_K = 140.0;
// Density at 1 atm: Kell (1975), J. Chem. Eng. Data 20(1) 97-105, Eq. for
// rho(t) at 1 atm, t in C, 0-150 C. Reproduces IAPWS-95 to ~0.01 kg/m^3:
// 998.20 (20 C), 995.647 (30 C), 988.036 (50 C), 977.77 (70 C).
constexpr double kKellRho[6] = {999.83952, 16.945176, -7.9870401e-3,
                                -46.170461e-6, 105.56302e-9, -280.54253e-12};
constexpr double kKellRhoDen = 16.879850e-3;
// Isothermal compressibility at 1 atm, Kell (1975), in 1e-6 / bar; 0-100 C.
// 4.477e-10 1/Pa at 30 C (bulk modulus 2.23 GPa), minimum near 46 C.
constexpr double kKellKappa[6] = {50.88496, 0.6163813, 1.459187e-3,
                                  20.08438e-6, -58.47727e-9, 410.4110e-12};
constexpr double kKellKappaDen = 19.67348e-3;
// Pressure dependence: Murnaghan, rho = rho0 (1 + K' p_g / K0)^(1/K'), with
// K0 = 1/kappa0(T) and K' = dK/dp = 6 (water near ambient, K' ~ 5.5-7).
// 30 C, 20 MPa: 1004.33 kg/m^3 (IAPWS-95 1004.34).
constexpr double kWaterKPrime = 6.0;

// ---------------------------------------------------------------------------
// Jet A / Jet A-1 (chosen values; docs/model.md §3 asks they be recorded):
//   rho0(T) = 800 kg/m^3 at 15 C, d rho/dT = -0.7 kg/m^3/K (typical kerosene;
//             ASTM D1655 range 775-840 kg/m^3 at 15 C).
//   rho     = rho0(T) (1 + p_g / K), K = 1.3 GPa (tangent modulus K + p_g).
//   Walther (ASTM D341): log10(log10(nu_cSt + 0.7)) = A - B log10 T_K, fitted
//             through 4.0 mm^2/s at -20 C and 1.2 mm^2/s at 40 C:
//             A = 9.771736425, B = 4.137636359. Gives 8.1 at -40 C, 1.77 at
//             15 C, 0.66 at 100 C (mm^2/s).
//   Barus alpha = 1.0e-8 1/Pa: an assumed order of magnitude for light
//             hydrocarbons (no value in docs/model.md); +3 % viscosity at 30 bar.
constexpr double kJetRho15_kg_per_m3 = 800.0;
constexpr double kJetT15_K = 288.15;
constexpr double kJetRhoSlope_kg_per_m3K = -0.7;
constexpr double kJetBulkModulus_Pa = 1.3e9;
constexpr double kJetWaltherA = 9.771736425335444;
constexpr double kJetWaltherB = 4.137636358738442;
constexpr double kJetBarusAlpha_per_Pa = 1.0e-8;

constexpr double kCelsiusOffset_K = 273.15;

// Gauge pressure, clipped at -1 atm (absolute >= 0).
double gauge_pressure(double p_abs_pa) {
  return std::fmax(p_abs_pa - kAtmosphere_Pa, -kAtmosphere_Pa);
}
bool is_clipped(double p_abs_pa) { return p_abs_pa - kAtmosphere_Pa <= -kAtmosphere_Pa; }

[[noreturn]] __attribute__((noinline, cold)) void throw_invalid_state(double p_abs_pa, double T_K, const char* what) {
  std::ostringstream msg;
  msg << "egm::Fluid::" << what << ": invalid state p = " << p_abs_pa
      << " Pa, T = " << T_K << " K (need finite p and T > 0 K)";
  throw std::invalid_argument(msg.str());
}
// (inline: the laws are called per cell and Newton iteration; the message
// is built out of line)
inline void check_state(double p_abs_pa, double T_K, const char* what) {
  if (!std::isfinite(p_abs_pa) || !std::isfinite(T_K) || !(T_K > 0.0)) [[unlikely]]
    throw_invalid_state(p_abs_pa, T_K, what);
}

// Walther/ASTM D341 kinematic viscosity in m^2/s; `offset_cSt` is 0.7 for the
// standard form, 0 for the Purdue oil constants.
double walther_nu_m2_per_s(double A, double B, double offset_cSt, double T_K) {
  const double nu_cSt = std::pow(10.0, std::pow(10.0, A - B * std::log10(T_K))) - offset_cSt;
  return nu_cSt * 1e-6;
}

template <std::size_t N>
double poly(const double (&c)[N], double x) {
  double s = 0.0;
  for (std::size_t i = N; i-- > 0;) s = s * x + c[i];
  return s;
}

double water_rho0(double T_K) {
  const double t = T_K - kCelsiusOffset_K;
  return poly(kKellRho, t) / (1.0 + kKellRhoDen * t);
}
double water_kappa0_per_pa(double T_K) {
  const double t = T_K - kCelsiusOffset_K;
  return poly(kKellKappa, t) / (1.0 + kKellKappaDen * t) * 1e-11;  // 1e-6/bar -> 1/Pa
}

double oil_rho0(double T_K) { return kOilRho0_kg_per_m3 + kOilRhoSlope_kg_per_m3K * T_K; }
double jet_rho0(double T_K) {
  return kJetRho15_kg_per_m3 + kJetRhoSlope_kg_per_m3K * (T_K - kJetT15_K);
}

}  // namespace

double Fluid::density_kg_per_m3(double p_abs_pa, double T_K) const {
  check_state(p_abs_pa, T_K, "density_kg_per_m3");
  const double pg = gauge_pressure(p_abs_pa);
  switch (kind) {
    case FluidKind::IsoVG46:
      return oil_rho0(T_K) * (1.0 + kOilRhoA_per_Pa * pg / (1.0 + kOilRhoB_per_Pa * pg));
    case FluidKind::Water: {
      const double K0 = 1.0 / water_kappa0_per_pa(T_K);
      return water_rho0(T_K) * std::pow(1.0 + kWaterKPrime * pg / K0, 1.0 / kWaterKPrime);
    }
    case FluidKind::JetA:
      return jet_rho0(T_K) * (1.0 + pg / kJetBulkModulus_Pa);
    case FluidKind::Constant:
      if (!std::isfinite(constant_bulk_modulus_pa)) return constant_density_kg_per_m3;
      return constant_density_kg_per_m3 *
             std::exp((std::max(p_abs_pa, 0.0) - constant_reference_pressure_pa) / constant_bulk_modulus_pa);
  }
  throw std::logic_error("egm::Fluid::density_kg_per_m3: unknown FluidKind");
}

double Fluid::viscosity_temperature_part(double T_K) const {
  check_state(kAtmosphere_Pa, T_K, "viscosity_temperature_part");
  switch (kind) {
    case FluidKind::IsoVG46: return walther_nu_m2_per_s(kOilWaltherA, kOilWaltherB, 0.0, T_K);  // nu, m^2/s
    case FluidKind::Water:
      if (!(T_K > kWaterMuC_K)) {
        std::ostringstream msg;
        msg << "egm::Fluid::viscosity_pa_s: water law needs T > " << kWaterMuC_K
            << " K, got " << T_K << " K";
        throw std::invalid_argument(msg.str());
      }
      return kWaterMuA_Pa_s * std::pow(10.0, kWaterMuB_K / (T_K - kWaterMuC_K));  // mu itself (no pressure term)
    case FluidKind::JetA: return walther_nu_m2_per_s(kJetWaltherA, kJetWaltherB, 0.7, T_K);  // nu, m^2/s
    case FluidKind::Constant: return constant_viscosity_pa_s;
  }
  throw std::logic_error("egm::Fluid::viscosity_temperature_part: unknown FluidKind");
}

double Fluid::viscosity_from_parts(double p_abs_pa, double rho_kg_per_m3, double temperature_part) const {
  if (!std::isfinite(p_abs_pa)) [[unlikely]]
    throw_invalid_state(p_abs_pa, std::numeric_limits<double>::quiet_NaN(), "viscosity_from_parts");
  switch (kind) {
    case FluidKind::IsoVG46:  // mu = rho nu(T) exp(alpha p_g) (Barus)
      return rho_kg_per_m3 * temperature_part * std::exp(kOilBarusAlpha_per_Pa * gauge_pressure(p_abs_pa));
    case FluidKind::JetA:
      return rho_kg_per_m3 * temperature_part * std::exp(kJetBarusAlpha_per_Pa * gauge_pressure(p_abs_pa));
    case FluidKind::Water:
    case FluidKind::Constant: return temperature_part;
  }
  throw std::logic_error("egm::Fluid::viscosity_from_parts: unknown FluidKind");
}

double Fluid::viscosity_pa_s(double p_abs_pa, double T_K) const {
  check_state(p_abs_pa, T_K, "viscosity_pa_s");
  const double part = viscosity_temperature_part(T_K);
  const bool needs_density = kind == FluidKind::IsoVG46 || kind == FluidKind::JetA;
  return viscosity_from_parts(p_abs_pa, needs_density ? density_kg_per_m3(p_abs_pa, T_K) : 0.0, part);
}

double Fluid::compressibility_per_pa(double p_abs_pa, double T_K) const {
  check_state(p_abs_pa, T_K, "compressibility_per_pa");
  if (is_clipped(p_abs_pa)) return 0.0;  // the clipped law is flat in p
  const double pg = gauge_pressure(p_abs_pa);
  switch (kind) {
    case FluidKind::IsoVG46: {
      // rho = rho0 (1 + a p/(1 + b p)) -> (1/rho) drho/dp = a / ((1 + b p)(1 + (a + b) p))
      const double a = kOilRhoA_per_Pa, b = kOilRhoB_per_Pa;
      return a / ((1.0 + b * pg) * (1.0 + (a + b) * pg));
    }
    case FluidKind::Water: {
      // rho = rho0 (1 + K' kappa0 p)^(1/K') -> (1/rho) drho/dp = kappa0 / (1 + K' kappa0 p)
      const double kappa0 = water_kappa0_per_pa(T_K);
      return kappa0 / (1.0 + kWaterKPrime * kappa0 * pg);
    }
    case FluidKind::JetA:
      // rho = rho0 (1 + p/K) -> 1/(K + p)
      return 1.0 / (kJetBulkModulus_Pa + pg);
    case FluidKind::Constant:
      return std::isfinite(constant_bulk_modulus_pa) ? 1.0 / constant_bulk_modulus_pa : 0.0;
  }
  throw std::logic_error("egm::Fluid::compressibility_per_pa: unknown FluidKind");
}

}  // namespace egm
