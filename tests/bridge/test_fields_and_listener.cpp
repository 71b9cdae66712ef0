// The member lists of bridge/sample_fields.hpp against idl/compass.idl (a member added to the IDL
// and not to the lists fails here), and the Asio listener: Cyclone's threads only post, handlers
// run on the io_context's thread, posts are coalesced, and nothing runs after destruction.
#include "bridge/bridge_domain.hpp"
#include "bridge/dds/asio_listener.hpp"
#include "bridge/dds/reader.hpp"
#include "bridge/device_publisher.hpp"
#include "bridge/qos_profiles.hpp"
#include "bridge/sample_format.hpp"
#include "dds_wait.hpp"
#include "loopback_env.hpp"

#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <future>
#include <limits>
#include <map>
#include <regex>
#include <sstream>
#include <thread>

namespace compass {
namespace {

std::map<std::string, std::vector<std::string>> idl_members() {
  std::ifstream in(std::string(COMPASS_SOURCE_DIR) + "/idl/compass.idl");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = std::regex_replace(ss.str(), std::regex("//[^\n]*"), "");
  std::map<std::string, std::vector<std::string>> out;
  const std::regex st(R"(@appendable struct (\w+) \{([^}]*)\};)");
  const std::regex member(R"((\w+)\s*(\[\d+\])?\s*$)");
  for (std::sregex_iterator it(text.begin(), text.end(), st), end; it != end; ++it) {
    std::vector<std::string> names;
    std::stringstream body((*it)[2].str());
    for (std::string decl; std::getline(body, decl, ';');) {
      std::smatch m;
      if (std::regex_search(decl, m, member)) names.push_back(m[1]);
    }
    out[(*it)[1]] = names;
  }
  return out;
}

template <class T>
std::vector<std::string> listed() {
  std::vector<std::string> names;
  T s{};
  bridge::fields::for_each_field(s, [&](const char* n, const auto&) { names.push_back(n); });
  return names;
}

TEST(SampleFields, ListEveryIdlMemberInOrder) {
  const auto idl = idl_members();
  ASSERT_EQ(idl.size(), 9u);
  EXPECT_EQ(listed<compass_msg_Attitude>(), idl.at("Attitude"));
  EXPECT_EQ(listed<compass_msg_RawImu>(), idl.at("RawImu"));
  EXPECT_EQ(listed<compass_msg_RawMag>(), idl.at("RawMag"));
  EXPECT_EQ(listed<compass_msg_Environment>(), idl.at("Environment"));
  EXPECT_EQ(listed<compass_msg_DeviceInfo>(), idl.at("DeviceInfo"));
  EXPECT_EQ(listed<compass_msg_DeviceStatus>(), idl.at("DeviceStatus"));
  EXPECT_EQ(listed<compass_msg_Calibration>(), idl.at("Calibration"));
  EXPECT_EQ(listed<compass_msg_CommandRequest>(), idl.at("CommandRequest"));
  EXPECT_EQ(listed<compass_msg_CommandReply>(), idl.at("CommandReply"));
}

TEST(SampleFormat, JsonAndTextUseIdlNamesAndEnumNames) {
  compass_msg_Attitude a{};
  std::strcpy(a.device_id, "h/x");
  a.source = compass_msg_HOST;
  a.q_body_to_enu[0] = 1.0;
  a.heading_true_deg = std::numeric_limits<double>::quiet_NaN();
  const auto j = bridge::to_json(a);
  EXPECT_EQ(j["device_id"], "h/x");
  EXPECT_EQ(j["source"], "HOST");
  EXPECT_EQ(j["q_body_to_enu"].size(), 4u);
  EXPECT_TRUE(j["heading_true_deg"].is_null());
  const std::string t = bridge::to_text(a);
  EXPECT_NE(t.find("source: HOST\n"), std::string::npos);
  EXPECT_NE(t.find("q_body_to_enu:\n- 1.0\n- 0.0\n"), std::string::npos) << t;
  EXPECT_NE(t.find("heading_true_deg: nan\n"), std::string::npos);
  compass_msg_DeviceStatus st{};
  st.last_error[0] = static_cast<char>(0xff);  // not UTF-8: replaced, not thrown
  EXPECT_NO_THROW((void)bridge::json_line(bridge::to_json(st)));
}

TEST(AsioListener, PostsIntoTheExecutorAndCoalesces) {
  test::use_loopback_dds();
  bridge::BridgeDomain domain(test::test_domain_settings());
  dds::Reader<compass_msg_RawImu> reader(domain.participant(), domain.raw_imu(), bridge::qos_profiles::telemetry_reader());

  boost::asio::io_context io;
  auto guard = boost::asio::make_work_guard(io);
  std::thread io_thread([&] { io.run(); });
  std::atomic<int> taken{0};
  std::atomic<bool> wrong_thread{false};
  auto listener = std::make_unique<dds::AsioReaderListener>(reader.handle(), io.get_executor(), [&] {
    if (std::this_thread::get_id() != io_thread.get_id()) wrong_thread = true;
    taken += static_cast<int>(reader.take().size());
  });

  bridge::DevicePublisherSettings ps;
  ps.device_id = "h/a";
  bridge::DevicePublisher pub(domain, ps);
  compass_msg_RawImu s{};
  for (int i = 0; i < 200; ++i) {
    s.frame_seq = static_cast<uint16_t>(i);
    pub.publish(s);
  }
  // keep-last 8 per instance: at least the newest 8 are there; every one taken was posted.
  EXPECT_TRUE(test::eventually([&] { return taken.load() >= 8 && listener->notifications() > 0; }));
  EXPECT_FALSE(wrong_thread.load());
  EXPECT_LE(listener->posts(), listener->notifications());

  // After destruction no handler runs, even for data arriving later.
  std::promise<void> destroyed;
  boost::asio::post(io, [&] {
    listener.reset();
    destroyed.set_value();
  });
  destroyed.get_future().wait();
  const int before = taken.load();
  pub.publish(s);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(taken.load(), before);
  guard.reset();
  io.stop();
  io_thread.join();
}

}  // namespace
}  // namespace compass
