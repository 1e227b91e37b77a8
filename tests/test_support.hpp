#pragma once
// Small helpers shared by the tests: the source tree, an empty scratch
// folder under the build tree, and design files with one textual change.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "egm/design.hpp"
#include "egm/design_io.hpp"
#include "egm/input_error.hpp"

namespace egm_test {

// A Case 2 condition of the seed's Ch. 7 (REFERENCE_CASES.md): 0.3 p_ref at
// 0.78 n_ref, inlet 0.05 p_ref (p_ref 207 bar, n_ref 10000 rpm).
inline egm::OperatingCondition case2_op() {
  egm::OperatingCondition op;
  op.outlet_pressure_pa = egm::kAtmosphere_Pa + 62.1e5;
  op.inlet_pressure_pa = egm::kAtmosphere_Pa + 10.35e5;
  op.speed_rad_per_s = 7800 * egm::kPi / 30;
  return op;
}

inline const std::string kSrc = EGM_SOURCE_DIR;

// build/test_out/<name>, emptied.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::path(EGM_BINARY_DIR) / "test_out" / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// designs/<base>.toml with the first `from` replaced by `to`, written to
// <temp>/<folder>/<name>.toml; returns that path (a missing `from` fails the test).
inline std::string design_variant(const std::string& base, const std::string& folder, const std::string& name,
                                  const std::string& from, const std::string& to) {
  std::string text = read_text(kSrc + "/designs/" + base + ".toml");
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << "test setup: '" << from << "' not in " << base << ".toml";
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / folder;
  std::filesystem::create_directories(dir);
  const std::string path = (dir / (name + ".toml")).string();
  std::ofstream(path) << text;
  return path;
}

// Line number of the first line containing `needle` in the file (1-based), or -1.
inline int line_of(const std::string& path, const std::string& needle) {
  std::ifstream in(path);
  std::string l;
  for (int n = 1; std::getline(in, l); ++n)
    if (l.find(needle) != std::string::npos) return n;
  return -1;
}

// The InputError message of loading the design, or "" if it loads.
inline std::string design_error(const std::string& path) {
  try {
    egm::load_design(path);
  } catch (const egm::InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace egm_test
