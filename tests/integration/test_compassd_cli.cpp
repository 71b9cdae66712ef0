// compassd's command line against hostile or missing input: an unknown log level is refused with
// the allowed names, a configuration that is not a regular file is refused at once, and with no
// device at all compassd says in one line how to add one and keeps running.
#include <gtest/gtest.h>
#include <net/if.h>

#include <filesystem>
#include <fstream>

#include "child_process.hpp"
#include "test_env.hpp"

using namespace compass::test;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {
int exit_code(const std::optional<int>& st) { return st && WIFEXITED(*st) ? WEXITSTATUS(*st) : -1; }
}  // namespace

TEST(CompassdCli, UnknownLogLevelExits2NamingTheAllowedOnes) {
  const std::string dir = scratch_dir("compassd-cli-level");
  ChildProcess bad({kBin + "/compassd", "--log-level", "loud"}, dir + "/out", dir + "/err", {{"CYCLONEDDS_URI", kLoopback}});
  EXPECT_EQ(exit_code(bad.wait(10s)), 2);
  EXPECT_NE(read_file(dir + "/err").find("\"loud\" is not one of trace, debug, info, warn, error, critical, off"),
            std::string::npos)
      << read_file(dir + "/err");
  // Any case of a documented name starts the daemon.
  ChildProcess good({kBin + "/compassd", "--log-level", "WARN", "--hostname", "cli" + std::to_string(getpid())},
                    dir + "/out2", dir + "/err2", {{"CYCLONEDDS_URI", kLoopback}});
  ASSERT_TRUE(wait_until([&] { return read_file(dir + "/err2").find("no devices configured") != std::string::npos; }, 10s))
      << read_file(dir + "/err2");
  EXPECT_TRUE(good.running());
  good.signal(SIGTERM);
  EXPECT_EQ(exit_code(good.wait(10s)), 0);
  fs::remove_all(dir);
}

TEST(CompassdCli, ConfigurationThatIsNotARegularFileIsRefusedAtOnce) {
  const std::string dir = scratch_dir("compassd-cli-zero");
  ChildProcess check({kBin + "/compassd", "--check-config", "/dev/zero"}, dir + "/out", dir + "/err");
  EXPECT_EQ(exit_code(check.wait(10s)), 2);
  EXPECT_NE(read_file(dir + "/err").find("/dev/zero: (file): not a regular file"), std::string::npos) << read_file(dir + "/err");
  fs::remove_all(dir);
}

TEST(CompassdCli, NoDevicesSaysHowToAddOneInOneLineAndKeepsRunning) {
  const std::string dir = scratch_dir("compassd-cli-empty");
  { std::ofstream(dir + "/empty.toml") << "# nothing yet\n"; }
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{}, std::vector<std::string>{"--config", dir + "/empty.toml"}}) {
    std::vector<std::string> argv = {kBin + "/compassd", "--hostname", "cli" + std::to_string(getpid())};
    argv.insert(argv.end(), args.begin(), args.end());
    ChildProcess d(argv, dir + "/out", dir + "/err", {{"CYCLONEDDS_URI", kLoopback}});
    ASSERT_TRUE(wait_until([&] { return read_file(dir + "/err").find("compassd ready") != std::string::npos; }, 10s))
        << read_file(dir + "/err");
    std::this_thread::sleep_for(500ms);  // long enough to notice an exit
    EXPECT_TRUE(d.running()) << read_file(dir + "/err");
    const std::string err = read_file(dir + "/err");
    std::size_t lines = 0;
    for (std::size_t pos = 0; (pos = err.find("no devices configured", pos)) != std::string::npos; ++pos) ++lines;
    EXPECT_EQ(lines, 1u) << err;
    const auto at = err.find("no devices configured");
    const std::string hint = err.substr(at, err.find('\n', at) - at);
    EXPECT_NE(hint.find("[[device]]"), std::string::npos) << hint;
    EXPECT_NE(hint.find("--simulate"), std::string::npos) << hint;
    d.signal(SIGTERM);
    EXPECT_EQ(exit_code(d.wait(10s)), 0);
  }
  fs::remove_all(dir);
}

// Under ctest every test has a network namespace of its own (tests/common/isolated_netns.sh): its
// DDS traffic on loopback meets no other test and no other program.
TEST(TestIsolation, ThisTestRunsInANetworkNamespaceOfItsOwn) {
  const char* netns = std::getenv("COMPASS_TEST_NETNS");
  if (netns == nullptr) GTEST_SKIP() << "not started by ctest";
  if (std::string(netns) == "shared") GTEST_SKIP() << "no network namespace could be made here";
  // The parent is ctest itself (the wrapper execs), in the namespace every other program shares.
  EXPECT_NE(fs::read_symlink("/proc/self/ns/net"), fs::read_symlink("/proc/" + std::to_string(getppid()) + "/ns/net"));
  std::vector<std::string> interfaces;
  if (struct if_nameindex* all = if_nameindex()) {
    for (const struct if_nameindex* i = all; i->if_index != 0; ++i) interfaces.push_back(i->if_name);
    if_freenameindex(all);
  }
  EXPECT_EQ(interfaces, std::vector<std::string>{"lo"});
}
