// One world frame end to end: compassd --simulate with [location] at a place of large declination.
// Both attitudes of every device are published true-north, flagged ATTITUDE_TRUE_HEADING, with the
// same declination, their quaternions agree, and device_status shows no divergence (before, the
// declination itself was reported as one, with a permanent warning).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "bridge/sample_mapper.hpp"
#include "child_process.hpp"
#include "subscriber.hpp"
#include "test_env.hpp"

using namespace compass::test;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {
double angle_deg(const double a[4], const double b[4]) {
  double dot = 0;
  for (int i = 0; i < 4; ++i) dot += a[i] * b[i];
  return 2.0 * std::acos(std::fmin(1.0, std::fabs(dot))) * 180.0 / M_PI;
}
}  // namespace

TEST(CompassdFrame, WithALocationBothSourcesShareOneTrueNorthFrameAndDoNotDiverge) {
  setenv("CYCLONEDDS_URI", kLoopback.c_str(), 1);
  const std::string dir = scratch_dir("compassd-frame");
  // Device ids carry the pid: other work trees may run the same test on the same loopback domain.
  const std::string host = "frame" + std::to_string(getpid());
  const std::string config = dir + "/compassd.toml";
  // Anchorage: WMM2025 declination about +14 degrees; the simulator's field is made there too.
  // Like with like: host fusion applies the device's calibration and nothing it learnt in the run,
  // which on these uncalibrated units would make the host right where the device is not.
  std::ofstream(config) << "[location]\nlatitude_deg = 61.2\nlongitude_deg = -149.9\nheight_m = 40.0\n"
                        << "[device_defaults]\nin_run_calibration = \"off\"\n";
  ChildProcess daemon({kBin + "/compassd", "--simulate", "2", "--config", config, "--hostname", host,
                       "--sim-arg=--lat", "--sim-arg=61.2", "--sim-arg=--lon", "--sim-arg=-149.9", "--sim-arg=--seed",
                       "--sim-arg=7"},
                      dir + "/compassd.out", dir + "/compassd.err", {{"CYCLONEDDS_URI", kLoopback}});
  ASSERT_GT(daemon.pid(), 0);
  Subscriber sub;
  const std::string ids[] = {host + "/sim0", host + "/sim1"};
  ASSERT_TRUE(wait_until([&] { return sub.streaming(ids[0]) && sub.streaming(ids[1]); }, 20s))
      << read_file(dir + "/compassd.err");
  // Let both estimators converge, then keep what arrives over the next stretch (polled, so a loaded
  // machine only makes it take longer).
  ASSERT_TRUE(wait_until([&] { sub.poll(); return sub.device[ids[0]].size() > 300 && sub.device[ids[1]].size() > 300; }, 20s));
  for (const auto& id : ids) {
    sub.host[id].clear();
    sub.device[id].clear();
  }
  ASSERT_TRUE(wait_until([&] {
    sub.poll();
    return sub.device[ids[0]].size() > 600 && sub.device[ids[1]].size() > 600 && sub.host[ids[0]].size() > 600 &&
           sub.host[ids[1]].size() > 600 && std::isfinite(sub.status[ids[0]].divergence_deg) && std::isfinite(sub.status[ids[1]].divergence_deg);
  }, 30s));

  for (const auto& id : ids) {
    const auto& dev = sub.device[id];
    const auto& hst = sub.host[id];
    const double declination = hst.back().declination_deg;
    EXPECT_NEAR(declination, 14.0, 2.0) << id << ": WMM declination at the configured place";
    std::size_t pairs = 0;
    double worst_q = 0, worst_true = 0;
    std::size_t j = 0;
    for (const auto& d : dev) {
      ASSERT_TRUE(d.flags & compass_msg_ATTITUDE_TRUE_HEADING) << id;
      EXPECT_DOUBLE_EQ(d.declination_deg, declination) << id << ": the device's attitude uses the host's declination";
      const auto e = compass::bridge::euler_from_quaternion(d.q_body_to_enu);
      EXPECT_NEAR(std::remainder(e.heading_deg - d.heading_true_deg, 360.0), 0.0, 1e-6) << id << ": q_body_to_enu is true ENU";
      while (j < hst.size() && hst[j].device_time_us + 5000 < d.device_time_us) ++j;
      if (j == hst.size() || hst[j].device_time_us > d.device_time_us + 5000) continue;
      ASSERT_TRUE(hst[j].flags & compass_msg_ATTITUDE_TRUE_HEADING) << id;
      worst_q = std::max(worst_q, angle_deg(d.q_body_to_enu, hst[j].q_body_to_enu));
      worst_true = std::max(worst_true, std::fabs(std::remainder(d.heading_true_deg - hst[j].heading_true_deg, 360.0)));
      EXPECT_FALSE(d.flags & compass_msg_ATTITUDE_DIVERGENCE) << id;
      EXPECT_FALSE(hst[j].flags & compass_msg_ATTITUDE_DIVERGENCE) << id;
      ++pairs;
    }
    const auto& st = sub.status[id];
    std::printf("%s: declination %.2f deg, %zu pairs, largest quaternion angle %.3f deg, true heading %.3f deg; "
                "device_status divergence_deg %.3f warning %d\n",
                id.c_str(), declination, pairs, worst_q, worst_true, st.divergence_deg, int(st.divergence_warning));
    EXPECT_GT(pairs, 300u) << id;
    EXPECT_LT(worst_q, 5.0) << id;
    EXPECT_LT(st.divergence_deg, 5.0) << id;
    EXPECT_FALSE(st.divergence_warning) << id;
  }
  daemon.signal(SIGTERM);
  EXPECT_TRUE(daemon.wait(5s));
  fs::remove_all(dir);
}
