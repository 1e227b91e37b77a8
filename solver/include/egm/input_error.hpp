#pragma once
#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>

namespace egm {

// Bad input: the message is one line naming the file, the line where known,
// the key and what was expected. The command line prints it and exits 2.
// Control characters echoed from the input (a newline inside a quoted TOML
// key or string, a NUL in a CSV field) are escaped as \n, \r, \xNN so that the
// message stays one line.
class InputError : public std::runtime_error {
 public:
  explicit InputError(std::string_view what) : std::runtime_error(one_line(what)) {}
  explicit InputError(const char* what) : InputError(std::string_view(what)) {}
  explicit InputError(const std::string& what) : InputError(std::string_view(what)) {}

  static std::string one_line(std::string_view s) {
    std::string out;
    out.reserve(s.size());
    for (const char ch : s) {
      const auto c = static_cast<unsigned char>(ch);
      if (c == '\n') out += "\\n";
      else if (c == '\r') out += "\\r";
      else if ((c < 0x20 && c != '\t') || c == 0x7f) {
        char b[5];
        std::snprintf(b, sizeof b, "\\x%02x", c);
        out += b;
      } else {
        out += ch;
      }
    }
    return out;
  }
};

}  // namespace egm
