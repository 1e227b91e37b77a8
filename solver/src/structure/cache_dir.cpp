// Where the FE influence matrices are cached by default (egm/ehd.hpp,
// docs/model.md §9).
#include <cstdlib>
#include <string>

#include "egm/ehd.hpp"

namespace egm {

std::string default_structure_cache_dir() {
  if (const char* e = std::getenv("EGMOPT_CACHE_DIR"); e && *e) return e;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/egmopt";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/egmopt";
  return ".egmopt-cache";
}

}  // namespace egm
