// deploy/cyclonedds/lan.xml, the production profile, exercised where multicast is allowed: inside
// a network namespace this test makes itself (`unshare -n` with a veth pair in it).
// Cyclone must accept the profile, and two processes must discover each other with it (SPDP
// multicast) and exchange a DeviceInfo. Skipped when namespaces cannot be made here.
#include "bridge/bridge_domain.hpp"
#include "bridge/device_publisher.hpp"

#include <gtest/gtest.h>

#include "run_command.hpp"
#include "skip_exit.hpp"

#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

namespace {

struct Result {
  int rc = -1;
  std::string out;
};

Result run(const std::string& cmd) {
  const auto c = compass::test::run_command(cmd);
  return {c.exit_code, c.out};
}

std::string lan_uri() { return std::string("file://") + COMPASS_SOURCE_DIR + "/deploy/cyclonedds/lan.xml"; }

// sh -c script inside a fresh network namespace with a veth pair (va 10.77.0.1, vb 10.77.0.2) as
// its "LAN" and a route for the multicast range. (Cyclone does not use multicast on lo, and the
// namespace has no default route; both processes pick the same first interface.)
Result in_namespace(const std::string& script) {
  const std::string setup =
      "ip link set lo up && ip link add va type veth peer name vb && ip addr add 10.77.0.1/24 dev va && "
      "ip addr add 10.77.0.2/24 dev vb && ip link set va up && ip link set vb up && "
      "ip route add 239.0.0.0/8 dev va && "
      // Cyclone skips interfaces that are not running (operstate UP comes up to a second after the
      // carrier, by the kernel's linkwatch): wait for it, at most 5 s.
      "for i in $(seq 100); do ip link show va | grep -q \"state UP\" && ip link show vb | grep -q \"state UP\" && break; "
      "sleep 0.05; done";
  // "|| exit": the script may end a command with '&', which must not put the set-up in the background.
  return run("unshare -n sh -c '" + setup + " || exit 97; " + script + "' 2>&1");
}

bool namespaces_available() {
  return run("command -v ip >/dev/null && unshare -n sh -c 'ip link add va type veth peer name vb' 2>/dev/null").rc == 0;
}

const char* self_path = nullptr;

TEST(LanHelper, PublishDeviceInfo) {
  if (std::getenv("COMPASS_LAN_HELPER") == nullptr) GTEST_SKIP() << "helper for LanProfile, run by it";
  compass::bridge::BridgeDomain domain;
  compass::bridge::DevicePublisherSettings s;
  s.device_id = "lan/helper";
  compass::bridge::DevicePublisher pub(domain, s);
  compass_msg_DeviceInfo info{};
  std::strcpy(info.device_name, "helper");
  pub.publish(info);
  std::this_thread::sleep_for(std::chrono::seconds(6));
}

TEST(LanProfile, IsAcceptedByCyclone) {
  if (!namespaces_available()) GTEST_SKIP() << "cannot create a network namespace here";
  const Result r = in_namespace("CYCLONEDDS_URI=" + lan_uri() + " " + COMPASS_BIN_DIR +
                                "/compass-echo --count 1 --timeout 0.5");
  EXPECT_EQ(r.rc, 1) << r.out;  // nothing to receive, but it ran
  EXPECT_EQ(r.out.find("config:"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("Error"), std::string::npos) << r.out;
}

TEST(LanProfile, TwoProcessesDiscoverEachOtherByMulticast) {
  if (!namespaces_available()) GTEST_SKIP() << "cannot create a network namespace here";
  const std::string env = "CYCLONEDDS_URI=" + lan_uri();
  const std::string helper = env + " COMPASS_LAN_HELPER=1 " + self_path +
                             " --gtest_filter=LanHelper.PublishDeviceInfo >/dev/null 2>&1 &";
  const std::string echo = env + " " + COMPASS_BIN_DIR + "/compass-echo --topic device_info --json --count 1 --timeout 10";
  const Result r = in_namespace(helper + " " + echo + "; rc=$?; wait; exit $rc");
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("\"device_id\":\"lan/helper\""), std::string::npos) << r.out;
}

}  // namespace

int main(int argc, char** argv) {
  self_path = argv[0];
  ::testing::InitGoogleTest(&argc, argv);
  compass::test::leave_out_unless_filtered("LanHelper.*");
  return compass::test::skip_aware_exit(RUN_ALL_TESTS());
}
