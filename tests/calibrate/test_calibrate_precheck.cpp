// compass-calibrate checks before anyone turns a compass: a device that is not on the domain ends
// the run at once with a hint, and a daemon without commands is named (with how to start it) before
// collecting; with --yes that is an error, since the result could not be applied.
#include <gtest/gtest.h>

#include <chrono>

#include "../integration/child_process.hpp"
#include "../integration/test_env.hpp"

using namespace compass::test;
using namespace std::chrono_literals;

TEST(CompassCalibratePrecheck, AMissingDeviceIsReportedAtOnce) {
  const std::string dir = scratch_dir("calibrate-precheck-missing");
  const auto t0 = std::chrono::steady_clock::now();
  ChildProcess cal({kBin + "/compass-calibrate", "--device", "nosuch" + std::to_string(getpid()), "--duration", "60"},
                   dir + "/cal.out", dir + "/cal.err", {{"CYCLONEDDS_URI", kLoopback}});
  const auto st = cal.wait(30s);
  ASSERT_TRUE(st);
  EXPECT_EQ(WEXITSTATUS(*st), 2);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 20s);  // not the 60 s of collecting
  EXPECT_NE(read_file(dir + "/cal.err").find("no device 'nosuch"), std::string::npos) << read_file(dir + "/cal.err");
}

TEST(CompassCalibratePrecheck, CommandsOffIsSaidBeforeCollecting) {
  const std::string dir = scratch_dir("calibrate-precheck-commands");
  const std::string host = "pre" + std::to_string(getpid());  // apart from other runs on the domain
  ChildProcess daemon({kBin + "/compassd", "--simulate", "1", "--hostname", host}, dir + "/compassd.out",
                      dir + "/compassd.err", {{"CYCLONEDDS_URI", kLoopback}});
  ASSERT_GT(daemon.pid(), 0);
  // The device may need a moment to appear: poll until the check finds it.
  std::string err;
  int status = -1;
  ASSERT_TRUE(wait_until(
      [&] {
        ChildProcess cal({kBin + "/compass-calibrate", "--device", host + "/sim0", "--yes", "--duration", "60"},
                         dir + "/cal.out", dir + "/cal.err", {{"CYCLONEDDS_URI", kLoopback}});
        const auto st = cal.wait(30s);
        status = st ? WEXITSTATUS(*st) : -1;
        err = read_file(dir + "/cal.err");
        return err.find("no device") == std::string::npos;
      },
      40s))
      << err;
  EXPECT_EQ(status, 2) << err;
  EXPECT_NE(err.find("does not accept commands"), std::string::npos) << err;
  EXPECT_NE(err.find("--commands"), std::string::npos) << err;
  EXPECT_EQ(err.find("Turn the compass"), std::string::npos) << "it must not ask for turning first:\n" << err;
}
