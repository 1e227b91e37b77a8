// The process's peak memory, reported with the FE solves (fe.hpp).
#include <sys/resource.h>

#include "structure/fe.hpp"

namespace egm::fe {

double peak_rss_mb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;  // ru_maxrss is in kB on Linux
}

}  // namespace egm::fe
