#include "bridge/sample_mapper.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "bridge/calibration_fields.hpp"
#include "bridge/fixed_string.hpp"
#include "core/device/calibration_apply.hpp"

namespace compass::bridge {

// The IDL's low flag bits are the estimator's own (the same estimator runs on both sides).
static_assert(compass_msg_ATTITUDE_INITIALISING == protocol::kFlagInitialising);
static_assert(compass_msg_ATTITUDE_MAG_DISTURBANCE == protocol::kFlagMagDisturbance);
static_assert(compass_msg_ATTITUDE_ACCEL_REJECTED == protocol::kFlagAccRejected);
static_assert(compass_msg_ATTITUDE_MAG_UNAVAILABLE == protocol::kFlagMagUnavailable);
static_assert(compass_msg_ATTITUDE_GYRO_BIAS_CONVERGED == protocol::kFlagGyroBiasConverged);
static_assert(compass_msg_ATTITUDE_AT_REST == protocol::kFlagAtRest);
static_assert(compass_msg_ATTITUDE_GYRO_SATURATED == protocol::kFlagGyroSaturated);
// The IDL's CalibrationState has the protocol's order.
static_assert(compass_msg_RECEIVED == static_cast<int>(protocol::CalibrationState::kReceived));
static_assert(compass_msg_FAILED == static_cast<int>(protocol::CalibrationState::kFailed));

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRadToDeg = 180.0 / M_PI;

template <class T>
void set_times(T& s, const std::string& id, uint64_t device_us, int64_t host_ns, int64_t sample_ns) {
  copy_string(s.device_id, id);
  s.device_time_us = device_us;
  s.host_receive_time_ns = host_ns;
  s.sample_time_ns = sample_ns;
}

compass_msg_CalibrationState calibration_state(protocol::CalibrationState c) {
  const auto v = static_cast<uint8_t>(c);
  return v <= compass_msg_RECEIVED ? static_cast<compass_msg_CalibrationState>(v) : compass_msg_FAILED;
}

bool is_telemetry(protocol::MessageType t) {
  using protocol::MessageType;
  return t == MessageType::kRawImu || t == MessageType::kRawMag || t == MessageType::kEnvironment ||
         t == MessageType::kAttitude;
}

bool needs_scales(protocol::MessageType t) {
  using protocol::MessageType;
  return t == MessageType::kRawImu || t == MessageType::kRawMag || t == MessageType::kEnvironment;
}

}  // namespace

double scale_from_f32(float f) {
  // Scales travel as f32: 1/100 arrives as 0.0099999998. The shortest decimal that round-trips to
  // the same float is what the firmware meant (0.01); read that as a double.
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, f);
  double d = f;
  if (r.ec == std::errc()) std::from_chars(buf, r.ptr, d);
  return d;
}

double barometric_altitude_m(double pressure_pa) {
  if (!(pressure_pa > 0)) return kNaN;
  return 44330.77 * (1.0 - std::pow(pressure_pa / 101325.0, 0.190263));
}

void rotate_to_true_north(const double q[4], double declination_deg, double out[4]) {
  // (cos(-D/2), 0, 0, sin(-D/2)) ⊗ q
  const double half = -declination_deg / kRadToDeg / 2;
  const double c = std::cos(half), s = std::sin(half);
  const double w = c * q[0] - s * q[3], x = c * q[1] - s * q[2], y = c * q[2] + s * q[1], z = c * q[3] + s * q[0];
  const double sign = w < 0 ? -1.0 : 1.0;  // the hemisphere map_attitude keeps
  out[0] = sign * w;
  out[1] = sign * x;
  out[2] = sign * y;
  out[3] = sign * z;
}

std::string firmware_version_string(const protocol::DeviceInfo& d) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%u.%u.%u+%08x", unsigned{d.fw_major}, unsigned{d.fw_minor}, unsigned{d.fw_patch},
                static_cast<unsigned>(d.fw_build_id));
  return buf;
}

std::string unique_id_hex(const uint8_t uid[12]) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (int i = 0; i < 12; ++i) {
    s += digits[uid[i] >> 4];
    s += digits[uid[i] & 0xF];
  }
  return s;
}

SampleMapper::SampleMapper(SampleMapperSettings settings) : settings_(std::move(settings)) {}

uint64_t SampleMapper::device_time_us(const protocol::Message& m) {
  if (m.header.flags & protocol::kHeaderFlagSeqRestart) {
    if (time_.state().restarts > 0 || time_.anchored() || info_) ++counters_.device_reboots;
    time_.restart(m.header.t_dev_us);
    return time_.state().last_us;
  }
  if (const auto* st = m.get<protocol::Status>()) {
    time_.anchor(st->uptime_us);
    return st->uptime_us;
  }
  return time_.unwrap(m.header.t_dev_us);
}

MappedSample SampleMapper::map(const protocol::Message& m, int64_t host_ns, const Clock& clock) {
  using protocol::MessageType;
  const MessageType type = m.type();
  if (static_cast<uint8_t>(type) & 0x80) {  // host -> device types: not ours to receive
    ++counters_.host_to_device_types;
    return std::monostate{};
  }
  const uint64_t device_us = device_time_us(m);
  if (is_telemetry(type) && !time_.anchored()) {
    ++counters_.dropped_no_time_anchor;
    return std::monostate{};
  }
  if (needs_scales(type) && !info_) {
    ++counters_.dropped_no_device_info;
    return std::monostate{};
  }
  SampleStamps stamps{device_us, host_ns, host_ns};
  if (clock) {
    if (auto t = clock(device_us, host_ns)) stamps.sample_time_ns = *t;
  }
  return map_stamped(m, stamps);
}

MappedSample SampleMapper::map(const protocol::Message& m, const SampleStamps& stamps) {
  if (static_cast<uint8_t>(m.type()) & 0x80) {
    ++counters_.host_to_device_types;
    return std::monostate{};
  }
  if (needs_scales(m.type()) && !info_) {
    ++counters_.dropped_no_device_info;
    return std::monostate{};
  }
  return map_stamped(m, stamps);
}

MappedSample SampleMapper::map_stamped(const protocol::Message& m, const SampleStamps& stamps) {
  using protocol::MessageType;
  const MessageType type = m.type();
  const uint64_t device_us = stamps.device_time_us;
  const int64_t host_ns = stamps.host_receive_time_ns;
  const int64_t sample_ns = stamps.sample_time_ns;
  const std::string& id = settings_.device_id;
  ++counters_.mapped;
  if (m.header.flags & protocol::kHeaderFlagSeqRestart) boot_since_calibration_ = true;
  // A telemetry sample with its device id, times and frame sequence number.
  const auto stamped = [&](auto s) -> MappedSample {
    set_times(s, id, device_us, host_ns, sample_ns);
    s.frame_seq = m.header.seq;
    return s;
  };
  switch (type) {
    case MessageType::kRawImu: return stamped(map_imu(m.payload.raw_imu));
    case MessageType::kRawMag: return stamped(map_mag(m.payload.raw_mag));
    case MessageType::kEnvironment: return stamped(map_environment(m.payload.environment));
    case MessageType::kAttitude: return stamped(map_attitude(m.payload.attitude));
    case MessageType::kDeviceInfo: {
      const auto& d = m.payload.device_info;
      if (d.proto_major != protocol::kProtoMajor) {
        ++counters_.incompatible_device_info;
        --counters_.mapped;
        return std::monostate{};
      }
      if (info_ && info_->boot_counter != d.boot_counter && !(m.header.flags & protocol::kHeaderFlagSeqRestart))
        ++counters_.device_reboots;  // rebooted while its first frames were lost
      info_ = d;
      scales_ = Scales{scale_from_f32(d.acc_m_s2_per_count),  scale_from_f32(d.gyro_rad_s_per_count),
                       scale_from_f32(d.imu_temp_c_per_count), scale_from_f32(d.mag_ut_per_count),
                       scale_from_f32(d.pressure_pa_per_count), scale_from_f32(d.baro_temp_c_per_count)};
      auto s = map_info(d);
      set_times(s, id, device_us, host_ns, sample_ns);
      return s;
    }
    case MessageType::kCalibration: {
      calibration_ = m.payload.calibration.model;
      have_calibration_ = true;
      auto s = map_calibration(calibration_);
      set_times(s, id, device_us, host_ns, sample_ns);
      boot_since_calibration_ = set_calibration_acked_ = false;
      calibration_sample_ = s;
      calibration_update_ = false;
      return s;
    }
    case MessageType::kStatus: {
      status_ = DeviceStatusUpdate{m.payload.status, device_us};
      note_status_calibration_state(m.payload.status.calibration_state, stamps);
      return *status_;
    }
    case MessageType::kAck:
      if (m.payload.ack.command_type == MessageType::kSetCalibration && m.payload.ack.result == protocol::ResultCode::kOk)
        set_calibration_acked_ = true;
      return CommandAnswer{true, m.payload.ack.command_seq, m.payload.ack.command_type, m.payload.ack.result};
    case MessageType::kNack:
      return CommandAnswer{false, m.payload.nack.command_seq, m.payload.nack.command_type, m.payload.nack.result};
    case MessageType::kTimeSyncReply:
      return TimeSyncAnswer{m.payload.time_sync_reply, host_ns};
    case MessageType::kText:
      return DeviceText{m.payload.text.severity,
                        std::string(m.payload.text.text, std::min<size_t>(m.payload.text.length, protocol::kMaxTextSize))};
    default:
      --counters_.mapped;
      return std::monostate{};
  }
}

compass_msg_Attitude SampleMapper::map_attitude(const protocol::Attitude& a) const {
  compass_msg_Attitude s{};
  s.source = compass_msg_DEVICE;
  double q[4];
  double n2 = 0;
  for (int i = 0; i < 4; ++i) {
    q[i] = a.q_counts[i] / static_cast<double>(protocol::kQuatCountsPerUnit);
    n2 += q[i] * q[i];
  }
  const double n = std::sqrt(n2);
  if (n > 0) {
    for (double& v : q) v /= n;  // Q14 rounding leaves |q| a little off 1
  } else {
    q[0] = 1, q[1] = q[2] = q[3] = 0;
  }
  if (q[0] < 0)
    for (double& v : q) v = -v;  // one hemisphere, for readers comparing samples
  const EulerDeg e = euler_from_quaternion(q);
  s.roll_deg = e.roll_deg;
  s.pitch_deg = e.pitch_deg;
  s.heading_magnetic_deg = e.heading_deg;
  s.flags = a.flags;
  // The device estimates against magnetic north; published, q_body_to_enu is in the frame the
  // host's estimate is in: true north once the declination is known.
  if (settings_.declination_deg) {
    s.declination_deg = *settings_.declination_deg;
    s.heading_true_deg = wrap_360(e.heading_deg + *settings_.declination_deg);
    s.flags |= compass_msg_ATTITUDE_TRUE_HEADING;
    rotate_to_true_north(q, *settings_.declination_deg, s.q_body_to_enu);
  } else {
    s.declination_deg = kNaN;
    s.heading_true_deg = kNaN;
    std::copy(q, q + 4, s.q_body_to_enu);
  }
  if (a.heading_accuracy_counts == protocol::kHeadingAccuracyUnknown) {
    s.heading_accuracy_deg = kNaN;
    s.flags |= compass_msg_ATTITUDE_HEADING_ACCURACY_UNKNOWN;
  } else {
    s.heading_accuracy_deg = a.heading_accuracy_counts * static_cast<double>(protocol::kHeadingAccuracyRadPerCount) * kRadToDeg;
  }
  s.estimator_id = static_cast<uint8_t>(a.estimator_id);
  return s;
}

compass_msg_RawImu SampleMapper::map_imu(const protocol::RawImu& r) const {
  compass_msg_RawImu s{};
  const double acc = scales_.acc_m_s2, gyro = scales_.gyro_rad_s;
  for (int i = 0; i < 3; ++i) {
    s.accel_m_s2[i] = r.acc_counts[i] * acc;
    s.gyro_rad_s[i] = r.gyro_counts[i] * gyro;
  }
  s.temperature_c = r.temp_counts * scales_.imu_temp_c;
  s.saturation_flags = r.saturation;
  return s;
}

compass_msg_RawMag SampleMapper::map_mag(const protocol::RawMag& r) const {
  compass_msg_RawMag s{};
  const double k = scales_.mag_ut;
  for (int i = 0; i < 3; ++i) s.field_measured_ut[i] = r.mag_counts[i] * k;
  s.calibrated = have_calibration_ && calibration_.calibration_id != 0;
  if (s.calibrated) {
    core::device::apply_mag_calibration(calibration_, s.field_measured_ut, s.field_calibrated_ut);
  } else {
    std::copy(s.field_measured_ut, s.field_measured_ut + 3, s.field_calibrated_ut);
  }
  s.status = r.status;
  return s;
}

compass_msg_Environment SampleMapper::map_environment(const protocol::Environment& e) const {
  compass_msg_Environment s{};
  s.pressure_pa = (e.valid & protocol::kEnvPressureValid) ? e.pressure_counts * scales_.pressure_pa : kNaN;
  s.temperature_c = (e.valid & protocol::kEnvTemperatureValid) ? e.temp_counts * scales_.baro_temp_c : kNaN;
  s.altitude_m = barometric_altitude_m(s.pressure_pa);
  return s;
}

compass_msg_DeviceInfo SampleMapper::map_info(const protocol::DeviceInfo& d) const {
  compass_msg_DeviceInfo s{};
  copy_string(s.device_name, settings_.device_name);
  copy_string(s.hostname, settings_.hostname);
  copy_string(s.publisher, settings_.publisher);
  copy_string(s.port, settings_.port);
  copy_string(s.ros2_namespace, settings_.ros2_namespace);
  std::memcpy(s.unique_id, d.uid, 12);
  copy_string(s.unique_id_hex, unique_id_hex(d.uid));
  s.protocol_major = d.proto_major;
  s.protocol_minor = d.proto_minor;
  copy_string(s.firmware_version, firmware_version_string(d));
  s.firmware_build_id = d.fw_build_id;
  s.boot_count = d.boot_counter;
  s.reset_cause = static_cast<uint8_t>(d.reset_cause);
  s.imu_chip_id = d.imu_chip_id;
  s.imu_revision = d.imu_revision;
  s.mag_chip_id = d.mag_chip_id;
  s.baro_chip_id = d.baro_chip_id;
  s.accel_range_m_s2 = d.acc_full_scale_m_s2;
  s.gyro_range_rad_s = d.gyro_full_scale_rad_s;
  s.mag_range_ut = d.mag_full_scale_ut;
  s.accel_scale_m_s2 = scales_.acc_m_s2;
  s.gyro_scale_rad_s = scales_.gyro_rad_s;
  s.mag_scale_ut = scales_.mag_ut;
  s.imu_temperature_scale_c = scales_.imu_temp_c;
  s.pressure_scale_pa = scales_.pressure_pa;
  s.baro_temperature_scale_c = scales_.baro_temp_c;
  s.imu_rate_hz = d.rates.imu_rate_chz / 100.0;
  s.mag_rate_hz = d.rates.mag_rate_chz / 100.0;
  s.attitude_rate_hz = d.rates.attitude_rate_chz / 100.0;
  s.environment_rate_hz = d.rates.environment_rate_chz / 100.0;
  s.status_rate_hz = d.rates.status_rate_chz / 100.0;
  s.info_period_s = d.rates.info_period_ms / 1000.0;
  s.estimator_id = static_cast<uint8_t>(d.estimator_id);
  s.uart_baud = d.uart_baud;
  s.calibration_id = d.calibration_id;
  return s;
}

compass_msg_Calibration SampleMapper::map_calibration(const protocol::CalibrationModel& c) const {
  compass_msg_Calibration s{};
  copy_calibration_model(c, s);
  s.state = model_state_after_calibration_frame(c);
  return s;
}

// The device sends CALIBRATION when it boots, after a SET_CALIBRATION (ACKed just before) and at
// the end of a calibration run it fitted; its STATUS says the new state only up to a second later.
compass_msg_CalibrationState SampleMapper::model_state_after_calibration_frame(const protocol::CalibrationModel& c) const {
  if (c.calibration_id == 0) return compass_msg_NONE;
  if (set_calibration_acked_) return compass_msg_RECEIVED;
  if (boot_since_calibration_ || !status_) return compass_msg_LOADED;
  return status_->status.calibration_state == protocol::CalibrationState::kCollecting ? compass_msg_FITTED
                                                                                       : compass_msg_LOADED;
}

// A STATUS may change the state of the model in use (CALIBRATION_STORE makes it LOADED). A run
// under way or a failed one leaves the model, and so its state, as it was.
void SampleMapper::note_status_calibration_state(protocol::CalibrationState state, const SampleStamps& stamps) {
  using protocol::CalibrationState;
  if (!calibration_sample_ || state == CalibrationState::kCollecting || state == CalibrationState::kFailed) return;
  const compass_msg_CalibrationState now = calibration_state(state);
  if (now == compass_msg_FAILED || now == calibration_sample_->state) return;  // FAILED: an unknown value
  if ((now == compass_msg_NONE) != (calibration_sample_->calibration_id == 0)) return;  // not about this model
  calibration_sample_->state = now;
  calibration_sample_->device_time_us = stamps.device_time_us;
  calibration_sample_->host_receive_time_ns = stamps.host_receive_time_ns;
  calibration_sample_->sample_time_ns = stamps.sample_time_ns;
  calibration_update_ = true;
}

std::optional<compass_msg_Calibration> SampleMapper::take_calibration_update() {
  if (!calibration_update_) return std::nullopt;
  calibration_update_ = false;
  return calibration_sample_;
}

void SampleMapper::fill_status(compass_msg_DeviceStatus& out) const {
  copy_string(out.device_id, settings_.device_id);
  if (info_) copy_string(out.firmware_version, firmware_version_string(*info_));
  if (!status_) return;
  const auto& st = status_->status;
  out.device_time_us = status_->device_time_us;
  out.device_uptime_us = st.uptime_us;
  out.device_loop_load = st.loop_load_permyriad / 10000.0;
  out.sensor_health = st.sensor_health;
  out.self_test = st.self_test;
  out.i2c_errors = uint32_t{st.i2c_errors_imu} + st.i2c_errors_mag + st.i2c_errors_baro;
  out.dropped_samples = st.dropped_samples;
  out.device_tx_frames_dropped = st.tx_frames_dropped;
  out.device_rx_frames_rejected = st.rx_frames_rejected;
  out.calibration_state = calibration_state(st.calibration_state);
}

}  // namespace compass::bridge
