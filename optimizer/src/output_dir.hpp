#pragma once
// The output folder of a verb, created with its parents.
#include <filesystem>
#include <string>

#include "egm/input_error.hpp"

namespace egmopt {

inline void make_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw egm::InputError(dir + ": cannot create output folder: " + ec.message());
}

}  // namespace egmopt
