#pragma once
// Shared checks of the fuzz targets: an egm::InputError is a reader's correct
// answer to bad input, and its message must be the one-line
// "file[:line]: key: what was expected" of the README; anything else that
// escapes (another exception type, a crash, a sanitizer report, a hang, an
// allocation past libFuzzer's -rss_limit_mb/-malloc_limit_mb) is a bug.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "egm/input_error.hpp"

namespace egm_fuzz {

inline std::string_view text_of(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

[[noreturn]] inline void bug(const std::string& what) {
  std::fprintf(stderr, "egm fuzz: %s\n", what.c_str());
  std::abort();
}

// The message names the file it is about and is one line.
inline void check_message(const egm::InputError& e, const std::string& path) {
  const std::string m = e.what();
  if (m.rfind(path, 0) != 0) bug("InputError does not start with the file name: '" + m + "'");
  if (m.find_first_of("\n\r") != std::string::npos) bug("InputError message is not one line: '" + m + "'");
}

inline void check(bool ok, const std::string& what) {
  if (!ok) bug(what);
}

}  // namespace egm_fuzz
