// Golden outputs: the command line's summary.json and history.csv of a few
// reference runs, against the files committed in tests/data/golden/, which
// the code before the architecture's redesign wrote. They must match to the
// last digit: every number of summary.json at its 17 digits, every cell of
// history.csv and of the study's evaluations.csv as text. Left out of the
// comparison: wall times, file paths (they name the machine's folders).
// Keys renamed since the files were written are compared through the table
// kRenamed below.
//
// To write the files anew (a change that is meant to move results: say so
// in its commit, with the numbers): EGM_WRITE_GOLDEN=1 ./build/tests/golden_test
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kGolden = fs::path(EGM_SOURCE_DIR) / "tests" / "data" / "golden";

// A reference run: a name, the egmopt arguments (OUT stands for its output
// folder, SRC for the source tree), and the files it compares.
struct ReferenceRun {
  std::string name, args;
  std::vector<std::string> files;
};
const std::vector<ReferenceRun> kRuns = {
    {"fixed_gap_case1b",
     "evaluate SRC/designs/case1b.toml --op pressure_bar=100,speed_rpm=1000 --fixed-gap-um 2,4,3 --angle 5 --out OUT",
     {"summary.json"}},
    {"evaluate_case1b", "evaluate SRC/designs/case1b.toml --op pressure_bar=100,speed_rpm=1000 --out OUT",
     {"summary.json", "history.csv"}},
    {"evaluate_case1b_elastic",
     "evaluate SRC/designs/case1b.toml --op pressure_bar=100,speed_rpm=1000 --isothermal --steps-per-period 8 "
     "--deformation --out OUT",
     {"summary.json", "history.csv"}},
    {"evaluate_case2_asymmetric",
     "evaluate SRC/designs/case2_asymmetric.toml --op pressure_bar=62.1,inlet_bar=10.35,speed_rpm=7800 --isothermal "
     "--out OUT",
     {"summary.json", "history.csv"}},
    {"study_case1b", "optimize OUT/study.toml", {"pareto.json", "evaluations.csv"}},
};

// A small study (two conditions, two objectives, a constraint), written
// beside its output.
void write_study(const fs::path& out) {
  fs::create_directories(out);
  std::ofstream(out / "study.toml")
      << "[study]\nname = \"golden\"\ndesign = \"" << egm_test::kSrc << "/designs/case1b.toml\"\noutput = \".\"\nseed = 7\n"
      << "[[operating_conditions]]\nname = \"p60\"\npressure_bar = 60.0\nspeed_rpm = 1000.0\n"
      << "[[operating_conditions]]\nname = \"p100\"\npressure_bar = 100.0\nspeed_rpm = 1500.0\n"
      << "[[variables]]\nname = \"hp_area_ratio\"\nlower = 0.99\nupper = 1.05\n"
      << "[[variables]]\nname = \"hp_force_y_ratio\"\nlower = 0.98\nupper = 1.02\n"
      << "[[objectives]]\nmetric = \"total_power_w\"\n[[objectives]]\nmetric = \"gni\"\naggregate = \"p100\"\n"
      << "[[constraints]]\nmetric = \"h_min_um\"\nmin = 0.2\n"
      << "[algorithm]\nname = \"dms\"\nmax_evaluations = 6\n"
      << "[model]\ncavitation = \"jfo\"\nsteps_per_period = 8\nmax_periods = 6\n";
}

// Keys whose value is a time or a path: not compared.
bool ignored(const std::string& key) {
  static const std::set<std::string> keys = {"wall_time_s", "thermal_time_s", "seconds", "file", "design_file",
                                             "study", "design", "evaluation_seconds_summed", "wall_time_s",
                                             "evaluation_time_summed_s"};
  return keys.count(key) > 0;
}

// Keys renamed since the files were written (their units: "nm" was N m),
// as "file/old" -> "new", for a key of that name anywhere in the file.
const std::map<std::string, std::string> kRenamed = {
    {"summary.json/torque_nm", "torque_n_m"},
    {"summary.json/lateral_torque_nm", "lateral_torque_n_m"},
    {"summary.json/torque_ideal_nm", "torque_ideal_n_m"},
    {"summary.json/torque_lateral_gaps_nm", "torque_lateral_gaps_n_m"},
    {"summary.json/torque_gear_contact_nm", "torque_gear_contact_n_m"},
    {"history.csv/torque_nm", "torque_n_m"},
    {"history.csv/torque_b_nm", "torque_b_n_m"},
    {"pareto.json/torque_lateral_nm", "torque_lateral_n_m"},
};

// path: "run/file/..."
std::string renamed(const std::string& path, const std::string& key) {
  const std::size_t a = path.find('/') + 1, b = path.find('/', a);
  const auto it = kRenamed.find(path.substr(a, b == std::string::npos ? std::string::npos : b - a) + "/" + key);
  return it == kRenamed.end() ? key : it->second;
}

// Every leaf of `want` has its equal in `got` (numbers to the last digit).
void expect_same_json(const json& want, const json& got, const std::string& path) {
  if (want.is_object()) {
    ASSERT_TRUE(got.is_object()) << path;
    for (auto it = want.begin(); it != want.end(); ++it) {
      if (ignored(it.key())) continue;
      const std::string k = renamed(path, it.key());
      ASSERT_TRUE(got.contains(k)) << path << "/" << k << " is gone";
      expect_same_json(it.value(), got.at(k), path + "/" + k);
    }
    return;
  }
  if (want.is_array()) {
    ASSERT_TRUE(got.is_array()) << path;
    ASSERT_EQ(want.size(), got.size()) << path;
    for (std::size_t i = 0; i < want.size(); ++i) expect_same_json(want[i], got[i], path + "/" + std::to_string(i));
    return;
  }
  if (want.is_number() && got.is_number()) {
    EXPECT_EQ(want.get<double>(), got.get<double>()) << path;
    return;
  }
  EXPECT_EQ(want, got) << path;
}

// The CSV's text, with the columns that hold times or paths blanked.
std::vector<std::vector<std::string>> csv_cells(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> row;
    std::string cell;
    bool quoted = false;
    for (char c : line) {
      if (c == '"') quoted = !quoted;
      if (c == ',' && !quoted) {
        row.push_back(cell);
        cell.clear();
      } else {
        cell += c;
      }
    }
    row.push_back(cell);
    rows.push_back(row);
  }
  if (rows.empty()) return rows;
  for (std::size_t k = 0; k < rows[0].size(); ++k)
    if (ignored(rows[0][k]) || rows[0][k] == "design_file")
      for (auto& r : rows)
        if (k < r.size()) r[k] = "";
  return rows;
}

std::string substituted(std::string s, const fs::path& out) {
  for (auto [from, to] : {std::pair<std::string, std::string>{"OUT", out.string()}, {"SRC", egm_test::kSrc}})
    for (std::size_t k; (k = s.find(from)) != std::string::npos;) s.replace(k, from.size(), to);
  return s;
}

class Golden : public ::testing::TestWithParam<ReferenceRun> {};

TEST_P(Golden, OutputsMatchTheCommittedFiles) {
  const ReferenceRun& run = GetParam();
  const fs::path out = egm_test::fresh_dir("golden_" + run.name);
  if (run.name.rfind("study_", 0) == 0) write_study(out);
  const std::string cache = (fs::temp_directory_path() / "egm_golden_test_cache").string();
  const std::string env = std::getenv("EGMOPT_CACHE_DIR") ? "" : "EGMOPT_CACHE_DIR=" + cache + " ";
  ASSERT_EQ(egm_test::sh(env + egm_test::kEgmopt + " " + substituted(run.args, out) + " --quiet > " +
                         (out.string() + ".txt") + " 2>&1"),
            0)
      << egm_test::read_text(out.string() + ".txt");
  const bool write = std::getenv("EGM_WRITE_GOLDEN") != nullptr;
  for (const std::string& f : run.files) {
    const fs::path want = kGolden / run.name / f, got = out / f;
    if (write) {
      fs::create_directories(want.parent_path());
      fs::copy_file(got, want, fs::copy_options::overwrite_existing);
      continue;
    }
    ASSERT_TRUE(fs::exists(want)) << want << ": no golden file (EGM_WRITE_GOLDEN=1 writes them)";
    if (fs::path(f).extension() == ".json") {
      expect_same_json(egm_test::read_json(want), egm_test::read_json(got), run.name + "/" + f);
    } else {
      auto a = csv_cells(want);
      const auto b = csv_cells(got);
      if (!a.empty())
        for (std::string& column : a[0]) column = renamed(run.name + "/" + f, column);
      ASSERT_EQ(a.size(), b.size()) << run.name << "/" << f << ": rows";
      for (std::size_t r = 0; r < a.size(); ++r) EXPECT_EQ(a[r], b[r]) << run.name << "/" << f << " row " << r;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(ReferenceRuns, Golden, ::testing::ValuesIn(kRuns),
                         [](const ::testing::TestParamInfo<ReferenceRun>& i) { return i.param.name; });

}  // namespace
