// EHD coupling in the fixed-gap evaluation (issue 6): h = h_rigid + h_shape +
// u(p) iterated to a fixed point with the FE influence matrices.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>

#include "egm/design_io.hpp"
#include "egm/ehd.hpp"
#include "egm/fixed_gap.hpp"

using namespace egm;

TEST(Ehd, FixedGapCouplingConvergesAndMovesTheFilm) {
  const Design d = load_design(std::string(EGM_SOURCE_DIR) + "/designs/case1b.toml");
  StructureOptions so;  // coarse, for the test's run time
  so.element_size_m = 2e-3;
  so.layers = 3;
  so.cache_dir = (std::filesystem::temp_directory_path() / "egm_ehd_test_cache").string();
  auto model = std::make_shared<DeformationModel>(d, so);
  ASSERT_TRUE(model->ok()) << model->report();
  OperatingCondition op;
  op.outlet_pressure_pa = kAtmosphere_Pa + 100e5;
  op.speed_rad_per_s = 1000 * kPi / 30;
  BushingState s;
  s.h0_m = 3e-6; s.h1_m = 5e-6; s.h2_m = 4e-6;
  FixedGapOptions rigid, ehd;
  rigid.film.cavitation = ehd.film.cavitation = CavitationModel::None;
  ehd.deformation = model;
  const FixedGapResult a = evaluate_fixed_gap(d, op, s, 0.05, rigid);
  const FixedGapResult b = evaluate_fixed_gap(d, op, s, 0.05, ehd);
  ASSERT_TRUE(a.ok) << a.message;
  ASSERT_TRUE(b.ok) << b.message;
  EXPECT_TRUE(b.ehd_converged);
  EXPECT_GT(b.ehd_iterations, 1);
  // a deformation of the order of the gap itself at 100 bar (seed §2.2.5)
  EXPECT_GT(b.max_deformation_m - b.min_deformation_m, 0.1e-6);
  EXPECT_LT(b.max_deformation_m - b.min_deformation_m, 50e-6);
  // the converged film thickness is the rigid one plus the deformation of
  // the converged pressures (fixed point to its tolerance)
  std::array<std::vector<double>, 2> u;
  model->displacement(d, GearPair(d.gears), {b.gears[0].gap.get(), b.gears[1].gap.get()},
                      {&b.gears[0].film.p_pa, &b.gears[1].film.p_pa}, op, u);
  double worst = 0;
  for (int g = 0; g < 2; ++g)
    for (std::size_t c = 0; c < u[g].size(); ++c)
      if (b.gears[g].problem.cell_patch[c] == kFilmCell)
        worst = std::max(worst, std::abs(b.gears[g].problem.h_m[c] - a.gears[g].problem.h_m[c] - u[g][c]));
  EXPECT_LT(worst, 10 * ehd.ehd_tolerance_m);
  // the deformation changes what the film does
  EXPECT_GT(std::abs(b.film_force_n / a.film_force_n - 1), 1e-3);
}

// Seed §7.3: Case 2's floating block with a lead-bronze face on an aluminium
// body (designs/case2.toml) against a block of lead bronze throughout
// (designs/case2_lead_bronze.toml), at the seed's condition (0.2 p_ref out,
// 0.037 p_ref in, 0.55 n_ref) and one fixed gap: the softer aluminium body
// deforms more, and the spatial pattern stays the same (it comes from the
// LP-side support) -- the seed's two findings there. Compared with: the
// single-material field (larger range; correlation of the two fields).
TEST(Ehd, MultiMaterialBlockDeformsMoreWithTheSamePattern) {
  StructureOptions so;  // coarse, for the test's run time
  so.element_size_m = 2e-3;
  so.layers = 3;
  so.cache_dir = (std::filesystem::temp_directory_path() / "egm_ehd_test_cache").string();
  OperatingCondition op;
  op.outlet_pressure_pa = kAtmosphere_Pa + 41.4e5;
  op.inlet_pressure_pa = kAtmosphere_Pa + 7.66e5;
  op.speed_rad_per_s = 5500 * kPi / 30;
  BushingState s;
  s.h0_m = 6e-6; s.h1_m = 2e-6; s.h2_m = 4e-6;
  FixedGapOptions o;
  o.film.cavitation = CavitationModel::None;
  std::array<FixedGapResult, 2> r;
  int k = 0;
  for (const char* name : {"case2", "case2_lead_bronze"}) {
    const Design d = load_design(std::string(EGM_SOURCE_DIR) + "/designs/" + name + ".toml");
    o.deformation = std::make_shared<DeformationModel>(d, so);
    ASSERT_TRUE(o.deformation->ok()) << o.deformation->report();
    r[k] = evaluate_fixed_gap(d, op, s, 0.0, o);
    ASSERT_TRUE(r[k].ok) << name << ": " << r[k].message;
    ASSERT_TRUE(r[k].ehd_converged) << name;
    ++k;
  }
  // the rigid film (the same for both: only the block's material differs)
  const Design d2 = load_design(std::string(EGM_SOURCE_DIR) + "/designs/case2.toml");
  FixedGapOptions ro = o;
  ro.deformation = nullptr;
  const FixedGapResult rigid = evaluate_fixed_gap(d2, op, s, 0.0, ro);
  ASSERT_TRUE(rigid.ok) << rigid.message;
  const double multi = r[0].max_deformation_m - r[0].min_deformation_m;
  const double single = r[1].max_deformation_m - r[1].min_deformation_m;
  // correlation of the deformation fields h - h_rigid over the film cells
  double sxy = 0, sxx = 0, syy = 0, sx = 0, sy = 0, n = 0;
  for (int g = 0; g < 2; ++g)
    for (std::size_t c = 0; c < r[0].gears[g].problem.h_m.size(); ++c) {
      if (r[0].gears[g].problem.cell_patch[c] != kFilmCell) continue;
      const double h0 = rigid.gears[g].problem.h_m[c];
      const double x = r[0].gears[g].problem.h_m[c] - h0, y = r[1].gears[g].problem.h_m[c] - h0;
      sx += x; sy += y; sxx += x * x; syy += y * y; sxy += x * y; n += 1;
    }
  const double corr = (sxy - sx * sy / n) / std::sqrt((sxx - sx * sx / n) * (syy - sy * sy / n));
  std::printf("  deformation range: lead bronze on aluminium %.3f um, lead bronze %.3f um (x %.3f); "
              "correlation of the deformation fields %.4f\n", multi * 1e6, single * 1e6, multi / single, corr);
  // measured x 1.309, correlation 0.99993: the same pattern, larger (the
  // seed's qualitative finding; our numbers pinned at what they are)
  EXPECT_NEAR(multi / single, 1.309, 0.02);
  EXPECT_GT(corr, 0.9995);
}

// The solid bearing of an asymmetric machine (issue 10): the bushing's body
// held over its whole back (pressed on its cover). Under a uniform face
// pressure p a prismatic column held in z at its back and free at its sides
// is in uniaxial stress, u = p sum(t_i / E_i) over its layers: Case 2's
// 28 mm aluminium body (71 GPa) and 2 mm lead-bronze face (95 GPa) give
// 0.4154 um per MPa (the bores run through: still prismatic). The layers'
// different Poisson ratios (0.33, 0.34) add a small bonded-interface
// constraint, hence 1 % on the mean and 3 % per panel. Compared with: this
// closed form.
TEST(Ehd, SolidBearingCompressesAsAColumnUnderUniformPressure) {
  const Design d = load_design(std::string(EGM_SOURCE_DIR) + "/designs/case2_asymmetric.toml");
  ASSERT_TRUE(d.asymmetric());
  StructureOptions so;  // coarse, for the test's run time
  so.element_size_m = 2e-3;
  so.layers = 3;
  so.cache_dir = (std::filesystem::temp_directory_path() / "egm_ehd_test_cache").string();
  const DeformationModel model(d, so);
  ASSERT_TRUE(model.ok()) << model.report();
  const BushingInfluence* solid = model.solid_bearing();
  ASSERT_NE(solid, nullptr);
  const double expected = 1e6 * (28e-3 / 71e9 + 2e-3 / 95e9);
  const Eigen::VectorXd u = solid->K_face * Eigen::VectorXd::Constant(solid->K_face.cols(), 1e6);
  double mean = 0, area = 0;
  for (int k = 0; k < solid->face.panels(); ++k) {
    mean += u[k] * solid->face.area_m2[k];
    area += solid->face.area_m2[k];
    EXPECT_NEAR(u[k], expected, 0.03 * expected) << "panel " << k;
  }
  EXPECT_NEAR(mean / area, expected, 0.01 * expected);
  // the floating block (LP-side support) bends instead: far from a column
  const Eigen::VectorXd ua = model.bushing().K_face * Eigen::VectorXd::Constant(model.bushing().K_face.cols(), 1e6);
  EXPECT_GT(ua.maxCoeff(), 3 * expected);
  // a symmetric machine has no solid bearing
  const Design sym = load_design(std::string(EGM_SOURCE_DIR) + "/designs/case2.toml");
  ASSERT_FALSE(sym.asymmetric());
  EXPECT_EQ(DeformationModel(sym, so).solid_bearing(), nullptr);
}
