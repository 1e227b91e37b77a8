// The nominal balance from the tool (egm/face_load.hpp): the face's
// hydrostatic load at a uniform 3 um gap over a pitch, per Pa of delivery
// pressure, against the derivation designs/README.md documents (done outside
// the command line when the designs were written: Case 1B 596 mm^2 at
// (15.00, -6.47) mm, Case 1A 963 mm^2 at (19.50, -8.35) mm, both at 0.5 p_ref
// and 1000 rpm). Measured: 1B 595.79 mm^2 at (14.995, -6.508), 1A 962.53 mm^2
// at (19.500, -8.400); bounds at about 3x the differences.
#include <gtest/gtest.h>

#include <cstdio>

#include "egm/design_io.hpp"
#include "egm/face_load.hpp"
#include "test_support.hpp"

using namespace egm;

namespace {

OperatingCondition at_bar(double bar) {
  OperatingCondition op;
  op.outlet_pressure_pa = kAtmosphere_Pa + bar * 1e5;
  op.speed_rad_per_s = 1000 * kPi / 30;
  return op;
}

}  // namespace

TEST(FaceLoad, HydrostaticLoadReproducesTheDocumentedNominalBalance) {
  const struct {
    const char* design;
    double bar, area_mm2, x_mm, y_mm;
  } cases[] = {{"case1b", 100, 596, 15.00, -6.47}, {"case1a", 150, 963, 19.50, -8.35}};
  for (const auto& c : cases) {
    const Design d = load_design(egm_test::kSrc + "/designs/" + c.design + ".toml");
    const FaceLoad f = hydrostatic_face_load(d, at_bar(c.bar), 3e-6, 8);
    ASSERT_TRUE(f.ok) << f.message;
    std::printf("  %s: %.2f mm^2 at (%.3f, %.3f) mm; over the pitch %.2f .. %.2f\n", c.design,
                f.equivalent_area_m2 * 1e6, f.centre_m.x * 1e3, f.centre_m.y * 1e3, f.min_area_m2 * 1e6,
                f.max_area_m2 * 1e6);
    EXPECT_NEAR(f.equivalent_area_m2 * 1e6 / c.area_mm2, 1.0, 1e-3) << c.design;
    EXPECT_NEAR(f.centre_m.x * 1e3, c.x_mm, 0.02) << c.design;
    EXPECT_NEAR(f.centre_m.y * 1e3, c.y_mm, 0.15) << c.design;
    // the load hardly varies over a pitch (the tooth spaces' pressures move with the teeth)
    EXPECT_LT((f.max_area_m2 - f.min_area_m2) / f.equivalent_area_m2, 2e-3) << c.design;
  }
  EXPECT_FALSE(hydrostatic_face_load(load_design(egm_test::kSrc + "/designs/case1b.toml"), at_bar(0), 3e-6, 8).ok);
}
