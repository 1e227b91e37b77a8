// Fluid property models (docs/model.md §3).
#include "egm/fluid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace {

using egm::Fluid;
using egm::FluidKind;

constexpr double kC = 273.15;           // K at 0 C
constexpr double kBar = 1e5;            // Pa
constexpr double kAtm = egm::kAtmosphere_Pa;

Fluid make(FluidKind kind) {
  Fluid f;
  f.kind = kind;
  return f;
}

double nu_cSt(const Fluid& f, double p, double T) {
  return f.viscosity_pa_s(p, T) / f.density_kg_per_m3(p, T) * 1e6;
}

// ---------------------------------------------------------------- names

TEST(FluidNames, RoundTripAndRejectUnknown) {
  for (FluidKind k : {FluidKind::IsoVG46, FluidKind::Water, FluidKind::JetA}) {
    const auto parsed = egm::from_name(egm::kFluids, egm::fluid_kind_name(k));
    ASSERT_TRUE(parsed.has_value());
    EXPECT_EQ(*parsed, k);
    EXPECT_NE(egm::joined_names(egm::kFluids).find(egm::fluid_kind_name(k)), std::string::npos);
  }
  EXPECT_EQ(egm::from_name(egm::kFluids, "iso_vg46"), FluidKind::IsoVG46);
  EXPECT_EQ(egm::from_name(egm::kFluids, "water"), FluidKind::Water);
  EXPECT_EQ(egm::from_name(egm::kFluids, "jet_a"), FluidKind::JetA);
  EXPECT_FALSE(egm::from_name(egm::kFluids, "ISO_VG46").has_value());
  EXPECT_FALSE(egm::from_name(egm::kFluids, "oil").has_value());
  EXPECT_FALSE(egm::from_name(egm::kFluids, "").has_value());
  EXPECT_FALSE(egm::from_name(egm::kFluids, "water ").has_value());
}

TEST(FluidState, InvalidStateThrows) {
  const Fluid oil = make(FluidKind::IsoVG46);
  EXPECT_THROW(oil.density_kg_per_m3(kAtm, 0.0), std::invalid_argument);
  EXPECT_THROW(oil.viscosity_pa_s(kAtm, -10.0), std::invalid_argument);
  EXPECT_THROW(oil.viscosity_pa_s(NAN, 300.0), std::invalid_argument);
  EXPECT_THROW(oil.compressibility_per_pa(kAtm, INFINITY), std::invalid_argument);
  // Water's Vogel law is singular at T = 140 K.
  EXPECT_THROW(make(FluidKind::Water).viscosity_pa_s(kAtm, 140.0), std::invalid_argument);
}

// ---------------------------------------------------------------- ISO VG46

// ISO 3448: VG 46 is 46 cSt (+-10 %) at 40 C. Purdue parameter set gives 45.5.
TEST(IsoVG46, KinematicViscosityAt40C) {
  constexpr double kRelTol = 0.03;  // of the nominal 46 cSt
  EXPECT_NEAR(nu_cSt(make(FluidKind::IsoVG46), kAtm, 40.0 + kC), 46.0, kRelTol * 46.0);
}

// Seed Ch. 4: 851 kg/m^3 and 0.026 Pa s at 50 C, 1 bar.
TEST(IsoVG46, SeedValuesAt50C) {
  constexpr double kRelTol = 0.03;  // of the seed's values
  const Fluid oil = make(FluidKind::IsoVG46);
  EXPECT_NEAR(oil.viscosity_pa_s(1.0 * kBar, 50.0 + kC), 0.026, kRelTol * 0.026);
  EXPECT_NEAR(oil.density_kg_per_m3(1.0 * kBar, 50.0 + kC), 851.0, kRelTol * 851.0);
}

// docs/model.md §3: Barus exp(2.475e-8 p_g) on kinematic viscosity; density
// factor (1 + 0.6e-9 p/(1 + 1.17e-9 p)). Checked at 200 bar gauge.
TEST(IsoVG46, PressureLawsMatchPurdueSet) {
  constexpr double kRelTol = 1e-12;  // of the closed-form factor (pure arithmetic)
  const Fluid oil = make(FluidKind::IsoVG46);
  const double T = 60.0 + kC, pg = 200.0 * kBar;
  const double rho_ratio = oil.density_kg_per_m3(kAtm + pg, T) / oil.density_kg_per_m3(kAtm, T);
  const double rho_expected = 1.0 + 0.6e-9 * pg / (1.0 + 1.17e-9 * pg);
  EXPECT_NEAR(rho_ratio, rho_expected, kRelTol * rho_expected);
  const double nu_ratio = nu_cSt(oil, kAtm + pg, T) / nu_cSt(oil, kAtm, T);
  EXPECT_NEAR(nu_ratio, std::exp(2.475e-8 * pg), kRelTol * std::exp(2.475e-8 * pg));
}

// ---------------------------------------------------------------- water

// IAPWS-95 / IAPWS 2008 viscosity values quoted in docs/model.md §3.
TEST(Water, IapwsValues) {
  constexpr double kRhoRelTol = 1e-3;  // of the IAPWS density (brief asks 0.1 %)
  constexpr double kMuRelTol = 1e-2;   // of the IAPWS viscosity (docs/model.md: 1 %)
  const Fluid w = make(FluidKind::Water);
  EXPECT_NEAR(w.density_kg_per_m3(1.0 * kBar, 30.0 + kC), 995.65, kRhoRelTol * 995.65);
  EXPECT_NEAR(w.density_kg_per_m3(1.0 * kBar, 50.0 + kC), 988.04, kRhoRelTol * 988.04);
  EXPECT_NEAR(w.density_kg_per_m3(200.0 * kBar, 30.0 + kC), 1004.34, kRhoRelTol * 1004.34);
  EXPECT_NEAR(w.viscosity_pa_s(1.0 * kBar, 30.0 + kC), 797.2e-6, kMuRelTol * 797.2e-6);
  EXPECT_NEAR(w.viscosity_pa_s(1.0 * kBar, 50.0 + kC), 546.5e-6, kMuRelTol * 546.5e-6);
  // Viscosity at 30 C, 200 bar: ~ unchanged from 1 bar (docs/model.md §3).
  EXPECT_NEAR(w.viscosity_pa_s(200.0 * kBar, 30.0 + kC), 797.2e-6, kMuRelTol * 797.2e-6);
}

// Isothermal compressibility of water at 25 C, 1 atm: 4.525e-10 1/Pa (Kell
// 1975; CRC Handbook 45.25e-6 1/bar), i.e. bulk modulus ~2.2 GPa.
TEST(Water, CompressibilityAt25C) {
  constexpr double kRelTol = 1e-3;  // of the tabulated value
  EXPECT_NEAR(make(FluidKind::Water).compressibility_per_pa(kAtm, 25.0 + kC), 4.525e-10,
              kRelTol * 4.525e-10);
}

// ---------------------------------------------------------------- Jet A

// ASTM D1655 / DEF STAN 91-091: density 775-840 kg/m^3 at 15 C; viscosity
// <= 8.0 mm^2/s at -20 C (typical ~4); ~1.1-1.3 mm^2/s near 40 C (docs/model.md §3).
TEST(JetA, WithinSpecificationRanges) {
  const Fluid jet = make(FluidKind::JetA);
  const double rho15 = jet.density_kg_per_m3(kAtm, 15.0 + kC);
  EXPECT_GE(rho15, 775.0);
  EXPECT_LE(rho15, 840.0);
  constexpr double kRhoRelTol = 1e-3;  // of the chosen 800 kg/m^3
  EXPECT_NEAR(rho15, 800.0, kRhoRelTol * 800.0);
  const double nu_m20 = nu_cSt(jet, kAtm, -20.0 + kC);
  EXPECT_LE(nu_m20, 8.0);
  constexpr double kNuRelTol = 0.05;  // of the typical value (Walther fits jet fuel to 5 %)
  EXPECT_NEAR(nu_m20, 4.0, kNuRelTol * 4.0);
  const double nu_40 = nu_cSt(jet, kAtm, 40.0 + kC);
  EXPECT_GE(nu_40, 1.1);
  EXPECT_LE(nu_40, 1.3);
  // Thermal expansion ~ -0.7 kg/m^3/K.
  const double drho_dT = jet.density_kg_per_m3(kAtm, 25.0 + kC) - jet.density_kg_per_m3(kAtm, 24.0 + kC);
  EXPECT_NEAR(drho_dT, -0.7, 0.05);  // kg/m^3/K, absolute
}

// ---------------------------------------------------------------- all fluids

class AllFluids : public ::testing::TestWithParam<FluidKind> {};

// Viscosity falls and density falls with T (water above its 4 C maximum);
// density rises with p; viscosity does not fall with p.
TEST_P(AllFluids, Monotonic) {
  const Fluid f = make(GetParam());
  for (double T = 10.0 + kC; T < 90.0 + kC; T += 5.0) {
    for (double p : {kAtm, 50.0 * kBar, 300.0 * kBar}) {
      EXPECT_LT(f.viscosity_pa_s(p, T + 5.0), f.viscosity_pa_s(p, T)) << "T=" << T << " p=" << p;
      EXPECT_LT(f.density_kg_per_m3(p, T + 5.0), f.density_kg_per_m3(p, T)) << "T=" << T;
      EXPECT_GT(f.density_kg_per_m3(p + 10.0 * kBar, T), f.density_kg_per_m3(p, T)) << "p=" << p;
      EXPECT_GE(f.viscosity_pa_s(p + 10.0 * kBar, T), f.viscosity_pa_s(p, T)) << "p=" << p;
    }
  }
}

// compressibility_per_pa == (1/rho) d rho/dp by central difference.
TEST_P(AllFluids, CompressibilityMatchesFiniteDifference) {
  constexpr double kRelTol = 1e-6;  // of the analytic compressibility
  constexpr double kDp = 1e4;       // Pa, central-difference step
  const Fluid f = make(GetParam());
  for (double T : {20.0 + kC, 50.0 + kC, 80.0 + kC}) {
    for (double p : {0.5 * kBar, kAtm, 10.0 * kBar, 100.0 * kBar, 350.0 * kBar}) {
      const double fd = (f.density_kg_per_m3(p + kDp, T) - f.density_kg_per_m3(p - kDp, T)) /
                        (2.0 * kDp * f.density_kg_per_m3(p, T));
      const double beta = f.compressibility_per_pa(p, T);
      EXPECT_GT(beta, 1e-10);  // 1/Pa: all three are liquids with K of order 1-3 GPa
      EXPECT_LT(beta, 1e-9);
      EXPECT_NEAR(beta, fd, kRelTol * beta) << "T=" << T << " p=" << p;
    }
  }
}

// Below vacuum (p_abs < 0) the laws are clipped: properties stay at their
// p_abs = 0 values and the compressibility is 0.
TEST_P(AllFluids, ClippedBelowVacuum) {
  const Fluid f = make(GetParam());
  const double T = 40.0 + kC;
  EXPECT_EQ(f.density_kg_per_m3(-0.5 * kBar, T), f.density_kg_per_m3(0.0, T));
  EXPECT_EQ(f.viscosity_pa_s(-0.5 * kBar, T), f.viscosity_pa_s(0.0, T));
  EXPECT_EQ(f.compressibility_per_pa(-0.5 * kBar, T), 0.0);
  EXPECT_LT(f.density_kg_per_m3(0.0, T), f.density_kg_per_m3(kAtm, T));
}

// The two-part form the film's output viscosity uses (the temperature part
// cached per temperature field) is the law itself, bit for bit, and the
// temperature part alone carries the temperature: the rest is linear in it.
TEST_P(AllFluids, ViscosityFromPartsIsTheLawBitForBit) {
  const Fluid f = make(GetParam());
  for (double T : {15.0 + kC, 40.0 + kC, 75.0 + kC}) {
    const double part = f.viscosity_temperature_part(T);
    for (double p : {-0.5 * kBar, 0.0, kAtm, 50.0 * kBar, 300.0 * kBar}) {
      const double rho = f.density_kg_per_m3(p, T);
      EXPECT_EQ(f.viscosity_from_parts(p, rho, part), f.viscosity_pa_s(p, T)) << "T=" << T << " p=" << p;
      EXPECT_DOUBLE_EQ(f.viscosity_from_parts(p, rho, 2 * part), 2 * f.viscosity_pa_s(p, T));
    }
  }
  EXPECT_THROW(f.viscosity_temperature_part(-1.0), std::invalid_argument);
  EXPECT_THROW(f.viscosity_from_parts(NAN, 850.0, 1e-5), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(Fluids, AllFluids,
                         ::testing::Values(FluidKind::IsoVG46, FluidKind::Water, FluidKind::JetA),
                         [](const auto& p) { return egm::fluid_kind_name(p.param); });

}  // namespace
