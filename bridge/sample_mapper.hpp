// Protocol messages of one device -> IDL samples in SI units. Holds what the mapping needs from
// earlier messages: DEVICE_INFO's scale factors (raw samples before the first DEVICE_INFO cannot be
// converted: they are counted and dropped), the CALIBRATION model (applied to RAW_MAG for
// field_calibrated_ut), the 64-bit device time (DeviceTimeUnwrapper; telemetry before the first
// STATUS or boot frame has unknown high time bits: counted and dropped), and the newest STATUS.
//
// Usage per accepted frame:  auto out = mapper.map(msg, host_receive_ns, clock);
// then std::visit the result and hand samples to DevicePublisher. The clock callback maps device
// µs to CLOCK_REALTIME ns (the service's clock model); without one, sample_time = receive time.
#pragma once

#include "core/math/euler.hpp"
#include "protocol/messages.hpp"
#include "protocol/time_unwrap.hpp"

#include "compass.h"

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <variant>

namespace compass::bridge {

struct SampleMapperSettings {
  std::string device_id;       // LAN-unique id, put into every sample
  std::string device_name;     // configured name
  std::string hostname;        // this host
  std::string publisher;       // "<hostname>:<pid>" of this daemon
  std::string port;            // as configured
  std::string ros2_namespace;  // empty: none
  // East positive. Set: the device's attitude is turned into true-north ENU (q_body_to_enu and
  // heading_true_deg, ATTITUDE_TRUE_HEADING), the frame the host's estimate is published in.
  std::optional<double> declination_deg;
};

// The device's part of DeviceStatus, from its newest STATUS frame.
struct DeviceStatusUpdate {
  protocol::Status status;
  uint64_t device_time_us;
};

struct CommandAnswer {
  bool ack;  // false: NACK
  uint16_t command_seq;
  protocol::MessageType command_type;
  protocol::ResultCode result;
};

struct TimeSyncAnswer {
  protocol::TimeSyncReply reply;
  int64_t host_receive_time_ns;
};

struct DeviceText {
  protocol::TextSeverity severity;
  std::string text;
};

using MappedSample =
    std::variant<std::monostate, compass_msg_Attitude, compass_msg_RawImu, compass_msg_RawMag,
                 compass_msg_Environment, compass_msg_DeviceInfo, compass_msg_Calibration, DeviceStatusUpdate,
                 CommandAnswer, TimeSyncAnswer, DeviceText>;

struct MapperCounters {
  uint64_t mapped = 0;
  uint64_t dropped_no_device_info = 0;  // raw samples before any DEVICE_INFO (no scales yet)
  uint64_t dropped_no_time_anchor = 0;  // telemetry before the first STATUS or boot frame
  uint64_t incompatible_device_info = 0;  // DEVICE_INFO of another protocol major version
  uint64_t device_reboots = 0;          // boot counter changes and SEQ_RESTART frames
  uint64_t host_to_device_types = 0;    // command frames arriving from the device (ignored)
};

// The three times of a sample (see compass.idl).
struct SampleStamps {
  uint64_t device_time_us = 0;       // unwrapped
  int64_t host_receive_time_ns = 0;  // CLOCK_REALTIME
  int64_t sample_time_ns = 0;        // through the clock model
};

class SampleMapper {
 public:
  using Clock = std::function<std::optional<int64_t>(uint64_t device_time_us, int64_t host_receive_ns)>;

  explicit SampleMapper(SampleMapperSettings settings);

  MappedSample map(const protocol::Message& m, int64_t host_receive_ns, const Clock& clock = {});

  // For a caller that unwraps device time and runs the clock model itself (compassd's session):
  // maps with the given stamps; no unwrapping and no waiting for a time anchor here.
  MappedSample map(const protocol::Message& m, const SampleStamps& stamps);

  // Step one of map() alone: the frame's 64-bit device time (updates the unwrapper).
  uint64_t device_time_us(const protocol::Message& m);

  // Copies the device's newest STATUS and firmware version into a DeviceStatus.
  void fill_status(compass_msg_DeviceStatus& status) const;
  // Whether the device's newest STATUS says it runs its own calibration (false before any STATUS):
  // asked after every magnetometer sample, so without building a DeviceStatus.
  bool device_collecting() const {
    return status_ && status_->status.calibration_state == protocol::CalibrationState::kCollecting;
  }

  // The compass/calibration sample again, once a STATUS has changed the state of the model in use
  // (LOADED after CALIBRATION_STORE, say); empty when nothing changed since the last call.
  std::optional<compass_msg_Calibration> take_calibration_update();

  // The declination turned into the device's attitude (see map_attitude); unset: magnetic ENU.
  void set_declination_deg(std::optional<double> d) { settings_.declination_deg = d; }
  const SampleMapperSettings& settings() const { return settings_; }
  const std::optional<protocol::DeviceInfo>& device_info() const { return info_; }
  const protocol::CalibrationModel& calibration() const { return calibration_; }
  const protocol::DeviceTimeUnwrapper& time() const { return time_; }
  const MapperCounters& counters() const { return counters_; }

 private:
  MappedSample map_stamped(const protocol::Message& m, const SampleStamps& stamps);
  compass_msg_Attitude map_attitude(const protocol::Attitude& a) const;
  compass_msg_RawImu map_imu(const protocol::RawImu& r) const;
  compass_msg_RawMag map_mag(const protocol::RawMag& r) const;
  compass_msg_Environment map_environment(const protocol::Environment& e) const;
  compass_msg_DeviceInfo map_info(const protocol::DeviceInfo& d) const;
  compass_msg_Calibration map_calibration(const protocol::CalibrationModel& c) const;
  compass_msg_CalibrationState model_state_after_calibration_frame(const protocol::CalibrationModel& c) const;
  void note_status_calibration_state(protocol::CalibrationState state, const SampleStamps& stamps);

  SampleMapperSettings settings_;
  protocol::DeviceTimeUnwrapper time_;
  std::optional<protocol::DeviceInfo> info_;
  struct Scales {
    double acc_m_s2, gyro_rad_s, imu_temp_c, mag_ut, pressure_pa, baro_temp_c;
  } scales_{};
  protocol::CalibrationModel calibration_{};
  bool have_calibration_ = false;
  // What the device does before it sends CALIBRATION decides the model's state: a boot (LOADED),
  // an acknowledged SET_CALIBRATION (RECEIVED) or the end of its own run (FITTED).
  bool boot_since_calibration_ = false;
  bool set_calibration_acked_ = false;
  std::optional<compass_msg_Calibration> calibration_sample_;  // as last published
  bool calibration_update_ = false;
  std::optional<DeviceStatusUpdate> status_;
  MapperCounters counters_;
};

// Helpers, public for tests and for host fusion output.
// Own conventions: body x right, y forward, z up, q body -> ENU (w, x, y, z); core/math/euler.hpp.
using core::math::EulerDeg;
using core::math::euler_from_quaternion;
using core::math::wrap_360;
// A float scale factor as the decimal it was meant to be (1/100 f32 -> 0.01).
double scale_from_f32(float f);
// ISA barometric altitude (101325 Pa, 288.15 K at 0 m).
double barometric_altitude_m(double pressure_pa);
// q body -> ENU with y to magnetic north  ->  with y to true north (east-positive declination):
// turned about up by -declination, since headings grow clockwise.
void rotate_to_true_north(const double q_magnetic_wxyz[4], double declination_deg, double q_true_wxyz[4]);
std::string firmware_version_string(const protocol::DeviceInfo& d);
std::string unique_id_hex(const uint8_t uid[12]);

}  // namespace compass::bridge
