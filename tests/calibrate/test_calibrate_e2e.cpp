// compass-calibrate end to end: compass-sim (random tumbles, 4x speed) -> compassd -> DDS ->
// compass-calibrate --yes. The fit passes on the live stream; then SET_CALIBRATION and
// CALIBRATION_STORE go through compassd and the device must report the new id (exit 0). While the
// daemon does not forward SET_CALIBRATION, compass-calibrate says so and exits 3.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace {

const std::string kBin = COMPASS_BIN_DIR;

pid_t spawn(const std::vector<std::string>& args, const std::string& out, const std::string& err) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  if (posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ) != 0) pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

}  // namespace

TEST(CompassCalibrateE2E, CalibratesALiveSimulatedCompassThroughCompassd) {
  setenv("CYCLONEDDS_URI", "file://" COMPASS_SOURCE_DIR "/deploy/cyclonedds/loopback.xml", 1);
  const std::string dir = (std::filesystem::temp_directory_path() / ("calibrate-e2e-" + std::to_string(getpid()))).string();
  std::filesystem::create_directories(dir);
  const std::string config = dir + "/compassd.toml";
  // A DDS domain of its own: other tests' daemons (also "sim0") run beside this one under ctest -j.
  { std::ofstream(config) << "[commands]\nenabled = true\n[dds]\ndomain = 57\n"; }
  // Two devices, and the one to calibrate named by its name: only sim0's samples may be used.
  const pid_t daemon = spawn({kBin + "/compassd", "--simulate", "2", "--config", config, "--hostname", "cal", "--sim-arg=--profile",
                              "--sim-arg=random", "--sim-arg=--speed", "--sim-arg=4", "--sim-arg=--seed", "--sim-arg=5"},
                             dir + "/compassd.out", dir + "/compassd.err");
  ASSERT_GT(daemon, 0);
  const std::string cmd = kBin + "/compass-calibrate --device sim0 --domain 57 --duration 40 --min-duration 25 --yes --json --plot " +
                          dir + "/plot.svg --latitude 45.75 --longitude 126.65 --height 150 2>" + dir + "/cal.err";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  std::array<char, 8192> buf{};
  while (fgets(buf.data(), int(buf.size()), p)) out += buf.data();
  const int st = pclose(p);
  kill(daemon, SIGTERM);
  int ds = 0;
  waitpid(daemon, &ds, 0);
  ASSERT_TRUE(WIFEXITED(st));
  const int status = WEXITSTATUS(st);
  ASSERT_FALSE(out.empty()) << "compass-calibrate printed nothing; exit " << status;
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j["device_id"], "cal/sim0");
  EXPECT_GT(j["mag_samples"].get<int>(), 2000);
  EXPECT_GT(j["imu_samples"].get<int>(), 5000);
  EXPECT_TRUE(j["pass"].get<bool>()) << out;
  EXPECT_GT(j["coverage"].get<double>(), 0.7);
  EXPECT_LT(j["residual_ut"].get<double>(), 0.5);
  EXPECT_GT(j["heading_change_rms_deg"].get<double>(), 1.0);  // the simulated unit's distortion mattered
  // compassd forwards SET_CALIBRATION and the store: the device must report the new id.
  EXPECT_EQ(status, 0) << j["applied"];
  EXPECT_EQ(j["applied"], "applied");
  EXPECT_TRUE(std::filesystem::exists(dir + "/plot.svg"));
  std::filesystem::remove_all(dir);
}
