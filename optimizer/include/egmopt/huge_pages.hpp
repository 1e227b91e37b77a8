#pragma once
// Transparent huge pages for the heap of a long-running command.
//
// One full evaluation touches ~150 MB of heap (the per-thread caches of the
// film's factorisations, the steps' grids and fields). With 4 KB pages that
// is ~37k page faults on first touch (0.2-0.3 s of a ~2 s evaluation on the
// 2-core machine here) and many TLB misses; with 2 MB pages, ~1.4k faults.
// glibc's malloc asks the kernel for huge pages (madvise) only with its
// tunable glibc.malloc.hugetlb=1, which it reads at start-up alone. So the
// program starts itself again with the tunable added to GLIBC_TUNABLES (execv
// of /proc/self/exe: the same process, arguments and environment).
//
// The restarted image carries EGM_HUGE_PAGES_RESTARTED=1 and never restarts.
// Returns without doing anything where that does not apply: restarted
// already, the tunable set by the user, EGM_HUGE_PAGES=0, the kernel offers
// no transparent huge pages ("never"), secure execution (setuid, file
// capabilities: glibc erases the tunable), started through the dynamic
// loader, not Linux/glibc, or under valgrind; and, with 4 KB pages, if the
// execv fails.
namespace egmopt {
void restart_with_huge_pages(char** argv);
}  // namespace egmopt
