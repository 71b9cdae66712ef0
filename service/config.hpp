// compassd's configuration: the TOML file parsed and validated into plain settings structs.
// Every error names the file, the key and what is wrong; a file with any error yields no Config,
// so the daemon never starts half-configured.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "bridge/fusion/in_run_calibration_settings.hpp"

namespace compass::service {

// Output rates pushed to the device after the handshake; 0 switches a stream off.
struct StreamRates {
  double raw_imu_hz = 224.2;     // Hz, the QMI8658C's data rate
  double raw_mag_hz = 100.0;     // Hz
  double attitude_hz = 100.0;    // Hz
  double environment_hz = 10.0;  // Hz
  double status_hz = 1.0;        // Hz

  // The slowest non-zero period, s (what the STALE timeout is derived from).
  double slowest_period_s() const;
  bool operator==(const StreamRates&) const = default;
};

// Mounting of the compass on the vehicle: body-of-compass → vehicle body rotation applied to every
// output (intrinsic z-y'-x'' yaw, pitch, roll).
struct Mounting {
  double roll_deg = 0.0;
  double pitch_deg = 0.0;
  double yaw_deg = 0.0;
  bool is_identity() const { return roll_deg == 0.0 && pitch_deg == 0.0 && yaw_deg == 0.0; }
  bool operator==(const Mounting&) const = default;
};

enum class PortKind { kTty, kTcp };

// Whose attitude the ROS 2 Imu twin carries: the daemon's host fusion or the device's own estimate.
enum class Ros2Source { kHost, kDevice };

// What becomes of the hard and soft iron host fusion learns while the compass turns: nothing (off),
// used by host fusion only (host), or also sent to the device as SET_CALIBRATION, never stored (device).
using InRunCalibration = fusion::InRunCalibrationMode;  // the host fusion's own
const char* in_run_calibration_name(InRunCalibration mode);  // "off" | "host" | "device"

// A host:port as written and as parsed (a numeric IPv4 or IPv6 address; "[::1]:10110" for IPv6).
struct NmeaEndpoint {
  std::string text;  // as written
  std::string address;
  std::uint16_t port = 0;
  bool operator==(const NmeaEndpoint&) const = default;
};

// NMEA 0183 heading output of one device ([device.nmea]); no output when `enabled` is false.
struct NmeaConfig {
  bool enabled = false;              // the table is present
  std::vector<NmeaEndpoint> udp;     // one datagram per sentence to each
  std::optional<NmeaEndpoint> tcp;   // listen here, stream to every client
  std::string pty;                   // pty link path, "{name}" replaced by the device name; empty = none
  double rate_hz = 10.0;             // Hz, sentences sets per second
  std::string talker = "HC";         // two upper-case letters (HC: magnetic compass)
  std::vector<std::string> sentences = {"HDG", "HDT", "XDR", "ROT"};
  bool operator==(const NmeaConfig&) const = default;
};

struct DeviceConfig {
  std::string name;           // short name, unique in this file ("bow", "sim0")
  std::string device_id;      // LAN-unique id; default "<hostname>/<name>"
  std::string port;           // as written: a tty path, a /dev/serial/by-id link, or tcp:HOST:PORT
  PortKind port_kind = PortKind::kTty;
  std::string tcp_host;       // for kTcp
  std::uint16_t tcp_port = 0; // for kTcp
  std::uint32_t baud = 230400;  // bit/s (ignored on tcp)
  StreamRates rates;
  std::optional<std::string> estimator;  // "thesis" | "ahrs" | "none"; unset = leave the device's
  Mounting mounting;
  std::string ros2_namespace;  // empty = no ROS 2 twins for this device
  Ros2Source ros2_source = Ros2Source::kHost;  // "host" | "device": the Imu twin's orientation
  bool capture = false;        // write a capture file of the raw stream
  NmeaConfig nmea;
  InRunCalibration in_run_calibration = InRunCalibration::kHost;  // "off" | "host" | "device"

  bool operator==(const DeviceConfig&) const = default;
};

struct DdsConfig {
  std::uint32_t domain = 0;
  std::string profile_uri;  // Cyclone XML profile (file://...); empty = $CYCLONEDDS_URI
  std::string security_dir;  // a compass-pki identity directory (absolute); uses its cyclonedds.xml
};

enum class LocationKind { kNone, kPosition, kDeclination };

// Where the compasses are, for true heading (WMM declination) or a fixed declination.
struct LocationConfig {
  LocationKind kind = LocationKind::kNone;
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double height_m = 0.0;         // above the WGS-84 ellipsoid
  double declination_deg = 0.0;  // east positive (kDeclination)
};

struct CrossCheckConfig {
  double threshold_deg = 5.0;  // host-vs-device attitude angle that counts as a divergence
  double hold_s = 3.0;         // how long it must stay over the threshold to raise the warning
};

// [hotplug]: links appearing in directory (udev's names for compasses) become devices with the
// default device settings (service/hotplug_watch.hpp). Off unless the file turns it on, so a
// compassd started without a configuration (tests, --simulate demos) never opens a real compass;
// the shipped /etc/compassd/compassd.toml turns it on.
struct HotplugConfig {
  bool enabled = false;
  std::string directory = "/dev/compass/by-serial";
};

struct LoggingConfig {
  std::string level = "info";  // trace|debug|info|warn|error|critical|off
};

struct Config {
  std::string source_file;
  std::vector<DeviceConfig> devices;          // [[device]] with a port: opened at start
  std::vector<DeviceConfig> waiting_devices;  // [[device]] without a port: settings for the device of
                                              // that name when it appears (compassd --simulate)
  std::string defaults_text;                  // the file's text when it has [device_defaults], for
                                              // devices that appear at run time
  DdsConfig dds;
  LocationConfig location;
  CrossCheckConfig cross_check;
  bool commands_enabled = false;  // accept commands from DDS programs
  // Execute commands on a domain that is neither secured nor loopback-only (anybody on the LAN).
  bool commands_allow_unauthenticated = false;
  std::string capture_dir = "/var/lib/compassd/capture";
  LoggingConfig logging;
  HotplugConfig hotplug;
};

struct ConfigResult {
  std::optional<Config> config;     // set only when errors is empty
  std::vector<std::string> errors;  // "FILE:LINE:COL: KEY: problem"
};

// Parses and validates. `hostname` builds default device ids (a parameter so tests are stable).
ConfigResult parse_config_text(const std::string& text, const std::string& source_name,
                               const std::string& hostname);
// Refuses what is not a regular file and files over kMaxConfigBytes.
ConfigResult load_config_file(const std::string& path, const std::string& hostname);
inline constexpr std::size_t kMaxConfigBytes = 1024 * 1024;

// What makes two ports the same: the device number of the node a tty path resolves to (links and
// "//" included), else the normalised path; for tcp:, the lower-cased host and the port.
std::string port_identity(const DeviceConfig& device);

// The settings of a device that appears at run time as `name` on `port` (a simulated compass): the
// waiting [[device]] of that name if there is one, else [device_defaults] with "{name}" expanded,
// else the built-in defaults. nullopt with `errors` ("FILE:LINE:COL: KEY: problem") when the
// defaults make no valid device of this name.
std::optional<DeviceConfig> appearing_device(const Config& cfg, const std::string& name, const std::string& port,
                                             const std::string& hostname, std::vector<std::string>& errors);

// This machine's hostname (for default device ids).
std::string local_hostname();

// Splits "ADDRESS:PORT" with a numeric IPv4 or bracketed IPv6 address; false if it is not of that form.
bool parse_nmea_endpoint(const std::string& text, NmeaEndpoint& out);

// Splits "tcp:HOST:PORT"; false if it is not of that form.
bool parse_tcp_port(const std::string& port, std::string& host, std::uint16_t& tcp_port);

}  // namespace compass::service
