// Every program's --version is "<program> <version>" with the one version of the project, its
// --help succeeds and names it, and (with help2man) its man page was made.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "compass/version.hpp"

namespace {
struct Result {
  int status;
  std::string out;
};

Result run(const std::string& cmd) {
  Result r{-1, {}};
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  for (std::size_t n; (n = std::fread(buf.data(), 1, buf.size(), p)) > 0;) r.out.append(buf.data(), n);
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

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
    const Result r = run(std::string(COMPASS_BIN_DIR) + "/" + p + " --version 2>&1");
    EXPECT_EQ(r.status, 0) << p;
    EXPECT_EQ(r.out, p + " " + COMPASS_VERSION + "\n") << p;
  }
}

TEST(ProgramCli, EveryProgramHasHelp) {
  for (const std::string& p : programs()) {
    const Result r = run(std::string(COMPASS_BIN_DIR) + "/" + p + " --help 2>&1");
    EXPECT_EQ(r.status, 0) << p << "\n" << r.out;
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
