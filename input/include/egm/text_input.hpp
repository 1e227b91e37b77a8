#pragma once
// Bounded reading of user input files (designs, studies, CSV tables). A
// reader never allocates without bound: a file larger than
// kMaxInputFileBytes (a design, study or table is a few kB; /dev/zero or a
// mistyped path to a data dump is not) is an InputError, not an out-of-memory.
#include <cstddef>
#include <istream>
#include <string>
#include <string_view>

#include "egm/input_error.hpp"

namespace egm {

inline constexpr std::size_t kMaxInputFileBytes = std::size_t{16} << 20;  // 16 MiB

// The rest of `in` as text. Throws InputError "path: <what> larger than 16 MiB"
// past the limit, "path: cannot read <what>" on a read error.
std::string read_bounded(std::istream& in, const std::string& path, std::string_view what);

// Opens and reads the file; "path: cannot open <what>" if it cannot be opened.
std::string read_text_file(const std::string& path, std::string_view what);

}  // namespace egm
