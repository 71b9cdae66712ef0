// Configuration: a full file parses into the settings it says; every kind of mistake is reported
// with the file, the key and the problem, and yields no Config at all.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "config_text.hpp"
#include "service/config.hpp"

using namespace compass::service;

using compass::test::all_errors;
using compass::test::has_error;
using compass::test::parse;

TEST(Config, FullFileParses) {
  const auto r = parse(R"(
[dds]
domain = 7
profile = "file:///etc/compassd/cyclonedds-lan.xml"

[location]
latitude_deg = 52.52
longitude_deg = 13.40
height_m = 34

[cross_check]
threshold_deg = 4.5
hold_s = 2

[commands]
enabled = true

[capture]
directory = "/var/lib/compassd/capture"

[logging]
level = "debug"

[[device]]
name = "bow"
port = "/dev/serial/by-id/usb-compass-if00"
baud = 115200
estimator = "ahrs"
ros2_namespace = "bow"
capture = true
rates = { raw_imu_hz = 100, raw_mag_hz = 50, attitude_hz = 50, environment_hz = 5, status_hz = 1 }
mounting = { roll_deg = 180, pitch_deg = 0, yaw_deg = 90 }

[[device]]
name = "mast"
port = "tcp:10.0.0.5:4001"
device_id = "ship1/mast"
)");
  ASSERT_TRUE(r.config) << all_errors(r);
  const Config& c = *r.config;
  EXPECT_EQ(c.dds.domain, 7u);
  EXPECT_EQ(c.dds.profile_uri, "file:///etc/compassd/cyclonedds-lan.xml");
  EXPECT_EQ(c.location.kind, LocationKind::kPosition);
  EXPECT_DOUBLE_EQ(c.location.latitude_deg, 52.52);
  EXPECT_DOUBLE_EQ(c.location.height_m, 34.0);
  EXPECT_DOUBLE_EQ(c.cross_check.threshold_deg, 4.5);
  EXPECT_TRUE(c.commands_enabled);
  EXPECT_EQ(c.logging.level, "debug");
  ASSERT_EQ(c.devices.size(), 2u);
  const auto& bow = c.devices[0];
  EXPECT_EQ(bow.device_id, "hostA/bow");
  EXPECT_EQ(bow.port_kind, PortKind::kTty);
  EXPECT_EQ(bow.baud, 115200u);
  EXPECT_EQ(bow.estimator, "ahrs");
  EXPECT_TRUE(bow.capture);
  EXPECT_DOUBLE_EQ(bow.rates.raw_imu_hz, 100.0);
  EXPECT_DOUBLE_EQ(bow.rates.slowest_period_s(), 1.0);
  EXPECT_DOUBLE_EQ(bow.mounting.roll_deg, 180.0);
  const auto& mast = c.devices[1];
  EXPECT_EQ(mast.device_id, "ship1/mast");
  EXPECT_EQ(mast.port_kind, PortKind::kTcp);
  EXPECT_EQ(mast.tcp_host, "10.0.0.5");
  EXPECT_EQ(mast.tcp_port, 4001);
  EXPECT_EQ(mast.baud, 230400u);  // default
  EXPECT_FALSE(mast.estimator);
}

TEST(Config, EmptyFileGivesDefaults) {
  const auto r = parse("");
  ASSERT_TRUE(r.config);
  EXPECT_TRUE(r.config->devices.empty());
  EXPECT_FALSE(r.config->commands_enabled);  // commands are off unless asked for
  EXPECT_EQ(r.config->location.kind, LocationKind::kNone);
}

TEST(Config, ErrorsNameFileLineKeyAndProblem) {
  const auto r = parse("[[device]]\nname = \"a\"\nport = \"/dev/ttyUSB0\"\nbaud = 12345\n");
  EXPECT_FALSE(r.config);
  ASSERT_EQ(r.errors.size(), 1u) << all_errors(r);
  EXPECT_EQ(r.errors[0].rfind("test.toml:4:", 0), 0u) << r.errors[0];
  EXPECT_TRUE(has_error(r, "device[0].baud: 12345 is not a supported rate")) << all_errors(r);
}

TEST(Config, EveryErrorIsCollected) {
  const auto r = parse(R"(
colour = "red"
[[device]]
port = "ttyUSB0"
estimator = "kalman"
capture = "yes"
rates = { raw_imu_hz = -1, attitude_hz = "fast" }
[[device]]
name = "b c"
port = "tcp:host"
[logging]
level = "chatty"
)");
  EXPECT_FALSE(r.config);
  EXPECT_TRUE(has_error(r, ": colour: unknown key")) << all_errors(r);
  EXPECT_TRUE(has_error(r, "device[0].name: missing")) << all_errors(r);
  EXPECT_TRUE(has_error(r, "device[0].port: \"ttyUSB0\" is neither")) << all_errors(r);
  EXPECT_TRUE(has_error(r, "device[0].estimator: \"kalman\" is not one of")) << all_errors(r);
  EXPECT_TRUE(has_error(r, "device[0].capture: expected true or false, got a string")) << all_errors(r);
  EXPECT_TRUE(has_error(r, "device[0].rates.raw_imu_hz: -1 is out of range")) << all_errors(r);
  EXPECT_TRUE(has_error(r, "device[0].rates.attitude_hz: expected a number")) << all_errors(r);
  EXPECT_TRUE(has_error(r, "device[1].name: \"b c\" is not a valid name")) << all_errors(r);
  EXPECT_TRUE(has_error(r, "device[1].port: \"tcp:host\" is not of the form tcp:HOST:PORT")) << all_errors(r);
  EXPECT_TRUE(has_error(r, "logging.level: \"chatty\"")) << all_errors(r);
  for (const auto& e : r.errors) EXPECT_EQ(e.rfind("test.toml", 0), 0u) << e;
}

TEST(Config, DuplicatesAreRejected) {
  const auto r = parse(R"(
[[device]]
name = "a"
port = "/dev/ttyUSB0"
[[device]]
name = "a"
port = "/dev/ttyUSB0"
[[device]]
name = "c"
device_id = "hostA/a"
port = "/dev/ttyUSB2"
)");
  EXPECT_FALSE(r.config);
  EXPECT_TRUE(has_error(r, "device[1].name: \"a\" is used by an earlier device")) << all_errors(r);
  EXPECT_TRUE(has_error(r, "device[1].port: \"/dev/ttyUSB0\" is used")) << all_errors(r);
  EXPECT_TRUE(has_error(r, "device[2].device_id: \"hostA/a\" is used")) << all_errors(r);
}

TEST(Config, LocationMustBeOneThing) {
  EXPECT_TRUE(has_error(parse("[location]\nlatitude_deg = 10\ndeclination_deg = 3\n"), "not both"));
  EXPECT_TRUE(has_error(parse("[location]\nlatitude_deg = 10\n"), "location.longitude_deg: missing"));
  EXPECT_TRUE(has_error(parse("[location]\nlatitude_deg = 91\nlongitude_deg = 0\n"), "location.latitude_deg: 91 is out of range"));
  // Every problem of the position at once: the range beside the missing partner.
  const auto lone = parse("[location]\nlatitude_deg = 200\n");
  EXPECT_TRUE(has_error(lone, "location.longitude_deg: missing")) << all_errors(lone);
  EXPECT_TRUE(has_error(lone, "location.latitude_deg: 200 is out of range [-90, 90]")) << all_errors(lone);
  const auto both = parse("[location]\nlatitude_deg = -95\nlongitude_deg = 181\n");
  EXPECT_EQ(both.errors.size(), 2u) << all_errors(both);
  EXPECT_TRUE(has_error(both, "location.longitude_deg: 181 is out of range [-180, 180]")) << all_errors(both);
  const auto dec = parse("[location]\ndeclination_deg = -3.5\n");
  ASSERT_TRUE(dec.config);
  EXPECT_EQ(dec.config->location.kind, LocationKind::kDeclination);
  EXPECT_DOUBLE_EQ(dec.config->location.declination_deg, -3.5);
}

TEST(Config, StringsLongerThanTheirIdlBoundAreRefused) {
  const std::string id127(127, 'x');
  const auto ok = parse("[[device]]\nname = \"a\"\nport = \"/dev/ttyUSB0\"\ndevice_id = \"" + id127 + "\"\n");
  EXPECT_TRUE(ok.config) << all_errors(ok);
  const auto r = parse("[[device]]\nname = \"" + std::string(64, 'n') + "\"\nport = \"/dev/" + std::string(251, 'p') +
                       "\"\ndevice_id = \"" + id127 + "y\"\nros2_namespace = \"" + std::string(64, 'r') + "\"\n");
  EXPECT_FALSE(r.config);
  EXPECT_TRUE(has_error(r, "device[0].device_id: is 128 characters long; at most 127")) << all_errors(r);
  EXPECT_TRUE(has_error(r, "device[0].name: is 64 characters long; at most 63")) << all_errors(r);
  EXPECT_TRUE(has_error(r, "device[0].port: is 256 characters long; at most 255")) << all_errors(r);
  EXPECT_TRUE(has_error(r, "device[0].ros2_namespace: is 64 characters long; at most 63")) << all_errors(r);
  // The default id "<hostname>/<name>" is bounded too.
  const auto dflt = parse_config_text("[[device]]\nname = \"" + std::string(63, 'n') + "\"\nport = \"/dev/ttyUSB0\"\n",
                                      "test.toml", std::string(64, 'h'));
  EXPECT_TRUE(has_error(dflt, "device[0].device_id: the default")) << all_errors(dflt);
}

TEST(Config, OnePortWrittenTwoWaysIsOnePort) {
  const std::string dir = ::testing::TempDir() + "config_ports_" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::filesystem::create_symlink("/dev/null", dir + "/by-id-link");
  const auto r = parse(R"(
[[device]]
name = "a"
port = "/dev//ttyUSB7"
[[device]]
name = "b"
port = "/dev/ttyUSB7"
[[device]]
name = "c"
port = "/dev/null"
[[device]]
name = "d"
port = ")" + dir + R"(/by-id-link"
[[device]]
name = "e"
port = "tcp:Example.net:4001"
[[device]]
name = "f"
port = "tcp:example.NET:4001"
[[device]]
name = "g"
port = "tcp:example.net:4002"
)");
  std::filesystem::remove_all(dir);
  EXPECT_EQ(r.errors.size(), 3u) << all_errors(r);
  EXPECT_TRUE(has_error(r, "device[1].port: \"/dev/ttyUSB7\" is used by an earlier device (as \"/dev//ttyUSB7\"")) << all_errors(r);
  EXPECT_TRUE(has_error(r, "device[3].port:")) << all_errors(r);
  EXPECT_TRUE(has_error(r, "device[5].port:")) << all_errors(r);
}

TEST(Config, OnlyRegularFilesOfAtMostOneMebibyteAreRead) {
  for (const char* path : {"/dev/zero", "/dev/null", "/tmp"}) {
    const auto r = load_config_file(path, "h");
    ASSERT_EQ(r.errors.size(), 1u) << path;
    EXPECT_EQ(r.errors[0], std::string(path) + ": (file): not a regular file");
  }
  const std::string big = ::testing::TempDir() + "config_big_" + std::to_string(getpid()) + ".toml";
  {
    std::ofstream out(big);
    out << "# " << std::string(kMaxConfigBytes, 'x') << "\n";
  }
  const auto r = load_config_file(big, "h");
  std::filesystem::remove(big);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_NE(r.errors[0].find("(file): 1048579 bytes; a configuration is at most 1048576 bytes"), std::string::npos) << r.errors[0];
}

TEST(Config, LogLevelNamesAnyCase) {
  const auto r = parse("[logging]\nlevel = \"WARN\"\n");
  ASSERT_TRUE(r.config) << all_errors(r);
  EXPECT_EQ(r.config->logging.level, "warn");
  EXPECT_TRUE(has_error(parse("[logging]\nlevel = \"loud\"\n"), "logging.level: \"loud\" is not one of trace, debug"));
}

TEST(Config, AllStreamsOffIsAnError) {
  const auto r = parse(R"(
[[device]]
name = "a"
port = "/dev/ttyUSB0"
rates = { raw_imu_hz = 0, raw_mag_hz = 0, attitude_hz = 0, environment_hz = 0, status_hz = 0 }
)");
  EXPECT_TRUE(has_error(r, "device[0].rates: every stream is switched off")) << all_errors(r);
}

TEST(Config, SyntaxErrorHasPosition) {
  const auto r = parse("[dds]\ndomain = = 3\n");
  EXPECT_FALSE(r.config);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].rfind("test.toml:2:", 0), 0u) << r.errors[0];
}

TEST(Config, MissingFileIsReported) {
  const auto r = load_config_file("/nonexistent/compassd.toml", "h");
  EXPECT_FALSE(r.config);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_NE(r.errors[0].find("/nonexistent/compassd.toml"), std::string::npos);
}

TEST(Config, Ros2NamespaceFollowsRos2NamingRules) {
  auto with_ns = [](const std::string& ns) {
    return parse("[[device]]\nname = \"bow\"\nport = \"/dev/ttyUSB0\"\nros2_namespace = \"" + ns + "\"\n");
  };
  for (const auto& [given, kept] : std::vector<std::pair<std::string, std::string>>{
           {"/bow", "bow"}, {"bow", "bow"}, {"/ship/bow_2", "ship/bow_2"}, {"_x/y", "_x/y"}}) {
    const auto r = with_ns(given);
    ASSERT_TRUE(r.config) << given << ": " << all_errors(r);
    EXPECT_EQ(r.config->devices.at(0).ros2_namespace, kept) << given;
  }
  for (const auto& [bad, why] : std::vector<std::pair<std::string, std::string>>{
           {"a//b", "empty token"}, {"bow/", "ends with '/'"}, {"/", "root namespace"}, {"//bow", "empty token"},
           {"2bow", "starting with a digit"}, {"ship/2", "starting with a digit"}, {"b-ow", "'-'"},
           {"b ow", "' '"}, {"~/bow", "'~'"}, {std::string(64, 'a'), "at most 63"}}) {
    const auto r = with_ns(bad);
    EXPECT_FALSE(r.config) << bad;
    EXPECT_TRUE(has_error(r, "device[0].ros2_namespace")) << bad << ": " << all_errors(r);
    EXPECT_TRUE(has_error(r, why)) << bad << ": " << all_errors(r);
  }
}

TEST(Config, HotplugIsOffUnlessTheFileTurnsItOn) {
  EXPECT_FALSE(parse("").config->hotplug.enabled);
  const auto on = parse("[hotplug]\nenabled = true\n");
  ASSERT_TRUE(on.config) << all_errors(on);
  EXPECT_TRUE(on.config->hotplug.enabled);
  EXPECT_EQ(on.config->hotplug.directory, "/dev/compass/by-serial");
  const auto dir = parse("[hotplug]\nenabled = true\ndirectory = \"/run/compasses\"\n");
  ASSERT_TRUE(dir.config) << all_errors(dir);
  EXPECT_EQ(dir.config->hotplug.directory, "/run/compasses");
  const auto bad = parse("[hotplug]\nenabled = 1\ndirectory = \"compass\"\nwatch = true\n");
  EXPECT_FALSE(bad.config);
  EXPECT_TRUE(has_error(bad, "hotplug.enabled")) << all_errors(bad);
  EXPECT_TRUE(has_error(bad, "hotplug.directory: \"compass\" is not an absolute path")) << all_errors(bad);
  EXPECT_TRUE(has_error(bad, "hotplug.watch")) << all_errors(bad);
}

TEST(Config, TcpPortForms) {
  std::string host;
  std::uint16_t port = 0;
  EXPECT_TRUE(parse_tcp_port("tcp:localhost:4001", host, port));
  EXPECT_EQ(host, "localhost");
  EXPECT_EQ(port, 4001);
  EXPECT_TRUE(parse_tcp_port("tcp:[::1]:5000", host, port));
  EXPECT_EQ(host, "::1");
  EXPECT_FALSE(parse_tcp_port("tcp::4001", host, port));
  EXPECT_FALSE(parse_tcp_port("tcp:h:0", host, port));
  EXPECT_FALSE(parse_tcp_port("tcp:h:70000", host, port));
  EXPECT_FALSE(parse_tcp_port("tcp:h:12x", host, port));
}

TEST(Config, TheShippedExampleIsValid) {
  const auto r = load_config_file(COMPASS_SOURCE_DIR "/deploy/compassd.toml", "h");
  ASSERT_TRUE(r.config) << all_errors(r);
  EXPECT_GE(r.config->devices.size(), 1u);
}

TEST(Config, Ros2SourceIsHostOrDeviceAndHostByDefault) {
  const auto r = parse(R"(
[[device]]
name = "a"
port = "/dev/ttyUSB0"
ros2_namespace = "a"
[[device]]
name = "b"
port = "/dev/ttyUSB1"
ros2_source = "device"
)");
  ASSERT_TRUE(r.config) << all_errors(r);
  EXPECT_EQ(r.config->devices[0].ros2_source, Ros2Source::kHost);
  EXPECT_EQ(r.config->devices[1].ros2_source, Ros2Source::kDevice);
  const auto bad = parse("[[device]]\nname = \"a\"\nport = \"/dev/ttyUSB0\"\nros2_source = \"both\"\n");
  EXPECT_FALSE(bad.config);
  EXPECT_TRUE(has_error(bad, "device[0].ros2_source: \"both\" is not one of host, device")) << all_errors(bad);
}

TEST(Config, InRunCalibrationIsOffHostOrDeviceAndHostByDefault) {
  const auto r = parse(R"(
[[device]]
name = "a"
port = "/dev/ttyUSB0"
[[device]]
name = "b"
port = "/dev/ttyUSB1"
in_run_calibration = "off"
[[device]]
name = "c"
port = "/dev/ttyUSB2"
in_run_calibration = "device"
[[device]]
name = "d"
port = "/dev/ttyUSB3"
in_run_calibration = "host"
)");
  ASSERT_TRUE(r.config) << all_errors(r);
  ASSERT_EQ(r.config->devices.size(), 4u);
  EXPECT_EQ(r.config->devices[0].in_run_calibration, InRunCalibration::kHost);
  EXPECT_EQ(r.config->devices[1].in_run_calibration, InRunCalibration::kOff);
  EXPECT_EQ(r.config->devices[2].in_run_calibration, InRunCalibration::kDevice);
  EXPECT_EQ(r.config->devices[3].in_run_calibration, InRunCalibration::kHost);
  EXPECT_STREQ(in_run_calibration_name(InRunCalibration::kDevice), "device");
}

TEST(Config, InRunCalibrationRefusesOtherValuesNamingKeyAndValue) {
  // Case matters like every other enumerated key; a boolean is not a mode.
  const auto bad = parse(R"([[device]]
name = "a"
port = "/dev/ttyUSB0"
in_run_calibration = "Device"
[[device]]
name = "b"
port = "/dev/ttyUSB1"
in_run_calibration = true
)");
  EXPECT_FALSE(bad.config);
  ASSERT_EQ(bad.errors.size(), 2u) << all_errors(bad);
  EXPECT_TRUE(has_error(bad, "test.toml:4:22: device[0].in_run_calibration: \"Device\" is not one of off, host, device"))
      << all_errors(bad);
  EXPECT_TRUE(has_error(bad, "device[1].in_run_calibration: expected a string, got a boolean")) << all_errors(bad);
}
