// [device_defaults]: keys a device does not set come from the defaults ("{name}" expanded), for
// configured devices and for devices that appear at run time; a mistake in a default is reported
// once, at its own line; a [[device]] without a port holds the settings of a simulated device.
#include <gtest/gtest.h>

#include "config_text.hpp"
#include "service/config.hpp"

using namespace compass::service;

using compass::test::all_errors;
using compass::test::has_error;
using compass::test::parse;

namespace {
constexpr const char* kFile = R"([device_defaults]
baud = 115200
ros2_namespace = "ship/{name}"
rates = { raw_imu_hz = 50, status_hz = 2 }
mounting = { yaw_deg = 90 }

[[device]]
name = "bow"
port = "/dev/ttyUSB0"

[[device]]
name = "mast"
port = "/dev/ttyUSB1"
baud = 230400
ros2_namespace = "masthead"
rates = { raw_imu_hz = 100 }
mounting = { roll_deg = 180 }

[[device]]
name = "sim1"
capture = true
)";
}  // namespace

TEST(DeviceDefaults, ApplyToEveryKeyADeviceLeavesOut) {
  const auto r = parse(kFile);
  ASSERT_TRUE(r.config) << all_errors(r);
  ASSERT_EQ(r.config->devices.size(), 2u);
  const DeviceConfig& bow = r.config->devices[0];
  EXPECT_EQ(bow.baud, 115200u);
  EXPECT_EQ(bow.ros2_namespace, "ship/bow");
  EXPECT_DOUBLE_EQ(bow.rates.raw_imu_hz, 50.0);
  EXPECT_DOUBLE_EQ(bow.rates.status_hz, 2.0);
  EXPECT_DOUBLE_EQ(bow.rates.attitude_hz, StreamRates{}.attitude_hz);  // neither sets it: built-in
  EXPECT_DOUBLE_EQ(bow.mounting.yaw_deg, 90.0);
  EXPECT_EQ(bow.device_id, "hostA/bow");  // never a default

  const DeviceConfig& mast = r.config->devices[1];
  EXPECT_EQ(mast.baud, 230400u);                 // its own value wins
  EXPECT_EQ(mast.ros2_namespace, "masthead");
  EXPECT_DOUBLE_EQ(mast.rates.raw_imu_hz, 100.0);  // sub-tables merge key by key
  EXPECT_DOUBLE_EQ(mast.rates.status_hz, 2.0);
  EXPECT_DOUBLE_EQ(mast.mounting.roll_deg, 180.0);
  EXPECT_DOUBLE_EQ(mast.mounting.yaw_deg, 90.0);
}

TEST(DeviceDefaults, ADeviceWithoutPortWaitsAndGivesItsSettingsToTheDeviceOfItsName) {
  const auto r = parse(kFile);
  ASSERT_TRUE(r.config) << all_errors(r);
  ASSERT_EQ(r.config->waiting_devices.size(), 1u);
  std::vector<std::string> errors;
  const auto sim1 = appearing_device(*r.config, "sim1", "/tmp/x/sim1", "hostA", errors);
  ASSERT_TRUE(sim1) << errors.size();
  EXPECT_EQ(sim1->port, "/tmp/x/sim1");
  EXPECT_TRUE(sim1->capture);
  EXPECT_EQ(sim1->ros2_namespace, "ship/sim1");  // the defaults reached it too
  EXPECT_EQ(sim1->baud, 115200u);
  EXPECT_EQ(sim1->device_id, "hostA/sim1");

  const auto sim0 = appearing_device(*r.config, "sim0", "/tmp/x/sim0", "hostA", errors);
  ASSERT_TRUE(sim0);
  EXPECT_EQ(sim0->ros2_namespace, "ship/sim0");
  EXPECT_FALSE(sim0->capture);
  EXPECT_DOUBLE_EQ(sim0->rates.raw_imu_hz, 50.0);
  EXPECT_EQ(sim0->device_id, "hostA/sim0");
}

TEST(DeviceDefaults, WithoutAFileAnAppearingDeviceGetsTheBuiltInSettings) {
  std::vector<std::string> errors;
  const Config none;
  const auto d = appearing_device(none, "sim0", "/tmp/x/sim0", "hostA", errors);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->device_id, "hostA/sim0");
  EXPECT_EQ(d->baud, DeviceConfig{}.baud);
  EXPECT_TRUE(d->ros2_namespace.empty());
}

TEST(DeviceDefaults, AMistakeInADefaultIsReportedOnceAtItsLine) {
  const auto r = parse(R"([device_defaults]
baud = 12345
colour = "red"

[[device]]
name = "a"
port = "/dev/ttyUSB0"

[[device]]
name = "b"
port = "/dev/ttyUSB1"
)");
  EXPECT_FALSE(r.config);
  ASSERT_EQ(r.errors.size(), 2u) << all_errors(r);  // not once per device
  EXPECT_TRUE(has_error(r, "test.toml:2:8: device_defaults.baud: 12345 is not a supported rate")) << all_errors(r);
  EXPECT_TRUE(has_error(r, "test.toml:3:10: device_defaults.colour: unknown key")) << all_errors(r);
}

TEST(DeviceDefaults, PerDeviceKeysAreNotDefaults) {
  const auto r = parse("[device_defaults]\nname = \"x\"\nport = \"/dev/ttyS0\"\ndevice_id = \"y\"\n");
  EXPECT_FALSE(r.config);
  for (const char* key : {"device_defaults.name", "device_defaults.port", "device_defaults.device_id"}) {
    bool found = false;
    for (const auto& e : r.errors) found = found || e.find(std::string(key) + ": not a default") != std::string::npos;
    EXPECT_TRUE(found) << key << "\n" << all_errors(r);
  }
}

TEST(DeviceDefaults, ANameThatMakesABadDefaultIsReportedForThatDevice) {
  // "{name}" expands to "b.c", which is no ROS 2 name: only device b.c is wrong.
  const auto r = parse(R"([device_defaults]
ros2_namespace = "{name}"
[[device]]
name = "a"
port = "/dev/ttyUSB0"
[[device]]
name = "b.c"
port = "/dev/ttyUSB1"
)");
  EXPECT_FALSE(r.config);
  ASSERT_EQ(r.errors.size(), 1u) << all_errors(r);
  EXPECT_EQ(r.errors[0].rfind("test.toml:2:", 0), 0u) << all_errors(r);
  EXPECT_NE(r.errors[0].find("device[1].ros2_namespace: \"b.c\" is not a ROS 2 name"), std::string::npos) << all_errors(r);

  const auto ok = parse("[device_defaults]\nros2_namespace = \"{name}\"\n");
  ASSERT_TRUE(ok.config) << all_errors(ok);
  std::vector<std::string> errors;
  EXPECT_FALSE(appearing_device(*ok.config, "b.c", "/tmp/b.c", "hostA", errors));
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_NE(errors[0].find("test.toml:2:"), std::string::npos) << errors[0];
}

TEST(DeviceDefaults, DefaultsMustBeATable) {
  const auto r = parse("device_defaults = 3\n");
  EXPECT_FALSE(r.config);
  ASSERT_EQ(r.errors.size(), 1u) << all_errors(r);
  EXPECT_NE(r.errors[0].find("device_defaults: expected a table"), std::string::npos) << all_errors(r);
}

TEST(DeviceDefaults, InRunCalibrationDefaultReachesEveryDeviceThatLeavesItOut) {
  const auto r = parse(R"([device_defaults]
in_run_calibration = "device"
[[device]]
name = "a"
port = "/dev/ttyUSB0"
[[device]]
name = "b"
port = "/dev/ttyUSB1"
in_run_calibration = "off"
)");
  ASSERT_TRUE(r.config) << all_errors(r);
  EXPECT_EQ(r.config->devices[0].in_run_calibration, InRunCalibration::kDevice);
  EXPECT_EQ(r.config->devices[1].in_run_calibration, InRunCalibration::kOff);
  // A device that appears at run time (a simulated one) takes it too.
  std::vector<std::string> errors;
  const auto sim = appearing_device(*r.config, "sim0", "/tmp/sim0", "hostA", errors);
  ASSERT_TRUE(sim) << (errors.empty() ? "" : errors[0]);
  EXPECT_EQ(sim->in_run_calibration, InRunCalibration::kDevice);
}

TEST(DeviceDefaults, ABadInRunCalibrationDefaultIsReportedOnceAtItsLine) {
  const auto r = parse(R"([device_defaults]
in_run_calibration = "store"
[[device]]
name = "a"
port = "/dev/ttyUSB0"
[[device]]
name = "b"
port = "/dev/ttyUSB1"
)");
  EXPECT_FALSE(r.config);
  ASSERT_EQ(r.errors.size(), 1u) << all_errors(r);
  EXPECT_TRUE(has_error(r, "test.toml:2:22: device_defaults.in_run_calibration: \"store\" is not one of off, host, device"))
      << all_errors(r);
}
