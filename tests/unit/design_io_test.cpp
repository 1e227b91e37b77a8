// Design files: the four reference machines load; each kind of bad input gives
// a one-line error naming the file, the line, the key and what was expected,
// and the command line exits with code 2 without running anything.
#include <gtest/gtest.h>

#include "test_support.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "egm/design_io.hpp"
#include "egm/gear.hpp"

namespace fs = std::filesystem;
using egm::InputError;

namespace {

const std::string kDesigns = std::string(EGM_SOURCE_DIR) + "/designs/";

// designs/case1b.toml with one textual replacement, in a scratch file.
std::string variant(const std::string& name, const std::string& from, const std::string& to) {
  return egm_test::design_variant("case1b", "egm_design_io_test", name, from, to);
}
using egm_test::line_of;
std::string error_of(const std::string& path) { return egm_test::design_error(path); }





}  // namespace

TEST(DesignIo, FourReferenceMachinesLoad) {
  for (const char* c : {"case1a", "case1b", "case2", "case3"}) {
    SCOPED_TRACE(c);
    const egm::Design d = egm::load_design(kDesigns + c + ".toml");
    EXPECT_FALSE(d.name.empty());
    EXPECT_GE(d.bushing.grooves.size(), 2u);
    EXPECT_GT(d.bushing.balance.hp_area_m2, 0);
    EXPECT_EQ(d.interfaces, 2);
  }
  const egm::Design d = egm::load_design(kDesigns + "case1b.toml");
  // Units converted once on reading (SI inside).
  EXPECT_DOUBLE_EQ(d.gears.module_m, 2.5e-3);
  EXPECT_DOUBLE_EQ(d.gears.face_width_m, 23.2e-3);
  EXPECT_NEAR(d.gears.pressure_angle_rad, 20.0 * egm::kPi / 180, 1e-15);
  EXPECT_DOUBLE_EQ(d.gears.roughness_rq_m, 0.3e-6);
  EXPECT_DOUBLE_EQ(d.bushing.balance.hp_area_m2, 615e-6);
  EXPECT_DOUBLE_EQ(d.fluid.cavitation_pressure_pa, 0.3e5);
  EXPECT_EQ(d.fluid.kind, egm::FluidKind::IsoVG46);
  const egm::Design d2 = egm::load_design(kDesigns + "case2.toml");
  EXPECT_EQ(d2.bushing.type, egm::BushingType::BearingBlock);
  ASSERT_EQ(d2.bushing.materials.size(), 2u);  // lead-bronze face on an aluminium body
  EXPECT_EQ(d2.bushing.materials[1].region, "face");
  EXPECT_EQ(egm::load_design(kDesigns + "case3.toml").fluid.kind, egm::FluidKind::Water);
}

TEST(DesignIo, UnknownKeyNamesFileLineKeyAndValidKeys) {
  const auto p = variant("unknown", "teeth = 12", "teeth = 12\nmodul_mm = 2.5");
  const std::string e = error_of(p);
  EXPECT_NE(e.find(p + ":" + std::to_string(line_of(p, "modul_mm"))), std::string::npos) << e;
  EXPECT_NE(e.find("gears.modul_mm: unknown key"), std::string::npos) << e;
  EXPECT_NE(e.find("module_mm"), std::string::npos) << "lists the valid keys: " << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << "one line";
}

TEST(DesignIo, WrongType) {
  const auto p = variant("wrongtype", "teeth = 12", "teeth = \"twelve\"");
  const std::string e = error_of(p);
  EXPECT_NE(e.find(p + ":" + std::to_string(line_of(p, "twelve")) + ": gears.teeth"), std::string::npos) << e;
  EXPECT_NE(e.find("expected an integer"), std::string::npos) << e;
  EXPECT_NE(e.find("got a string"), std::string::npos) << e;
}

TEST(DesignIo, MissingRequiredKey) {
  const auto p = variant("missing", "face_width_mm = 23.2", "");
  const std::string e = error_of(p);
  EXPECT_NE(e.find(p + ":"), std::string::npos) << e;
  EXPECT_NE(e.find("gears.face_width_mm: missing required key"), std::string::npos) << e;
  EXPECT_NE(e.find("face width in mm"), std::string::npos) << e;
}

TEST(DesignIo, NegativeModuleIsOutOfRange) {
  const auto p = variant("negmodule", "module_mm = 2.5", "module_mm = -2.5");
  const std::string e = error_of(p);
  EXPECT_NE(e.find(p + ":" + std::to_string(line_of(p, "module_mm")) + ": gears.module_mm"), std::string::npos) << e;
  EXPECT_NE(e.find("expected a number in (0, 50]"), std::string::npos) << e;
  EXPECT_NE(e.find("got -2.5"), std::string::npos) << e;
}

TEST(DesignIo, GrooveOutsideBushing) {
  const auto p = variant("groove", "[[12.5, -3.32], [17.5, -3.32], [17.5, -12.5], [12.5, -12.5]]",
                         "[[12.5, -3.32], [17.5, -3.32], [17.5, -30.0], [12.5, -12.5]]");
  const std::string e = error_of(p);
  EXPECT_NE(e.find("bushing.grooves[1].polygon_mm"), std::string::npos) << e;
  EXPECT_NE(e.find("(17.5, -30) mm lies outside the bushing outline"), std::string::npos) << e;
  EXPECT_NE(e.find(":" + std::to_string(line_of(p, "-30.0"))), std::string::npos) << e;
}

TEST(DesignIo, WedgeDeeperThanAnyGap) {
  const auto p = variant("wedge", "wedge_depth_um = 0.0", "wedge_depth_um = 80.0");
  const std::string e = error_of(p);
  EXPECT_NE(e.find("shaping.wedge_depth_um"), std::string::npos) << e;
  EXPECT_NE(e.find("deeper than 25 um exceeds any lateral gap"), std::string::npos) << e;
}

TEST(DesignIo, BadChoiceListsValidChoices) {
  const auto p = variant("fluid", "name = \"iso_vg46\"", "name = \"diesel\"");
  const std::string e = error_of(p);
  EXPECT_NE(e.find("fluid.name: unknown value \"diesel\": valid choices are \"iso_vg46\", \"water\", \"jet_a\""),
            std::string::npos) << e;
}

TEST(DesignIo, GeometryCrossChecks) {
  // Bore larger than the root circle: no lateral face left below the teeth.
  EXPECT_NE(error_of(variant("bore", "bore_radius_mm = 8.5", "bore_radius_mm = 12.5"))
                .find("gears.bore_radius_mm: expected a bore radius below the root radius 11.875 mm"),
            std::string::npos);
  // Teeth that come to a point, and a centre distance at which the gears do not
  // mesh: checked on the design (validate_design), before the outline check.
  egm::Design d = egm::load_design(kDesigns + "case1b.toml");
  d.gears.profile_shift = 1.2;
  d.gears.centre_distance_m = 0.036;
  try { egm::validate_design(d); FAIL() << "pointed teeth accepted"; }
  catch (const InputError& e) { EXPECT_NE(std::string(e.what()).find("gears.profile_shift: the teeth come to a point"), std::string::npos) << e.what(); }
  d.gears.profile_shift = 0;
  try { egm::validate_design(d); FAIL() << "non-meshing centre distance accepted"; }
  catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gears.centre_distance_mm: centre distance 36 mm expected between"), std::string::npos) << e.what();
  }
}

TEST(DesignIo, SyntaxErrorHasLine) {
  const auto p = variant("syntax", "teeth = 12", "teeth = = 12");
  const std::string e = error_of(p);
  EXPECT_NE(e.find(p + ":" + std::to_string(line_of(p, "teeth = ="))), std::string::npos) << e;
  EXPECT_NE(e.find("TOML syntax error"), std::string::npos) << e;
}

TEST(DesignIo, MissingFile) {
  const std::string e = error_of("/nonexistent/nowhere.toml");
  EXPECT_NE(e.find("/nonexistent/nowhere.toml"), std::string::npos) << e;
}

// The command line: bad input -> exit code 2, one line on stderr, nothing written.
TEST(DesignIo, CommandLineExitsTwoAndRunsNothing) {
  const auto p = variant("cli", "module_mm = 2.5", "module_mm = -2.5");
  const fs::path out = fs::temp_directory_path() / "egm_design_io_cli_out";
  fs::remove_all(out);
  const fs::path err = fs::temp_directory_path() / "egm_design_io_cli_err.txt";
  const std::string cmd = std::string(EGM_BINARY_DIR) + "/egmopt geometry " + p + " --out " + out.string() + " 2> " +
                          err.string() + " > /dev/null";
  const int rc = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 2);
  EXPECT_FALSE(fs::exists(out)) << "nothing may run on bad input";
  const std::string msg = egm_test::read_text(err.string());
  EXPECT_NE(msg.find("gears.module_mm"), std::string::npos) << msg;
  EXPECT_EQ(std::count(msg.begin(), msg.end(), '\n'), 1) << msg;
  // And a bad --op key also exits 2.
  const std::string cmd2 = std::string(EGM_BINARY_DIR) + "/egmopt evaluate " + kDesigns +
                           "case1b.toml --op pressure_bar=100,sped_rpm=1000 --fixed-gap-um 3,3,3 --out " +
                           out.string() + " 2> " + err.string() + " > /dev/null";
  const int rc2 = std::system(cmd2.c_str());
  EXPECT_EQ(WEXITSTATUS(rc2), 2);
  EXPECT_NE(egm_test::read_text(err.string()).find("unknown key 'sped_rpm'"), std::string::npos);
  EXPECT_FALSE(fs::exists(out));
  // And an out-of-range option too, naming it and its range (full evaluation and fixed gap).
  for (const char* gap : {"", " --fixed-gap-um 3,3,3"}) {
    const std::string cmd3 = std::string(EGM_BINARY_DIR) + "/egmopt evaluate " + kDesigns +
                             "case1b.toml --op pressure_bar=100,speed_rpm=1000 --zoom-min-cell-um 0" + gap +
                             " --out " + out.string() + " 2> " + err.string() + " > /dev/null";
    EXPECT_EQ(WEXITSTATUS(std::system(cmd3.c_str())), 2) << gap;
    EXPECT_NE(egm_test::read_text(err.string()).find("--zoom-min-cell-um: expected a length in [0.1, 1000] um"),
              std::string::npos) << gap;
    EXPECT_FALSE(fs::exists(out)) << gap;
  }
}

// A newline echoed from the input (here inside a quoted string) is escaped:
// the error stays one line (the fuzz targets in fuzz/ check every message).
TEST(DesignIo, ControlCharactersInValuesKeepTheErrorOneLine) {
  const auto p = variant("newline", "rotation = \"ccw\"", "rotation = \"c\\ncw\"");
  const std::string e = error_of(p);
  EXPECT_NE(e.find("gears.rotation"), std::string::npos) << e;
  EXPECT_NE(e.find("c\\ncw"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
}

// A reader never allocates without bound: an endless "file" is an error, not
// an out-of-memory.
TEST(DesignIo, EndlessFileIsAnInputError) {
  const std::string e = error_of("/dev/zero");
  EXPECT_NE(e.find("/dev/zero: design file larger than 16 MiB"), std::string::npos) << e;
}

// Balance areas drawn as seal regions: their area and centroid are the
// design's A and force point; each bad region names its key and why.
TEST(DesignIo, BalanceRegionsGiveTheirAreaAndCentroid) {
  const std::string hp = "hp_area_mm2 = 615.0\nhp_force_point_mm = [15.0, -6.47]";
  const std::string lp = "lp_area_mm2 = 300.0\nlp_centroid_mm = [15.0, 8.0]";
  const std::string region = "hp_region_mm = [[9.0, -2.0], [21.0, -2.0], [21.0, -10.0], [9.0, -10.0]]";
  const egm::Design d = egm::load_design(variant("region", hp + "\n" + lp,
                                                 region + "\nlp_region_mm = [[9.0, 2.0], [21.0, 2.0], [21.0, 10.0], [9.0, 10.0]]"));
  const egm::Balance& b = d.bushing.balance;
  EXPECT_NEAR(b.hp_area_m2 / 96e-6, 1.0, 1e-12);  // 12 x 8 mm
  EXPECT_NEAR(b.hp_point_m.x, 15e-3, 1e-15);
  EXPECT_NEAR(b.hp_point_m.y, -6e-3, 1e-15);
  EXPECT_NEAR(b.lp_area_m2 / 96e-6, 1.0, 1e-12);
  EXPECT_NEAR(b.lp_point_m.y, 6e-3, 1e-15);
  EXPECT_EQ(b.hp_region_m.pts.size(), 4u);

  const struct {
    const char* name;
    std::string to, key, why;
  } bad[] = {
      {"region_and_area", region + "\n" + hp, "hp_area_mm2", "expected either hp_region_mm or hp_area_mm2"},
      {"region_outside", "hp_region_mm = [[9.0, -2.0], [21.0, -2.0], [21.0, -30.0], [9.0, -10.0]]", "hp_region_mm",
       "(21, -30) mm lies outside the bushing outline"},
      {"region_on_bore", "hp_region_mm = [[5.0, -2.0], [21.0, -2.0], [21.0, -10.0], [5.0, -10.0]]", "hp_region_mm",
       "meets the drive gear's bore"},
      {"region_crossing", "hp_region_mm = [[9.0, -2.0], [21.0, -10.0], [21.0, -2.0], [9.0, -10.0]]", "hp_region_mm",
       "expected a simple polygon"},
      {"region_two_points", "hp_region_mm = [[9.0, -2.0], [21.0, -2.0]]", "hp_region_mm", "at least 3 vertices"},
  };
  for (const auto& c : bad) {
    const std::string e = error_of(variant(c.name, hp, c.to));
    EXPECT_NE(e.find("bushing.balance." + c.key), std::string::npos) << c.name << ": " << e;
    EXPECT_NE(e.find(c.why), std::string::npos) << c.name << ": " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << c.name << ": one line";
  }
  const std::string overlap =
      error_of(variant("regions_overlap", hp + "\n" + lp,
                       region + "\nlp_region_mm = [[9.0, -4.0], [21.0, -4.0], [21.0, 5.0], [9.0, 5.0]]"));
  EXPECT_NE(overlap.find("bushing.balance.lp_region_mm"), std::string::npos) << overlap;
  EXPECT_NE(overlap.find("overlaps the HP region (24.0"), std::string::npos) << overlap;  // 12 x 2 mm
}
