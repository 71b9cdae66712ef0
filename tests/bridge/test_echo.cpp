// compass-echo as a separate process against test writers in this one (two processes, loopback):
// JSON lines with IDL names, --count/--timeout exit codes, --device by id and by name, --topic all,
// the readable default.
#include "bridge/bridge_domain.hpp"
#include "bridge/device_publisher.hpp"
#include "dds_wait.hpp"
#include "loopback_env.hpp"
#include "run_command.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <cstdio>
#include <cstring>
#include <memory>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace compass {
namespace {

struct Run {
  int exit_code = -1;
  std::string out;
  std::vector<nlohmann::json> json_lines() const {
    std::vector<nlohmann::json> v;
    std::istringstream in(out);
    for (std::string line; std::getline(in, line);) v.push_back(nlohmann::json::parse(line));
    return v;
  }
};

// Starts compass-echo with args; `while_running` runs after the process started.
template <class F>
Run run_echo(const std::string& args, F&& while_running) {
  const std::string cmd = std::string(COMPASS_BIN_DIR) + "/compass-echo --domain " +
                          std::to_string(test::test_domain()) + " " + args;
  const auto c = test::run_command(cmd, while_running);
  Run r;
  r.exit_code = c.exit_code;
  r.out = c.out;
  return r;
}
Run run_echo(const std::string& args) {
  return run_echo(args, [] {});
}

class Echo : public test::LoopbackDomainTest {
 protected:
  std::unique_ptr<bridge::DevicePublisher> device(const std::string& id) {
    bridge::DevicePublisherSettings s;
    s.device_id = id;
    return std::make_unique<bridge::DevicePublisher>(*domain_, s);
  }
};

compass_msg_RawImu imu_sample(int i) {
  compass_msg_RawImu s{};
  s.device_time_us = 1000u * static_cast<unsigned>(i);
  s.accel_m_s2[2] = 9.80665;
  s.gyro_rad_s[0] = 0.125 * i;
  s.temperature_c = std::numeric_limits<double>::quiet_NaN();
  s.frame_seq = static_cast<uint16_t>(i);
  return s;
}

TEST_F(Echo, JsonCountStopsAtNAndExitsZero) {
  auto dev = device("hostA/sim0");
  auto r = run_echo("--topic raw_imu --json --count 3 --timeout 20", [&] {
    ASSERT_TRUE(test::eventually([&] { return dev->matched_readers_raw_imu() > 0; }, std::chrono::seconds(15)));
    for (int i = 0; i < 5; ++i) dev->publish(imu_sample(i));
  });
  EXPECT_EQ(r.exit_code, 0) << r.out;
  const auto lines = r.json_lines();
  ASSERT_EQ(lines.size(), 3u) << r.out;
  for (size_t i = 0; i < lines.size(); ++i) {
    EXPECT_EQ(lines[i]["device_id"], "hostA/sim0");
    EXPECT_EQ(lines[i]["frame_seq"], i);
    EXPECT_EQ(lines[i]["gyro_rad_s"][0], 0.125 * static_cast<double>(i));
    EXPECT_EQ(lines[i]["accel_m_s2"][2], 9.80665);
    EXPECT_TRUE(lines[i]["temperature_c"].is_null());  // NaN
    EXPECT_FALSE(lines[i].contains("topic"));          // only under --topic all
  }
}

TEST_F(Echo, NothingArrivingExitsOne) {
  auto r = run_echo("--topic attitude --json --count 1 --timeout 0.5");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "");
}

TEST_F(Echo, FewerThanCountExitsTwo) {
  auto dev = device("hostA/sim0");
  compass_msg_DeviceStatus st{};
  st.link_state = compass_msg_STREAMING;
  dev->publish(st);  // TRANSIENT_LOCAL: echo, joining later, still gets it
  auto r = run_echo("--topic device_status --json --count 2 --timeout 3");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  const auto lines = r.json_lines();
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0]["link_state"], "STREAMING");  // enums as names
}

TEST_F(Echo, DeviceFilterTakesAnIdOrAName) {
  auto a = device("hostA/sim0");
  auto b = device("mast-compass");  // explicit id: the name is only in DeviceInfo
  compass_msg_DeviceInfo info{};
  std::strcpy(info.device_name, "mast");
  b->publish(info);
  compass_msg_DeviceStatus st{};
  st.frames_ok = 1;
  a->publish(st);
  st.frames_ok = 2;
  b->publish(st);
  auto by_name = run_echo("--topic device_status --json --device mast --count 1 --timeout 10");
  EXPECT_EQ(by_name.exit_code, 0) << by_name.out;
  ASSERT_EQ(by_name.json_lines().size(), 1u);
  EXPECT_EQ(by_name.json_lines()[0]["device_id"], "mast-compass");
  auto by_suffix = run_echo("--topic device_status --json --device sim0 --count 1 --timeout 10");
  ASSERT_EQ(by_suffix.json_lines().size(), 1u);
  EXPECT_EQ(by_suffix.json_lines()[0]["frames_ok"], 1);
  auto by_id = run_echo("--topic device_status --json --device hostA/sim0 --count 2 --timeout 1.5");
  EXPECT_EQ(by_id.exit_code, 2);  // only one of the two devices matches
}

TEST_F(Echo, AllAddsTheTopicAndTheDefaultIsReadable) {
  auto dev = device("hostA/sim0");
  compass_msg_DeviceInfo info{};
  std::strcpy(info.device_name, "sim0");
  info.imu_rate_hz = 224.2;
  dev->publish(info);
  compass_msg_Calibration cal{};
  cal.calibration_id = 9;
  dev->publish(cal);
  auto all = run_echo("--json --count 2 --timeout 10");
  EXPECT_EQ(all.exit_code, 0) << all.out;
  std::set<std::string> topics;
  for (const auto& j : all.json_lines()) topics.insert(j["topic"].get<std::string>());
  EXPECT_EQ(topics, (std::set<std::string>{"device_info", "calibration"}));

  auto text = run_echo("--topic device_info --count 1 --timeout 10");
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("device_id: 'hostA/sim0'\n"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("imu_rate_hz: 224.2\n"), std::string::npos);
  EXPECT_NE(text.out.find("unique_id:\n- 0\n"), std::string::npos);
  EXPECT_NE(text.out.find("reset_cause: 0\n"), std::string::npos);
  EXPECT_EQ(text.out.substr(text.out.size() - 4), "---\n");
}

TEST_F(Echo, UsageErrorsExit64) {
  EXPECT_EQ(run_echo("--topic nosuch 2>/dev/null").exit_code, 64);
  EXPECT_EQ(run_echo("--count 0 2>/dev/null").exit_code, 64);
}

}  // namespace
}  // namespace compass
