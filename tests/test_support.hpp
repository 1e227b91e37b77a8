#pragma once
// Small helpers shared by the tests: the source tree and an empty scratch
// folder under the build tree.
#include <filesystem>
#include <string>

namespace egm_test {

inline const std::string kSrc = EGM_SOURCE_DIR;

// build/test_out/<name>, emptied.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::path(EGM_BINARY_DIR) / "test_out" / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace egm_test
