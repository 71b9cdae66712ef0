// max_blocking_time 0 in practice: a subscriber process frozen with SIGSTOP must not make the
// writers block. A blocking writer would wait up to Cyclone's default 100 ms per write; the bound
// below is two orders of magnitude looser than what a non-blocking writer needs, so it does not
// measure speed, only that no write waits for the stuck reader.
#include "bridge/bridge_domain.hpp"
#include "bridge/device_publisher.hpp"
#include "dds_wait.hpp"
#include "loopback_env.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>

namespace compass {
namespace {

pid_t start_echo(const std::string& topic) {
  const std::string domain = std::to_string(test::test_domain());  // the parent's pid, not the child's
  const pid_t pid = fork();
  if (pid == 0) {
    const int devnull = open("/dev/null", O_WRONLY);
    dup2(devnull, 1);
    const std::string bin = std::string(COMPASS_BIN_DIR) + "/compass-echo";
    execl(bin.c_str(), bin.c_str(), "--topic", topic.c_str(), "--json", "--timeout", "60", "--domain", domain.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

TEST(StuckReader, WritersNeverBlockOnAStoppedSubscriber) {
  test::use_loopback_dds();
  bridge::BridgeDomain domain(test::test_domain_settings());
  bridge::DevicePublisherSettings s;
  s.device_id = "hostA/sim0";
  bridge::DevicePublisher a(domain, s);
  s.device_id = "hostA/sim1";
  bridge::DevicePublisher b(domain, s);

  const pid_t echo = start_echo("raw_imu");
  ASSERT_GT(echo, 0);
  ASSERT_TRUE(test::eventually([&] { return a.matched_readers_raw_imu() > 0 && b.matched_readers_raw_imu() > 0; },
                               std::chrono::seconds(15)));
  ASSERT_EQ(kill(echo, SIGSTOP), 0);

  constexpr int kSamples = 20000;  // per device: ~90 s of raw IMU at 224 Hz, far beyond any history
  compass_msg_RawImu imu{};
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < kSamples; ++i) {
    imu.frame_seq = static_cast<uint16_t>(i);
    a.publish(imu);
    b.publish(imu);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  kill(echo, SIGCONT);
  kill(echo, SIGTERM);
  int status = 0;
  waitpid(echo, &status, 0);

  const auto ca = a.counters(), cb = b.counters();
  std::printf("%d writes per device to a stopped subscriber: %.3f s, timeouts %llu + %llu\n", kSamples, seconds,
              static_cast<unsigned long long>(ca.write_timeouts), static_cast<unsigned long long>(cb.write_timeouts));
  EXPECT_EQ(ca.samples_written + ca.write_timeouts, static_cast<uint64_t>(kSamples));
  EXPECT_EQ(cb.samples_written + cb.write_timeouts, static_cast<uint64_t>(kSamples));
  EXPECT_EQ(ca.write_errors + cb.write_errors, 0u);
  // 40000 writes blocking 100 ms each would take over an hour; allow 60 s for a loaded CI machine.
  EXPECT_LT(seconds, 60.0);
}

}  // namespace
}  // namespace compass
