// [device.nmea]: every key parsed into NmeaConfig; each mistake reported as FILE:LINE:COL: key: problem.
#include <gtest/gtest.h>

#include "config_text.hpp"
#include "service/config.hpp"

using namespace compass::service;

using compass::test::all_errors;
using compass::test::has_error;
using compass::test::parse;

namespace {
const char* kDevice = "[[device]]\nname = \"bow\"\nport = \"/dev/ttyUSB0\"\n";
}  // namespace

TEST(NmeaConfig, AbsentMeansOff) {
  const auto r = parse(kDevice);
  ASSERT_TRUE(r.config) << all_errors(r);
  EXPECT_FALSE(r.config->devices[0].nmea.enabled);
}

TEST(NmeaConfig, EveryKey) {
  const auto r = parse(std::string(kDevice) + R"(
[device.nmea]
udp = ["127.0.0.1:10110", "[::1]:10111", "192.168.1.20:2000"]
tcp = "127.0.0.1:10110"
pty = "/run/compassd/nmea-{name}"
rate_hz = 5
talker = "HE"
sentences = ["HDT", "ROT"]
)");
  ASSERT_TRUE(r.config) << all_errors(r);
  const NmeaConfig& n = r.config->devices[0].nmea;
  EXPECT_TRUE(n.enabled);
  ASSERT_EQ(n.udp.size(), 3u);
  EXPECT_EQ(n.udp[0].address, "127.0.0.1");
  EXPECT_EQ(n.udp[0].port, 10110);
  EXPECT_EQ(n.udp[1].address, "::1");
  EXPECT_EQ(n.udp[1].port, 10111);
  EXPECT_EQ(n.udp[2].text, "192.168.1.20:2000");
  ASSERT_TRUE(n.tcp);
  EXPECT_EQ(n.tcp->port, 10110);
  EXPECT_EQ(n.pty, "/run/compassd/nmea-bow");
  EXPECT_EQ(n.rate_hz, 5.0);
  EXPECT_EQ(n.talker, "HE");
  EXPECT_EQ(n.sentences, (std::vector<std::string>{"HDT", "ROT"}));
}

TEST(NmeaConfig, Defaults) {
  const auto r = parse(std::string(kDevice) + "[device.nmea]\nudp = \"127.0.0.1:10110\"\n");
  ASSERT_TRUE(r.config) << all_errors(r);
  const NmeaConfig& n = r.config->devices[0].nmea;
  ASSERT_EQ(n.udp.size(), 1u);
  EXPECT_FALSE(n.tcp);
  EXPECT_TRUE(n.pty.empty());
  EXPECT_EQ(n.rate_hz, 10.0);
  EXPECT_EQ(n.talker, "HC");
  EXPECT_EQ(n.sentences, (std::vector<std::string>{"HDG", "HDT", "XDR", "ROT"}));
}

TEST(NmeaConfig, MistakesNamePositionKeyAndProblem) {
  const auto r = parse(std::string(kDevice) + R"([device.nmea]
udp = ["localhost:10110", 5, "127.0.0.1:0"]
tcp = "127.0.0.1"
pty = "relative/path"
rate_hz = 500
talker = "hc"
sentences = ["HDT", "GGA", "HDT"]
colour = "red"
)");
  EXPECT_FALSE(r.config);
  const std::string e = all_errors(r);
  EXPECT_TRUE(has_error(r, "test.toml:5:8: device[0].nmea.udp[0]: \"localhost:10110\" is not ADDRESS:PORT")) << e;
  EXPECT_TRUE(has_error(r, "device[0].nmea.udp[1]: expected a string \"ADDRESS:PORT\", got an integer")) << e;
  EXPECT_TRUE(has_error(r, "device[0].nmea.udp[2]: \"127.0.0.1:0\" is not ADDRESS:PORT")) << e;
  EXPECT_TRUE(has_error(r, "test.toml:6:7: device[0].nmea.tcp: \"127.0.0.1\" is not ADDRESS:PORT")) << e;
  EXPECT_TRUE(has_error(r, "test.toml:7:7: device[0].nmea.pty: \"relative/path\" is not an absolute path")) << e;
  EXPECT_TRUE(has_error(r, "test.toml:8:11: device[0].nmea.rate_hz: 500 is out of range [0.1, 50] Hz")) << e;
  EXPECT_TRUE(has_error(r, "test.toml:9:10: device[0].nmea.talker: \"hc\" is not two upper-case letters")) << e;
  EXPECT_TRUE(has_error(r, "device[0].nmea.sentences[1]: not one of \"HDG\", \"HDT\", \"XDR\", \"ROT\"")) << e;
  EXPECT_TRUE(has_error(r, "device[0].nmea.sentences[2]: \"HDT\" is listed twice")) << e;
  EXPECT_TRUE(has_error(r, "test.toml:11:10: device[0].nmea.colour: unknown key")) << e;
}

TEST(NmeaConfig, NeedsAnOutputAndSentences) {
  auto r = parse(std::string(kDevice) + "[device.nmea]\nrate_hz = 2\n");
  EXPECT_TRUE(has_error(r, "device[0].nmea: no output: give udp, tcp or pty")) << all_errors(r);
  r = parse(std::string(kDevice) + "[device.nmea]\nudp = []\nsentences = []\n");
  EXPECT_TRUE(has_error(r, "device[0].nmea.udp: an empty list")) << all_errors(r);
  EXPECT_TRUE(has_error(r, "device[0].nmea.sentences: empty")) << all_errors(r);
  r = parse(std::string(kDevice) + "nmea = \"udp\"\n");
  EXPECT_TRUE(has_error(r, "device[0].nmea: expected a table, got a string")) << all_errors(r);
}

TEST(NmeaConfig, TwoDevicesCannotShareAListenerOrAPty) {
  const auto r = parse(R"(
[[device]]
name = "a"
port = "/dev/ttyUSB0"
nmea = { tcp = "127.0.0.1:10110", pty = "/run/compassd/nmea" }
[[device]]
name = "b"
port = "/dev/ttyUSB1"
nmea = { tcp = "127.0.0.1:10110", pty = "/run/compassd/nmea" }
[[device]]
name = "c"
port = "/dev/ttyUSB2"
nmea = { udp = "127.0.0.1:10110", pty = "/run/compassd/nmea-{name}" }
)");
  EXPECT_FALSE(r.config);
  EXPECT_TRUE(has_error(r, "device[1].nmea.tcp: \"127.0.0.1:10110\" is used by an earlier device")) << all_errors(r);
  EXPECT_TRUE(has_error(r, "device[1].nmea.pty: \"/run/compassd/nmea\" is used by an earlier device")) << all_errors(r);
  EXPECT_FALSE(has_error(r, "device[2]")) << all_errors(r);  // UDP to one port from several devices is fine
}

TEST(NmeaConfig, DeviceDefaultsGiveEveryDeviceItsOutput) {
  const auto r = parse(R"(
[device_defaults.nmea]
udp = ["127.0.0.1:10110", "127.0.0.1:10111"]
pty = "/run/compassd/nmea-{name}"
talker = "HE"

[[device]]
name = "bow"
port = "/dev/ttyUSB0"

[[device]]
name = "mast"
port = "/dev/ttyUSB1"
[device.nmea]
rate_hz = 2
sentences = ["HDT"]
)");
  ASSERT_TRUE(r.config) << all_errors(r);
  const auto& bow = r.config->devices[0].nmea;
  const auto& mast = r.config->devices[1].nmea;
  EXPECT_TRUE(bow.enabled);
  EXPECT_EQ(bow.pty, "/run/compassd/nmea-bow");
  ASSERT_EQ(bow.udp.size(), 2u);
  EXPECT_EQ(bow.udp[1].port, 10111);
  EXPECT_EQ(bow.talker, "HE");
  EXPECT_EQ(bow.rate_hz, 10.0);
  EXPECT_EQ(bow.sentences.size(), 4u);
  // A device's own [device.nmea] keys win; the others still come from the defaults.
  EXPECT_TRUE(mast.enabled);
  EXPECT_EQ(mast.pty, "/run/compassd/nmea-mast");
  EXPECT_EQ(mast.udp.size(), 2u);
  EXPECT_EQ(mast.talker, "HE");
  EXPECT_EQ(mast.rate_hz, 2.0);
  EXPECT_EQ(mast.sentences, (std::vector<std::string>{"HDT"}));
}

TEST(NmeaConfig, AMistakeInTheDefaultsIsReportedOnceAtItsLine) {
  const auto r = parse(R"(
[device_defaults.nmea]
udp = "localhost:10110"

[[device]]
name = "bow"
port = "/dev/ttyUSB0"
[[device]]
name = "mast"
port = "/dev/ttyUSB1"
)");
  EXPECT_FALSE(r.config);
  ASSERT_EQ(r.errors.size(), 1u) << all_errors(r);
  EXPECT_TRUE(has_error(r, "test.toml:3:7: device_defaults.nmea.udp: \"localhost:10110\" is not ADDRESS:PORT"))
      << all_errors(r);
}

TEST(NmeaConfig, ADefaultTcpListenerCannotServeTwoDevices) {
  const auto r = parse(R"(
[device_defaults.nmea]
tcp = "127.0.0.1:10110"
[[device]]
name = "bow"
port = "/dev/ttyUSB0"
[[device]]
name = "mast"
port = "/dev/ttyUSB1"
)");
  EXPECT_FALSE(r.config);
  EXPECT_TRUE(has_error(r, "device[1].nmea.tcp: \"127.0.0.1:10110\" is used by an earlier device")) << all_errors(r);
}
