// main() of every compass_gtest binary: GoogleTest's, with skips reported to CTest (skip_exit.hpp).
#include <gtest/gtest.h>

#include "skip_exit.hpp"

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return compass::test::skip_aware_exit(RUN_ALL_TESTS());
}
