// The own types are appendable: a program built from an older member list of compass/device_status
// (compat/device_status_v1.idl, run as the separate program status_v1_peer) and one built from the
// current list both receive from the current publisher, and the current reader receives from the
// old publisher with the appended members read as zero.
#include "bridge/bridge_domain.hpp"
#include "bridge/dds/reader.hpp"
#include "bridge/device_publisher.hpp"
#include "bridge/qos_profiles.hpp"
#include "dds_wait.hpp"
#include "loopback_env.hpp"
#include "run_command.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>

namespace compass {
namespace {

namespace qp = bridge::qos_profiles;

std::string run(const std::string& command) { return test::run_command(command).out; }

std::string peer(const std::string& args) {
  return run(std::string(COMPASS_BIN_DIR) + "/status_v1_peer " + args + " 2>&1");
}

class TypesCompat : public test::LoopbackDomainTest {
 protected:
  std::string domain_arg() const { return std::to_string(test::test_domain()); }
};

TEST_F(TypesCompat, OldAndNewSubscribersBothReceiveFromTheNewPublisher) {
  bridge::DevicePublisherSettings ps;
  ps.device_id = "hostA/compat";
  bridge::DevicePublisher pub(*domain_, ps);
  dds::Reader<compass_msg_DeviceStatus> current(domain_->participant(), domain_->device_status(),
                                                qp::state_reader());
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    while (!stop) {
      compass_msg_DeviceStatus s{};
      std::snprintf(s.device_id, sizeof s.device_id, "%s", "hostA/compat");
      s.link_state = compass_msg_STREAMING;
      s.frames_ok = 4242;
      s.calibration_state = compass_msg_LOADED;
      s.commands_accepted = true;
      s.foreign_writers = 3;
      s.in_run_calibration = compass_msg_IN_RUN_CONVERGED;
      pub.publish(s);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  const std::string old_reader = peer("read " + domain_arg() + " 3 hostA/compat");
  bool got_current = false;
  compass_msg_DeviceStatus last{};
  for (const auto& s : current.take()) {
    if (!s.info.valid_data) continue;
    got_current = true;
    last = s.data;
  }
  stop = true;
  writer.join();

  unsigned received = 0;
  unsigned long long frames_ok = 0;
  ASSERT_EQ(std::sscanf(old_reader.c_str(), "received %u frames_ok=%llu", &received, &frames_ok), 2) << old_reader;
  EXPECT_GT(received, 0u) << old_reader;
  EXPECT_EQ(frames_ok, 4242u);
  ASSERT_TRUE(got_current);
  EXPECT_EQ(last.frames_ok, 4242u);
  EXPECT_TRUE(last.commands_accepted);
  EXPECT_EQ(last.foreign_writers, 3u);
  EXPECT_EQ(last.in_run_calibration, compass_msg_IN_RUN_CONVERGED);
}

TEST_F(TypesCompat, NewSubscriberReceivesFromAnOldPublisherWithAppendedMembersZero) {
  dds::Reader<compass_msg_DeviceStatus> current(domain_->participant(), domain_->device_status(),
                                                qp::state_reader());
  std::string out;
  std::thread old_writer([&] { out = peer("write " + domain_arg() + " 3 hostB/old 77"); });
  std::vector<dds::Sample<compass_msg_DeviceStatus>> got;
  test::eventually([&] {
    for (auto& s : current.take())
      if (s.info.valid_data) got.push_back(s);
    return !got.empty();
  });
  old_writer.join();
  ASSERT_FALSE(got.empty()) << out;
  const auto& s = got.back().data;
  EXPECT_STREQ(s.device_id, "hostB/old");
  EXPECT_EQ(s.frames_ok, 77u);
  EXPECT_EQ(s.calibration_state, compass_msg_LOADED);
  EXPECT_FALSE(s.commands_accepted);
  EXPECT_EQ(s.foreign_writers, 0u);
  EXPECT_EQ(s.in_run_calibration, compass_msg_IN_RUN_OFF);
}

}  // namespace
}  // namespace compass
