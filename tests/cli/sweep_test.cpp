// `egmopt sweep` (issue 5): the load-support study, its outputs, resuming
// from the log, and bad study files.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <vector>
#include <sstream>
#include <string>

#include "egm/design_io.hpp"
#include "egm/evaluate.hpp"
#include "egm/input_error.hpp"
#include "test_support.hpp"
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

// ------------------------------------------------ operating points, end to end
namespace {
// An operating-points study of `design` (isothermal, no cavitation model:
// about a second a point) over `pressures` at 1000 rpm into `out`.
std::string op_study(const std::string& name, const std::string& design, const std::string& pressures,
                     const fs::path& out, const std::string& extra = "") {
  const std::string text = "[study]\nname = \"" + name + "\"\nkind = \"operating_points\"\ndesign = \"" + design +
                           "\"\noutput = \"" + out.string() + "\"\n[operating_condition]\npressure_bar = 100.0\n"
                           "speed_rpm = 1000.0\n" + extra + "[sweep]\npressures_bar = " + pressures +
                           "\nspeeds_rpm = [1000.0]\ncavitation = \"none\"\nthermal = false\n";
  const fs::path p = fs::temp_directory_path() / (name + ".toml");
  std::ofstream(p) << text;
  return p.string();
}
// The CSV's rows as column -> text.
std::vector<std::map<std::string, std::string>> csv_rows(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> head;
  for (std::stringstream ls(line); std::getline(ls, line, ',');) head.push_back(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::map<std::string, std::string> r;
    std::stringstream ls(line);
    for (const std::string& h : head) std::getline(ls, r[h], ',');
    rows.push_back(r);
  }
  return rows;
}
egm::Result evaluate_like_the_sweep(const std::string& design, double bar) {
  egm::OperatingCondition op;
  op.outlet_pressure_pa = egm::kAtmosphere_Pa + bar * 1e5;
  op.inlet_pressure_pa = egm::kAtmosphere_Pa;
  op.speed_rad_per_s = 1000 * egm::kPi / 30;
  if (design.find("case2") != std::string::npos) op.inlet_pressure_pa = egm::kAtmosphere_Pa + 10.35e5;
  egm::ModelOptions o;
  o.thermal = false;
  o.film.cavitation = egm::CavitationModel::None;
  return egm::evaluate(egm::load_design(design), op, o);
}
}  // namespace

// Two pressures through `egmopt sweep`: the table, the plots and the log,
// each point's numbers those of the same evaluation run here.
TEST(Sweep, OperatingPointsEndToEnd) {
  const fs::path out = fs::temp_directory_path() / "egm_sweep_op";
  fs::remove_all(out);
  const std::string design = std::string(EGM_SOURCE_DIR) + "/designs/case1b.toml";
  const std::string study = op_study("egm_sweep_op", design, "[60.0, 100.0]", out);
  const fs::path log = out.string() + ".log";
  ASSERT_EQ(run("sweep " + study + " --quiet", log), 0) << read(log);
  for (const char* f : {"operating_points.csv", "drain_leakage_l_per_min.png", "total_power_w.png", "h_min_um.png",
                        "lateral_torque_n_m.png", "results.jsonl"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto rows = csv_rows(out / "operating_points.csv");
  ASSERT_EQ(rows.size(), 2u);
  for (const auto& row : rows) {
    EXPECT_EQ(row.at("status"), "converged");
    const egm::Result r = evaluate_like_the_sweep(design, std::stod(row.at("pressure_bar")));
    ASSERT_EQ(r.status, egm::EvalStatus::Converged);
    constexpr double kRelTol = 1e-5;  // the CSV's 6 digits
    EXPECT_NEAR(std::stod(row.at("total_power_w")) / r.metrics.gaps[0].total_power_w, 1.0, kRelTol);
    EXPECT_NEAR(std::stod(row.at("drain_leakage_l_per_min")) / (r.metrics.machine_drain_leakage_m3_per_s * 6e4), 1.0, kRelTol);
    EXPECT_NEAR(std::stod(row.at("lateral_torque_n_m")) / r.metrics.machine_torque_lateral_n_m, 1.0, kRelTol);
  }
  ASSERT_EQ(run("sweep " + study + " --quiet", log), 0);
  EXPECT_NE(read(log).find("2 already done"), std::string::npos) << read(log);
  // A log an older egmopt wrote (the torque under its old name) resumes with
  // the column filled: the same table, nothing re-run.
  {
    std::string text = read(out / "results.jsonl");
    for (std::size_t k; (k = text.find("\"lateral_torque_n_m\"")) != std::string::npos;)
      text.replace(k, 20, "\"lateral_torque_nm\"");
    std::ofstream(out / "results.jsonl") << text;
  }
  ASSERT_EQ(run("sweep " + study + " --quiet", log), 0);
  EXPECT_NE(read(log).find("2 already done"), std::string::npos) << read(log);
  const auto resumed = csv_rows(out / "operating_points.csv");
  ASSERT_EQ(resumed.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i)
    EXPECT_EQ(resumed[i].at("lateral_torque_n_m"), rows[i].at("lateral_torque_n_m")) << i;
}

// A point that fails (the bushing lifts off: a sixth of the HP balance area)
// is recorded with its reason and no values, and the sweep exits 1.
TEST(Sweep, FailedPointIsRecordedAndTheSweepExitsOne) {
  const fs::path out = fs::temp_directory_path() / "egm_sweep_op_failed";
  fs::remove_all(out);
  const std::string design = egm_test::design_variant("case1b", "egm_sweep_test", "lift_off", "hp_area_mm2 = 615.0",
                                                      "hp_area_mm2 = 100.0");
  const std::string study = op_study("egm_sweep_op_failed", design, "[100.0]", out);
  const fs::path log = out.string() + ".log";
  ASSERT_EQ(run("sweep " + study + " --quiet", log), 1) << read(log);
  EXPECT_NE(read(log).find("1 points failed"), std::string::npos) << read(log);
  const auto rows = csv_rows(out / "operating_points.csv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].at("status"), "failed");
  EXPECT_EQ(rows[0].at("total_power_w"), "");
  EXPECT_EQ(rows[0].at("h0_um"), "");
  EXPECT_NE(rows[0].at("message").find("lifts off"), std::string::npos) << rows[0].at("message");
}

// The asymmetric machine in a sweep: the machine's power and lateral torque
// are gap A's + gap B's (not the interfaces x gap A).
TEST(Sweep, AsymmetricMachineSweepsBothGaps) {
  const fs::path out = fs::temp_directory_path() / "egm_sweep_op_asym";
  fs::remove_all(out);
  const std::string design = std::string(EGM_SOURCE_DIR) + "/designs/case2_asymmetric.toml";
  const std::string study = op_study("egm_sweep_op_asym", design, "[62.1]", out, "inlet_bar = 10.35\n");
  const fs::path log = out.string() + ".log";
  ASSERT_EQ(run("sweep " + study + " --quiet", log), 0) << read(log);
  const auto rows = csv_rows(out / "operating_points.csv");
  ASSERT_EQ(rows.size(), 1u);
  const egm::Result r = evaluate_like_the_sweep(design, 62.1);
  ASSERT_EQ(r.status, egm::EvalStatus::Converged) << r.message;
  ASSERT_TRUE(r.metrics.asymmetric());
  const egm::Metrics& m = r.metrics;
  EXPECT_NEAR(std::stod(rows[0].at("machine_total_power_w")) / (m.gaps[0].total_power_w + m.gaps[1].total_power_w), 1.0, 1e-5);
  EXPECT_NEAR(std::stod(rows[0].at("lateral_torque_n_m")) / (m.gaps[0].torque_n_m + m.gaps[1].torque_n_m), 1.0, 1e-5);
  EXPECT_GT(m.gaps[1].torque_n_m, 0.1 * m.gaps[0].torque_n_m);  // (so that interfaces x gap A would be caught)
}
