#include "egm/text_input.hpp"

#include <fstream>

namespace egm {

std::string read_bounded(std::istream& in, const std::string& path, std::string_view what) {
  std::string text;
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    const auto n = static_cast<std::size_t>(in.gcount());
    if (text.size() + n > kMaxInputFileBytes)
      throw InputError(path + ": " + std::string(what) + " larger than " +
                       std::to_string(kMaxInputFileBytes >> 20) + " MiB: not an input file of egmopt");
    text.append(buf, n);
  }
  if (in.bad()) throw InputError(path + ": cannot read " + std::string(what));
  return text;
}

std::string read_text_file(const std::string& path, std::string_view what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open " + std::string(what));
  return read_bounded(in, path, what);
}

}  // namespace egm
