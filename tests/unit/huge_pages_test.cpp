// egmopt::restart_with_huge_pages (egmopt/huge_pages.hpp): the command line
// starts itself again with glibc's huge-page tunable. Checked on this test
// binary itself: a forked child calls it with argv that re-runs only the
// probe below, which reports through its exit code what it was started with.
#include "egmopt/huge_pages.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

namespace {

constexpr int kNotRestarted = 3;  // the child's exit code when the call returned

// Runs only as the child's restarted image (EGM_HUGE_PAGES_PROBE=1): passes
// if the tunable is set.
TEST(HugePages, Probe) {
  if (!std::getenv("EGM_HUGE_PAGES_PROBE")) GTEST_SKIP() << "runs only in the restart test's child";
  // the argument list survived: the filter left this test alone
  EXPECT_EQ(::testing::UnitTest::GetInstance()->test_to_run_count(), 1);
  EXPECT_NE(std::getenv("EGM_HUGE_PAGES_RESTARTED"), nullptr);
  const char* t = std::getenv("GLIBC_TUNABLES");
  ASSERT_NE(t, nullptr);
  EXPECT_NE(std::string(t).find("glibc.malloc.hugetlb=1"), std::string::npos) << t;
  EXPECT_NE(std::string(t).find("glibc.malloc.check=0"), std::string::npos) << t;  // the user's tunables kept
}

bool kernel_offers_thp() {
  std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string mode;
  return std::getline(f, mode) && mode.find("[never]") == std::string::npos;
}

// Forks; the child sets the environment, then calls restart_with_huge_pages
// with argv re-running only the probe. Returns the child's exit code.
int run_child(const char* huge_pages_env, bool restarted_before = false) {
  const pid_t pid = fork();
  if (pid == 0) {
    setenv("GLIBC_TUNABLES", "glibc.malloc.check=0", 1);
    setenv("EGM_HUGE_PAGES_PROBE", "1", 1);
    if (restarted_before) setenv("EGM_HUGE_PAGES_RESTARTED", "1", 1);
    else unsetenv("EGM_HUGE_PAGES_RESTARTED");
    unsetenv("GTEST_TOTAL_SHARDS");  // (a shard of the probe's filter could run nothing)
    unsetenv("GTEST_SHARD_INDEX");
    if (huge_pages_env) setenv("EGM_HUGE_PAGES", huge_pages_env, 1);
    else unsetenv("EGM_HUGE_PAGES");
    char self[] = "huge_pages_test";
    char filter[] = "--gtest_filter=HugePages.Probe";
    char* argv[] = {self, filter, nullptr};
    egmopt::restart_with_huge_pages(argv);
    _exit(kNotRestarted);
  }
  int status = 0;
  if (pid < 0 || waitpid(pid, &status, 0) != pid || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

TEST(HugePages, RestartsWithTheTunableAddedToTheUsers) {
  if (std::getenv("EGM_HUGE_PAGES_PROBE")) GTEST_SKIP();
  if (!kernel_offers_thp()) GTEST_SKIP() << "the kernel offers no transparent huge pages";
  const char* preload = std::getenv("LD_PRELOAD");
  if (preload && std::strstr(preload, "vgpreload")) GTEST_SKIP() << "under valgrind the call does nothing";
  EXPECT_EQ(run_child(nullptr), 0);  // restarted, and the probe passed
}

TEST(HugePages, OffWithTheEnvironmentSwitch) {
  if (std::getenv("EGM_HUGE_PAGES_PROBE")) GTEST_SKIP();
  EXPECT_EQ(run_child("0"), kNotRestarted);
}

// The restarted image never restarts again (its marker, not the tunable,
// stops it: glibc may erase the tunable).
TEST(HugePages, RestartsOnlyOnce) {
  if (std::getenv("EGM_HUGE_PAGES_PROBE")) GTEST_SKIP();
  EXPECT_EQ(run_child(nullptr, true), kNotRestarted);
}

}  // namespace
