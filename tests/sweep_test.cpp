// `egmopt sweep` (issue 5): the load-support study, its outputs, resuming
// from the log, and bad study files.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "egm/input_error.hpp"
#include "egmopt/sweep.hpp"

namespace fs = std::filesystem;

namespace {
const std::string kBin = std::string(EGM_BINARY_DIR) + "/egmopt";
std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
// The tiny study with its output folder set to `out`; returns the study path.
std::string study_into(const fs::path& out) {
  std::string text = read(std::string(EGM_SOURCE_DIR) + "/tests/data/tiny_load_support.toml");
  text.replace(text.find("OUT_DIR"), 7, out.string());
  const fs::path p = fs::path(EGM_SOURCE_DIR) / "tests/data/tiny_load_support.generated.toml";
  std::ofstream(p) << text;
  return p.string();
}
int run(const std::string& args, const fs::path& log) {
  const int rc = std::system((kBin + " " + args + " > " + log.string() + " 2>&1").c_str());
  return WEXITSTATUS(rc);
}
}  // namespace

TEST(Sweep, LoadSupportWritesTableAndPlotsAndResumes) {
  const fs::path out = fs::temp_directory_path() / "egm_sweep_test";
  fs::remove_all(out);
  const std::string study = study_into(out);
  const fs::path log = out.string() + ".log";
  ASSERT_EQ(run("sweep " + study + " --quiet", log), 0) << read(log);
  for (const char* f : {"load_support.csv", "load_support.png", "contact_share.png", "results.jsonl"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  // 2 roughnesses x 4 gaps, and the asperity share falls as the gap opens
  std::ifstream csv(out / "load_support.csv");
  std::string line;
  std::getline(csv, line);
  int rows = 0;
  double last_share = 2, rq_last = -1;
  while (std::getline(csv, line)) {
    ++rows;
    std::stringstream ls(line);
    std::string f[8];
    for (auto& v : f) std::getline(ls, v, ',');
    const double rq = std::stod(f[0]), share = std::stod(f[6]);
    if (rq != rq_last) { last_share = 2; rq_last = rq; }
    EXPECT_LE(share, last_share + 1e-12) << line;
    last_share = share;
  }
  EXPECT_EQ(rows, 8);
  // Resume: a second run finds everything done; a cut-off last log line is redone.
  ASSERT_EQ(run("sweep " + study + " --quiet", log), 0);
  EXPECT_NE(read(log).find("8 already done"), std::string::npos) << read(log);
  {
    std::string text = read(out / "results.jsonl");
    text.resize(text.size() - 10);  // an interrupted write
    std::ofstream(out / "results.jsonl") << text;
  }
  ASSERT_EQ(run("sweep " + study + " --quiet", log), 0);
  EXPECT_NE(read(log).find("7 already done"), std::string::npos) << read(log);
}

TEST(Sweep, BadStudyFileExitsTwo) {
  const fs::path out = fs::temp_directory_path() / "egm_sweep_bad";
  std::string text = read(std::string(EGM_SOURCE_DIR) + "/tests/data/tiny_load_support.toml");
  text.replace(text.find("kind = \"load_support\""), 21, "kind = \"load_suport\"");
  const fs::path p = fs::temp_directory_path() / "egm_bad_study.toml";
  std::ofstream(p) << text;
  const fs::path log = out.string() + ".log";
  EXPECT_EQ(run("sweep " + p.string(), log), 2);
  EXPECT_NE(read(log).find("study.kind: unknown value \"load_suport\""), std::string::npos) << read(log);
}

// Found by study_fuzz: a positive but denormal gap_um_min (0.11e-308) passed
// the reader and gave log-spaced gaps of 0 and infinity.
TEST(Sweep, GapRangeIsPhysical) {
  const std::string text = read(std::string(EGM_SOURCE_DIR) + "/tests/data/tiny_load_support.toml");
  const fs::path p = fs::temp_directory_path() / "egm_denormal_gap.toml";
  std::string t = text;
  const auto at = t.find("gap_um_min");
  ASSERT_NE(at, std::string::npos);
  t.replace(at, t.find('\n', at) - at, "gap_um_min = 0.11e-308");
  std::ofstream(p) << t;
  try {
    egmopt::read_sweep_study(p.string());
    ADD_FAILURE() << "a denormal gap was accepted";
  } catch (const egm::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sweep.gap_um_min"), std::string::npos) << e.what();
  }
}

// An operating-points study may couple the elastic deformation and switch the
// thermal model; both default to what they were before the keys existed
// (rigid, thermal on), and a wrong type names the key.
TEST(Sweep, OperatingPointsReadDeformationAndThermal) {
  const std::string base = R"([study]
name = "op"
kind = "operating_points"
design = "../designs/case1b.toml"
[operating_condition]
pressure_bar = 100.0
speed_rpm = 1000.0
[sweep]
pressures_bar = [16.0, 160.0]
speeds_rpm = [500.0]
)";
  const egmopt::SweepStudy plain = egmopt::read_sweep_study_text(base, "op.toml");
  EXPECT_FALSE(plain.deformation);
  EXPECT_TRUE(plain.thermal);
  const egmopt::SweepStudy elastic = egmopt::read_sweep_study_text(base + "deformation = true\nthermal = false\n", "op.toml");
  EXPECT_TRUE(elastic.deformation);
  EXPECT_FALSE(elastic.thermal);
  EXPECT_EQ(plain.max_periods, egm::ModelOptions{}.max_periods);
  EXPECT_EQ(egmopt::read_sweep_study_text(base + "max_periods = 20\n", "op.toml").max_periods, 20);
  try {
    egmopt::read_sweep_study_text(base + "max_periods = 0\n", "op.toml");
    ADD_FAILURE() << "max_periods = 0 was accepted";
  } catch (const egm::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sweep.max_periods"), std::string::npos) << e.what();
  }
  try {
    egmopt::read_sweep_study_text(base + "deformation = \"yes\"\n", "op.toml");
    ADD_FAILURE() << "a string was accepted for a boolean";
  } catch (const egm::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sweep.deformation"), std::string::npos) << e.what();
  }
}
