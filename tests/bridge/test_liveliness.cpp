// Liveliness, the three ways a daemon's devices can leave: a clean stop disposes and unregisters
// (NOT_ALIVE_DISPOSED at once); a SIGKILLed daemon loses liveliness (NOT_ALIVE_NO_WRITERS within
// the lease, never DISPOSED: the devices are not known to be gone); a pause shorter than the lease
// (SIGSTOP) changes no instance state. The publisher is this test binary re-run as a helper
// process that writes one device's status every 100 ms. Prints how long each transition took.
#include "bridge/bridge_domain.hpp"
#include "bridge/dds/reader.hpp"
#include "bridge/device_publisher.hpp"
#include "bridge/qos_profiles.hpp"
#include "dds_wait.hpp"
#include "loopback_env.hpp"

#include <gtest/gtest.h>

#include "skip_exit.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <optional>
#include <string>
#include <thread>

namespace compass {
namespace {

using namespace std::chrono_literals;
const char* self_path = nullptr;
constexpr const char* kDevice = "dying/sim0";

// Publishes for COMPASS_LIVELINESS_HELPER_SECONDS (then stops cleanly: the publisher disposes and
// unregisters on destruction) or until killed.
TEST(LivelinessHelper, Publish) {
  const char* domain = std::getenv("COMPASS_LIVELINESS_HELPER_DOMAIN");
  if (domain == nullptr) GTEST_SKIP() << "helper for Liveliness, run by it";
  const char* seconds = std::getenv("COMPASS_LIVELINESS_HELPER_SECONDS");
  bridge::BridgeDomainSettings ds;
  ds.domain_id = static_cast<dds_domainid_t>(std::atoi(domain));
  bridge::BridgeDomain d(ds);
  bridge::DevicePublisherSettings s;
  s.device_id = kDevice;
  bridge::DevicePublisher pub(d, s);
  compass_msg_DeviceStatus st{};
  st.link_state = compass_msg_STREAMING;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(seconds != nullptr ? std::atoi(seconds) : 60);
  while (std::chrono::steady_clock::now() < end) {
    pub.publish(st);
    std::this_thread::sleep_for(100ms);
  }
}

class Liveliness : public test::LoopbackDomainTest {
 protected:
  void SetUp() override {
    LoopbackDomainTest::SetUp();
    reader_ = std::make_unique<dds::Reader<compass_msg_DeviceStatus>>(domain_->participant(), domain_->device_status(),
                                                                      bridge::qos_profiles::state_reader());
  }
  void TearDown() override {
    if (pid_ > 0) {
      kill(pid_, SIGCONT);
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
  }

  // Starts the helper and waits for its first sample.
  void start_helper(int seconds) {
    const std::string domain = std::to_string(test::test_domain()), secs = std::to_string(seconds);
    pid_ = fork();
    if (pid_ == 0) {
      setenv("COMPASS_LIVELINESS_HELPER_DOMAIN", domain.c_str(), 1);
      setenv("COMPASS_LIVELINESS_HELPER_SECONDS", secs.c_str(), 1);
      execl(self_path, self_path, "--gtest_filter=LivelinessHelper.*", static_cast<char*>(nullptr));
      _exit(127);
    }
    ASSERT_GT(pid_, 0);
    ASSERT_TRUE(test::eventually([&] { return !take_states().empty() && state_ == DDS_IST_ALIVE; }, 15s));
  }

  // Takes what arrived; remembers every instance state seen for the device.
  std::vector<dds_instance_state_t> take_states() {
    std::vector<dds_instance_state_t> seen;
    for (auto& s : reader_->take()) {
      if (std::string(s.data.device_id) != kDevice) continue;
      state_ = s.info.instance_state;
      seen.push_back(state_);
    }
    return seen;
  }

  // Waits until the instance is no longer alive; the seconds it took, or nullopt.
  std::optional<double> wait_not_alive(std::chrono::seconds timeout) {
    const auto from = std::chrono::steady_clock::now();
    if (!test::eventually([&] { return take_states(), state_ != DDS_IST_ALIVE; }, timeout)) return std::nullopt;
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - from).count();
  }

  std::unique_ptr<dds::Reader<compass_msg_DeviceStatus>> reader_;
  dds_instance_state_t state_ = DDS_IST_ALIVE;
  pid_t pid_ = -1;
};

TEST_F(Liveliness, ACleanStopDisposesAtOnce) {
  ASSERT_NO_FATAL_FAILURE(start_helper(2));
  int status = 0;
  ASSERT_EQ(waitpid(pid_, &status, 0), pid_);
  pid_ = -1;
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  const auto seconds = wait_not_alive(5s);
  ASSERT_TRUE(seconds);
  std::printf("device of a cleanly stopped daemon gone %.2f s after its exit\n", *seconds);
  EXPECT_EQ(state_, DDS_IST_NOT_ALIVE_DISPOSED);
}

TEST_F(Liveliness, AKilledDaemonsDevicesHaveNoWritersNotDisposed) {
  ASSERT_NO_FATAL_FAILURE(start_helper(120));
  ASSERT_EQ(kill(pid_, SIGKILL), 0);
  waitpid(pid_, nullptr, 0);
  pid_ = -1;
  const auto seconds = wait_not_alive(30s);
  ASSERT_TRUE(seconds);
  std::printf("device of a SIGKILLed daemon gone after %.2f s (instance state %d)\n", *seconds, static_cast<int>(state_));
  EXPECT_EQ(state_, DDS_IST_NOT_ALIVE_NO_WRITERS);
  // Within the liveliness lease plus slack, well before the 10 s participant lease.
  EXPECT_LT(*seconds, 9.0);
}

TEST_F(Liveliness, APauseShorterThanTheLeaseChangesNothing) {
  ASSERT_NO_FATAL_FAILURE(start_helper(120));
  const auto pause = bridge::qos_profiles::kLivelinessLease / 3;
  ASSERT_EQ(kill(pid_, SIGSTOP), 0);
  std::vector<dds_instance_state_t> seen;
  const auto until = std::chrono::steady_clock::now() + pause;
  while (std::chrono::steady_clock::now() < until) {
    for (auto s : take_states()) seen.push_back(s);
    std::this_thread::sleep_for(5ms);
  }
  ASSERT_EQ(kill(pid_, SIGCONT), 0);
  // A flap would show as a NO_WRITERS sample during the pause or just after it.
  const auto settle = std::chrono::steady_clock::now() + bridge::qos_profiles::kLivelinessLease;
  std::size_t alive_after = 0;
  while (std::chrono::steady_clock::now() < settle) {
    for (auto s : take_states()) {
      seen.push_back(s);
      alive_after += s == DDS_IST_ALIVE;
    }
    std::this_thread::sleep_for(5ms);
  }
  for (auto s : seen) EXPECT_EQ(s, DDS_IST_ALIVE);
  EXPECT_GT(alive_after, 10u) << "the helper publishes again after the pause";
}

// A pause longer than the lease is a lost daemon while it lasts (NO_WRITERS, never DISPOSED), and
// its devices are alive again with its next samples.
TEST_F(Liveliness, APauseLongerThanTheLeaseIsNoWritersThenAliveAgain) {
  ASSERT_NO_FATAL_FAILURE(start_helper(120));
  ASSERT_EQ(kill(pid_, SIGSTOP), 0);
  const auto seconds = wait_not_alive(30s);
  ASSERT_TRUE(seconds);
  std::printf("device of a SIGSTOPped daemon not alive after %.2f s (instance state %d)\n", *seconds, static_cast<int>(state_));
  EXPECT_EQ(state_, DDS_IST_NOT_ALIVE_NO_WRITERS);
  ASSERT_EQ(kill(pid_, SIGCONT), 0);
  EXPECT_TRUE(test::eventually([&] { return take_states(), state_ == DDS_IST_ALIVE; }, 10s));
}

}  // namespace
}  // namespace compass

int main(int argc, char** argv) {
  compass::self_path = argv[0];
  ::testing::InitGoogleTest(&argc, argv);
  compass::test::leave_out_unless_filtered("LivelinessHelper.*");
  return compass::test::skip_aware_exit(RUN_ALL_TESTS());
}
