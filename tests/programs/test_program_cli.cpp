// Every program's --version is "<program> <version>" with the one version of the project, its
// --help succeeds and names it, and (with help2man) its man page was made.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "compass/version.hpp"
#include "run_command.hpp"

namespace {

using compass::test::run_command;

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream list(text);
  for (std::string p; std::getline(list, p, ',');) {
    if (!p.empty()) out.push_back(p);
  }
  return out;
}

std::vector<std::string> programs() { return split(COMPASS_PROGRAMS); }
}  // namespace

TEST(ProgramCli, EveryProgramPrintsTheProjectVersion) {
  ASSERT_GE(programs().size(), 5u) << COMPASS_PROGRAMS;
  for (const std::string& p : programs()) {
    const auto r = run_command(std::string(COMPASS_BIN_DIR) + "/" + p + " --version 2>&1");
    EXPECT_EQ(r.exit_code, 0) << p;
    EXPECT_EQ(r.out, p + " " + COMPASS_VERSION + "\n") << p;
  }
}

TEST(ProgramCli, EveryProgramHasHelp) {
  for (const std::string& p : programs()) {
    const auto r = run_command(std::string(COMPASS_BIN_DIR) + "/" + p + " --help 2>&1");
    EXPECT_EQ(r.exit_code, 0) << p << "\n" << r.out;
    EXPECT_NE(r.out.find("Usage:"), std::string::npos) << p << "\n" << r.out;
    EXPECT_NE(r.out.find(p), std::string::npos) << p << "\n" << r.out;
  }
}

TEST(ProgramCli, EveryProgramHasAManPage) {
  if (!COMPASS_HAVE_MAN_PAGES) GTEST_SKIP() << "help2man is not installed";
  const std::vector<std::string> pages = split(COMPASS_MAN_PAGES);
  for (const std::string& p : programs()) {
    bool found = false;
    for (const std::string& page : pages) {
      found = found || (std::filesystem::path(page).filename() == p + ".1" && std::filesystem::exists(page));
    }
    EXPECT_TRUE(found) << p << ": no man page among " << COMPASS_MAN_PAGES;
  }
}
