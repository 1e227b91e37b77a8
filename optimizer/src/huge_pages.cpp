#include "egmopt/huge_pages.hpp"

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#if defined(__linux__) && defined(__GLIBC__)
#include <sys/auxv.h>
#include <unistd.h>
#endif

namespace egmopt {

void restart_with_huge_pages(char** argv) {
#if defined(__linux__) && defined(__GLIBC__)
  const char* off = std::getenv("EGM_HUGE_PAGES");
  if (off && std::strcmp(off, "0") == 0) return;
  // Started once already: never again, whatever became of the tunable (in
  // secure-execution mode, e.g. setuid or file capabilities, glibc erases it,
  // and looking for it alone would restart forever).
  if (std::getenv("EGM_HUGE_PAGES_RESTARTED")) return;
  if (getauxval(AT_SECURE) != 0) return;
  const char* preload = std::getenv("LD_PRELOAD");
  if (preload && std::strstr(preload, "vgpreload")) return;  // valgrind: its own allocator
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  std::string t = tunables ? tunables : "";
  if (t.find("glibc.malloc.hugetlb") != std::string::npos) return;  // the user's choice
  {
    std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
    std::string mode;
    if (!std::getline(f, mode) || mode.find("[never]") != std::string::npos) return;
  }
  // Started through the dynamic loader (ld-linux ... egmopt ...):
  // /proc/self/exe is the loader, which main's argv would not start.
  {
    char exe[4096];
    const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n <= 0) return;
    exe[n] = '\0';
    if (std::strstr(exe, "/ld-linux") || std::strstr(exe, "/ld-musl")) return;
  }
  t += t.empty() ? "glibc.malloc.hugetlb=1" : ":glibc.malloc.hugetlb=1";
  if (setenv("GLIBC_TUNABLES", t.c_str(), 1) != 0 || setenv("EGM_HUGE_PAGES_RESTARTED", "1", 1) != 0) return;
  execv("/proc/self/exe", argv);
  // (execv failed: go on as we are; the variables left set are harmless)
#else
  (void)argv;
#endif
}

}  // namespace egmopt
