// How a GoogleTest binary tells CTest about skips: exit 77 (the tests' SKIP_RETURN_CODE) when
// nothing failed but something was skipped, so a test whose tool or image is missing shows as
// skipped instead of passed. With CI=true a required tier (COMPASS_REQUIRED_TIER, set by CMake
// for the qemu and lan labels) that skipped fails instead: CI must not turn green without it.
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace compass::test {

inline constexpr int kSkipExitCode = 77;

inline int skip_aware_exit(int rc) {
  const ::testing::UnitTest& u = *::testing::UnitTest::GetInstance();
  if (rc != 0 || u.skipped_test_count() == 0) return rc;
  const char* ci = std::getenv("CI");
  const char* tier = std::getenv("COMPASS_REQUIRED_TIER");
  if (ci != nullptr && std::string(ci) == "true" && tier != nullptr && *tier != '\0') {
    std::fprintf(stderr, "%d test(s) skipped, but with CI=true the %s tier is required: failing\n", u.skipped_test_count(),
                 tier);
    return 1;
  }
  std::fprintf(stderr, "%d test(s) skipped: reported to CTest as skipped (exit %d)\n", u.skipped_test_count(),
               kSkipExitCode);
  return kSkipExitCode;
}

// Helper "tests" that a test binary re-runs itself as (a publisher process, a peer in a
// namespace) skip when run directly; left out unless a filter asks for them, they count as nothing.
inline void leave_out_unless_filtered(const char* pattern) {
  if (::testing::GTEST_FLAG(filter) == "*") ::testing::GTEST_FLAG(filter) = std::string("-") + pattern;
}

}  // namespace compass::test
