// Host → device: every command frame the decoder accepts is answered (ACK/NACK with its seq and
// type; GET_INFO by DEVICE_INFO, TIME_SYNC by TIME_SYNC_REPLY, both with the REPLY flag). Frames the
// decoder rejects are counted (STATUS rx_frames_rejected); they carry no trustworthy seq to NACK.
#include <cmath>

#include "core/device/device.hpp"
#include "core/device/calibration_apply.hpp"
#include "protocol/profiles.hpp"

namespace compass::core::device {

using protocol::MessageType;
using protocol::ResultCode;

namespace {
constexpr std::size_t kRxChunk = 64;
constexpr int kRxChunksPerPoll = 8;          // bounded work per poll
constexpr std::uint16_t kDefaultMagCalibrationS = 30;
constexpr std::uint16_t kDefaultGyroCalibrationS = 5;
constexpr float kMinSpanUt = 20.f;           // each axis must swing this much for a min/max fit
constexpr float kMaxGyroSpreadRadS = 0.05f;  // the unit must be still for a gyro-bias run

// sum += x with the rounding error kept in lo (Neumaier): thousands of samples averaged in
// float as exactly as in double, without the soft-double library on the MCU.
void add_compensated(float& sum, float& lo, float x) {
  const float t = sum + x;
  lo += std::fabs(sum) >= std::fabs(x) ? (sum - t) + x : (x - t) + sum;
  sum = t;
}
}  // namespace

void Device::service_rx(std::uint64_t now_us) {
  std::uint8_t chunk[kRxChunk];
  for (int c = 0; c < kRxChunksPerPoll; ++c) {
    const std::size_t n = link_.read(chunk, sizeof chunk);
    if (n == 0) break;
    decoder_.feed(chunk, n, [&](const protocol::Message& m) { handle_command(m, now_us); });
  }
  const protocol::DecoderCounters& d = decoder_.counters();
  const std::uint64_t rejected = d.crc_errors + d.cobs_errors + d.short_frames + d.oversize + d.unknown_type + d.bad_version;
  if (rejected > rx_rejected_seen_) {
    saturating_increment(counters_.rx_bad_frames, static_cast<std::uint32_t>(rejected - rx_rejected_seen_));
    rx_rejected_seen_ = rejected;
  }
}

bool Device::save_params() {
  std::uint8_t record[kParamsRecordSize];
  serialize_params(params_, record);
  saturating_increment(counters_.param_saves);
  // On the F103 this blocks for the erase (≈20-40 ms): sampling pauses; the IMU's sample counter
  // tells service_imu() how many samples went by, and STATUS reports them as dropped.
  if (!storage_.store(record, sizeof record)) {
    saturating_increment(counters_.param_save_failures);
    return false;
  }
  counters_.params_from_storage = true;
  return true;
}

ResultCode Device::set_rates(const protocol::Rates& requested) {
  // Nearest supported: no stream faster than its source (status at most 10 Hz).
  const auto cap = [](std::uint16_t chz, float source_hz) {
    const float max_chz = source_hz * 100.f;
    return static_cast<float>(chz) > max_chz ? static_cast<std::uint16_t>(max_chz + 0.5f) : chz;
  };
  const float imu_hz = drivers::qmi8658c::odr_hz(params_.imu.odr_code);
  protocol::Rates r{};
  r.imu_rate_chz = cap(requested.imu_rate_chz, imu_hz);
  r.mag_rate_chz = cap(requested.mag_rate_chz, drivers::qmc5883l::odr_hz(params_.mag.odr_code));
  r.attitude_rate_chz = cap(requested.attitude_rate_chz, imu_hz);
  r.environment_rate_chz = cap(requested.environment_rate_chz, drivers::hp5806::rate_hz(params_.baro.pressure_rate_code));
  r.status_rate_chz = cap(requested.status_rate_chz, 10.f);
  r.info_period_ms = requested.info_period_ms;
  if (r.info_period_ms != 0 && r.info_period_ms < 500) r.info_period_ms = 500;
  // The streams must leave room for replies: at most 75 % of the line (PROTOCOL.md §6).
  if (!protocol::fits_line(r, identity_.uart_baud)) return ResultCode::kBadArgument;
  params_.rates = r;
  configure_streams();
  return ResultCode::kOk;
}

void Device::calibration_sample_mag(const float mag_ut[3]) {
  CalibrationRun& c = calibration_run_;
  if (c.kind != protocol::CalibrationKind::kMagnetometer) return;
  std::uint8_t octant = 0;
  for (int i = 0; i < 3; ++i) {
    if (c.samples == 0 || mag_ut[i] < c.min[i]) c.min[i] = mag_ut[i];
    if (c.samples == 0 || mag_ut[i] > c.max[i]) c.max[i] = mag_ut[i];
    add_compensated(c.sum[i], c.sum_lo[i], mag_ut[i]);
  }
  // Coverage: octants of the direction relative to the running centre.
  for (int i = 0; i < 3; ++i) {
    const float centre = c.samples ? (c.sum[i] + c.sum_lo[i]) / static_cast<float>(c.samples) : 0.f;
    if (mag_ut[i] > centre) octant = static_cast<std::uint8_t>(octant | (1u << i));
  }
  c.octants = static_cast<std::uint8_t>(c.octants | (1u << octant));
  ++c.samples;
}

void Device::calibration_sample_gyro(const float gyro_rad_s[3]) {
  CalibrationRun& c = calibration_run_;
  if (c.kind != protocol::CalibrationKind::kGyroBias) return;
  for (int i = 0; i < 3; ++i) {
    if (c.samples == 0 || gyro_rad_s[i] < c.gyro_min[i]) c.gyro_min[i] = gyro_rad_s[i];
    if (c.samples == 0 || gyro_rad_s[i] > c.gyro_max[i]) c.gyro_max[i] = gyro_rad_s[i];
    add_compensated(c.sum[i], c.sum_lo[i], gyro_rad_s[i]);
  }
  ++c.samples;
}

void Device::finish_calibration(std::uint64_t now_us) {
  (void)now_us;
  CalibrationRun& c = calibration_run_;
  protocol::CalibrationModel m = params_.calibration;
  bool ok = c.samples >= 10;
  if (c.kind == protocol::CalibrationKind::kMagnetometer) {
    // The thesis's min/max method on all three axes: offset from the extremes, diagonal scale from
    // the spans (the largest span kept as the reference).
    float span[3], max_span = 0.f;
    for (int i = 0; i < 3; ++i) {
      span[i] = c.max[i] - c.min[i];
      if (span[i] < kMinSpanUt) ok = false;
      if (span[i] > max_span) max_span = span[i];
    }
    if (ok) {
      for (int i = 0; i < 9; ++i) m.soft_iron[i] = 0.f;
      for (int i = 0; i < 3; ++i) {
        m.hard_iron_ut[i] = 0.5f * (c.max[i] + c.min[i]);
        m.soft_iron[4 * i] = max_span / span[i];
      }
      int octants = 0;
      for (int i = 0; i < 8; ++i) octants += (c.octants >> i) & 1;
      m.coverage = static_cast<float>(octants) / 8.f;
      m.fit_residual_ut = NAN;  // min/max is not a fit: no residual
    }
  } else {
    // The mean at rest is the bias at the current temperature; the model holds it at its reference.
    const float dt = calibration_temperature_offset_c(m, last_imu_temp_c_);
    for (int i = 0; i < 3; ++i) {
      if (c.gyro_max[i] - c.gyro_min[i] > kMaxGyroSpreadRadS) ok = false;
      if (c.samples)
        m.gyro_bias_rad_s[i] = (c.sum[i] + c.sum_lo[i]) / static_cast<float>(c.samples) -
                               m.gyro_bias_tempco_rad_s_per_c[i] * dt;
    }
  }
  if (!ok || !calibration_valid(m)) {
    calibration_state_ = protocol::CalibrationState::kFailed;
    return;
  }
  ++calibration_counter_;
  m.calibration_id = (params_.boot_count << 16) | (calibration_counter_ & 0xFFFFu);
  if (m.calibration_id == 0) m.calibration_id = 1;
  params_.calibration = m;
  calibration_state_ = protocol::CalibrationState::kFitted;
  select_estimator();  // the old attitude was made with the old calibration
  send_calibration();
}

void Device::handle_command(const protocol::Message& m, std::uint64_t now_us) {
  const protocol::Header& h = m.header;
  switch (h.type) {
    case MessageType::kGetInfo:
      if (send_device_info(protocol::kHeaderFlagReply)) saturating_increment(counters_.commands_ok);
      return;
    case MessageType::kTimeSync: {
      protocol::TimeSyncReply r{};
      r.host_time_us = m.payload.time_sync.host_time_us;
      r.device_rx_us = now_us;
      r.device_tx_us = clock_.now_us();
      if (send(r, r.device_tx_us, protocol::kHeaderFlagReply)) saturating_increment(counters_.commands_ok);
      return;
    }
    case MessageType::kSetRates: {
      const ResultCode r = set_rates(m.payload.set_rates.rates);
      send_ack(h, r);
      if (r == ResultCode::kOk) send_device_info(0);  // the rates in force
      return;
    }
    case MessageType::kSetEstimator: {
      const auto id = m.payload.set_estimator.estimator_id;
      if (static_cast<std::uint8_t>(id) > static_cast<std::uint8_t>(EstimatorId::kAhrs)) {
        send_ack(h, ResultCode::kBadArgument);
        return;
      }
      params_.estimator = id;
      select_estimator();
      send_ack(h, ResultCode::kOk);
      return;
    }
    case MessageType::kStartCalibration: {
      const protocol::StartCalibration& s = m.payload.start_calibration;
      if (s.kind != protocol::CalibrationKind::kMagnetometer && s.kind != protocol::CalibrationKind::kGyroBias) {
        send_ack(h, s.kind == protocol::CalibrationKind::kAccelerometer ? ResultCode::kNotSupported : ResultCode::kBadArgument);
        return;
      }
      if (calibration_state_ == protocol::CalibrationState::kCollecting) {
        send_ack(h, ResultCode::kBusy);
        return;
      }
      calibration_run_ = CalibrationRun{};
      calibration_run_.kind = s.kind;
      const std::uint16_t duration = s.duration_s ? s.duration_s
                                     : s.kind == protocol::CalibrationKind::kMagnetometer ? kDefaultMagCalibrationS
                                                                                          : kDefaultGyroCalibrationS;
      calibration_run_.end_us = now_us + static_cast<std::uint64_t>(duration) * 1000000u;
      calibration_state_ = protocol::CalibrationState::kCollecting;
      send_ack(h, ResultCode::kOk);
      return;
    }
    case MessageType::kSetCalibration: {
      const protocol::CalibrationModel& model = m.payload.set_calibration.model;
      if (!calibration_valid(model)) {
        send_ack(h, ResultCode::kBadArgument);
        return;
      }
      params_.calibration = model;
      calibration_state_ = model.calibration_id ? protocol::CalibrationState::kReceived : protocol::CalibrationState::kNone;
      select_estimator();
      send_ack(h, ResultCode::kOk);
      send_calibration();
      return;
    }
    case MessageType::kSaveParams:
      if (m.payload.save_params.magic != protocol::kSaveParamsMagic) {
        send_ack(h, ResultCode::kBadMagic);
        return;
      }
      if (calibration_state_ == protocol::CalibrationState::kCollecting) {
        send_ack(h, ResultCode::kBusy);
        return;
      }
      if (!save_params()) {
        send_ack(h, ResultCode::kStorageError);
        return;
      }
      if (params_.calibration.calibration_id) calibration_state_ = protocol::CalibrationState::kLoaded;
      send_ack(h, ResultCode::kOk);  // after the read-back
      return;
    case MessageType::kReboot:
      if (m.payload.reboot.magic != protocol::kRebootMagic) {
        send_ack(h, ResultCode::kBadMagic);
        return;
      }
      if (m.payload.reboot.mode != protocol::RebootMode::kNormal) {
        send_ack(h, ResultCode::kNotSupported);
        return;
      }
      send_ack(h, ResultCode::kOk);
      reboot_requested_ = true;
      return;
    default:
      // A device → host type, or a host type this firmware does not implement.
      send_ack(h, ResultCode::kUnknownCommand);
      return;
  }
}

}  // namespace compass::core::device
