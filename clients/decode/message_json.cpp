#include "clients/decode/message_json.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include "core/estimator.hpp"

namespace compass::decode {
namespace {

using namespace compass::protocol;

// Floats go out as the double of the same value: printed shortest, so they parse back exactly.
double f(float v) { return static_cast<double>(v); }

template <typename T, std::size_t N>
Json array_of(const T (&values)[N]) {
  Json a = Json::array();
  for (const auto& v : values) {
    if constexpr (std::is_same_v<T, float>)
      a.push_back(f(v));
    else
      a.push_back(v);
  }
  return a;
}

template <typename T, std::size_t N>
Json scaled(const T (&counts)[N], float per_count) {
  Json a = Json::array();
  for (const auto& c : counts) a.push_back(static_cast<double>(c) * static_cast<double>(per_count));
  return a;
}

std::string hex(const std::uint8_t* bytes, std::size_t n) {
  std::string s;
  char buf[3];
  for (std::size_t i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, "%02x", bytes[i]);
    s += buf;
  }
  return s;
}

const char* reset_cause_name(ResetCause c) {
  switch (c) {
    case ResetCause::kUnknown: return "unknown";
    case ResetCause::kPowerOn: return "power_on";
    case ResetCause::kPin: return "pin";
    case ResetCause::kSoftware: return "software";
    case ResetCause::kIndependentWatchdog: return "independent_watchdog";
    case ResetCause::kWindowWatchdog: return "window_watchdog";
    case ResetCause::kLowPower: return "low_power";
    case ResetCause::kBrownOut: return "brown_out";
  }
  return "unknown";
}

const char* estimator_name(core::EstimatorId id) {
  switch (id) {
    case core::EstimatorId::kNone: return "none";
    case core::EstimatorId::kThesis: return "thesis";
    case core::EstimatorId::kAhrs: return "ahrs";
  }
  return "unknown";
}

const char* result_name(ResultCode r) {
  switch (r) {
    case ResultCode::kOk: return "ok";
    case ResultCode::kUnknownCommand: return "unknown_command";
    case ResultCode::kBadArgument: return "bad_argument";
    case ResultCode::kBusy: return "busy";
    case ResultCode::kNotSupported: return "not_supported";
    case ResultCode::kStorageError: return "storage_error";
    case ResultCode::kBadMagic: return "bad_magic";
  }
  return "unknown";
}

const char* calibration_state_name(CalibrationState s) {
  switch (s) {
    case CalibrationState::kNone: return "none";
    case CalibrationState::kLoaded: return "loaded";
    case CalibrationState::kCollecting: return "collecting";
    case CalibrationState::kFitted: return "fitted";
    case CalibrationState::kFailed: return "failed";
    case CalibrationState::kReceived: return "received";
  }
  return "unknown";
}

const char* severity_name(TextSeverity s) {
  switch (s) {
    case TextSeverity::kDebug: return "debug";
    case TextSeverity::kInfo: return "info";
    case TextSeverity::kWarning: return "warning";
    case TextSeverity::kError: return "error";
  }
  return "unknown";
}

template <typename E>
unsigned raw(E e) {
  return static_cast<unsigned>(e);
}

void put_rates(Json& j, const Rates& r) {
  j["imu_rate_chz"] = r.imu_rate_chz;
  j["mag_rate_chz"] = r.mag_rate_chz;
  j["attitude_rate_chz"] = r.attitude_rate_chz;
  j["environment_rate_chz"] = r.environment_rate_chz;
  j["status_rate_chz"] = r.status_rate_chz;
  j["info_period_ms"] = r.info_period_ms;
}

void put_model(Json& j, const CalibrationModel& c) {
  j["calibration_id"] = c.calibration_id;
  j["hard_iron_ut"] = array_of(c.hard_iron_ut);
  j["soft_iron"] = array_of(c.soft_iron);
  j["mag_to_imu_wxyz"] = array_of(c.mag_to_imu_wxyz);
  j["gyro_bias_rad_s"] = array_of(c.gyro_bias_rad_s);
  j["acc_bias_m_s2"] = array_of(c.acc_bias_m_s2);
  j["acc_scale"] = array_of(c.acc_scale);
  j["fit_residual_ut"] = f(c.fit_residual_ut);
  j["coverage"] = f(c.coverage);
  // Protocol 1.1 (a 1.0 frame decodes with identity / 0 / 25 here, as the codec fills them in).
  j["acc_misalignment"] = array_of(c.acc_misalignment);
  j["gyro_matrix"] = array_of(c.gyro_matrix);
  j["acc_bias_tempco_m_s2_per_c"] = array_of(c.acc_bias_tempco_m_s2_per_c);
  j["gyro_bias_tempco_rad_s_per_c"] = array_of(c.gyro_bias_tempco_rad_s_per_c);
  j["reference_temperature_c"] = f(c.reference_temperature_c);
}

void put_payload(Json& j, const Message& m, const std::optional<DeviceInfo>& info) {
  const auto* si = info ? &*info : nullptr;
  if (auto* d = m.get<DeviceInfo>()) {
    j["info_proto_major"] = d->proto_major;
    j["info_proto_minor"] = d->proto_minor;
    j["fw_major"] = d->fw_major;
    j["fw_minor"] = d->fw_minor;
    j["fw_patch"] = d->fw_patch;
    j["fw_build_id"] = d->fw_build_id;
    j["uid"] = hex(d->uid, sizeof d->uid);
    j["boot_counter"] = d->boot_counter;
    j["reset_cause"] = raw(d->reset_cause);
    j["reset_cause_name"] = reset_cause_name(d->reset_cause);
    j["imu_chip_id"] = d->imu_chip_id;
    j["imu_revision"] = d->imu_revision;
    j["mag_chip_id"] = d->mag_chip_id;
    j["baro_chip_id"] = d->baro_chip_id;
    j["acc_full_scale_m_s2"] = f(d->acc_full_scale_m_s2);
    j["gyro_full_scale_rad_s"] = f(d->gyro_full_scale_rad_s);
    j["mag_full_scale_ut"] = f(d->mag_full_scale_ut);
    j["acc_m_s2_per_count"] = f(d->acc_m_s2_per_count);
    j["gyro_rad_s_per_count"] = f(d->gyro_rad_s_per_count);
    j["imu_temp_c_per_count"] = f(d->imu_temp_c_per_count);
    j["mag_ut_per_count"] = f(d->mag_ut_per_count);
    j["mag_temp_c_per_count"] = f(d->mag_temp_c_per_count);
    j["pressure_pa_per_count"] = f(d->pressure_pa_per_count);
    j["baro_temp_c_per_count"] = f(d->baro_temp_c_per_count);
    put_rates(j, d->rates);
    j["estimator_id"] = raw(d->estimator_id);
    j["estimator_name"] = estimator_name(d->estimator_id);
    j["uart_baud"] = d->uart_baud;
    j["calibration_id"] = d->calibration_id;
  } else if (auto* imu = m.get<RawImu>()) {
    j["acc_counts"] = array_of(imu->acc_counts);
    j["gyro_counts"] = array_of(imu->gyro_counts);
    j["temp_counts"] = imu->temp_counts;
    j["saturation"] = imu->saturation;
    if (si) {
      j["acc_m_s2"] = scaled(imu->acc_counts, si->acc_m_s2_per_count);
      j["gyro_rad_s"] = scaled(imu->gyro_counts, si->gyro_rad_s_per_count);
      j["temp_c"] = imu->temp_counts * static_cast<double>(si->imu_temp_c_per_count);
    }
  } else if (auto* mag = m.get<RawMag>()) {
    j["mag_counts"] = array_of(mag->mag_counts);
    j["temp_counts"] = mag->temp_counts;
    j["status"] = mag->status;
    if (si) {
      j["mag_ut"] = scaled(mag->mag_counts, si->mag_ut_per_count);
      j["temp_c"] = mag->temp_counts * static_cast<double>(si->mag_temp_c_per_count);
    }
  } else if (auto* env = m.get<Environment>()) {
    j["pressure_counts"] = env->pressure_counts;
    j["temp_counts"] = env->temp_counts;
    j["valid"] = env->valid;
    if (si) {
      j["pressure_pa"] = env->pressure_counts * static_cast<double>(si->pressure_pa_per_count);
      j["temp_c"] = env->temp_counts * static_cast<double>(si->baro_temp_c_per_count);
    }
  } else if (auto* att = m.get<Attitude>()) {
    j["q_counts"] = array_of(att->q_counts);
    j["estimator_id"] = raw(att->estimator_id);
    j["estimator_name"] = estimator_name(att->estimator_id);
    j["estimator_flags"] = att->flags;
    j["heading_accuracy_counts"] = att->heading_accuracy_counts;
    if (si) {  // the Q14 and 1e-4 rad scales are fixed by the protocol; emitted with the other SI fields
      Json q = Json::array();
      for (auto c : att->q_counts) q.push_back(c / static_cast<double>(kQuatCountsPerUnit));
      j["q_wxyz"] = q;
      j["heading_accuracy_rad"] = att->heading_accuracy_counts == kHeadingAccuracyUnknown
                                      ? std::numeric_limits<double>::quiet_NaN()
                                      : att->heading_accuracy_counts * 1e-4;
    }
  } else if (auto* st = m.get<Status>()) {
    j["uptime_us"] = st->uptime_us;
    j["loop_load_permyriad"] = st->loop_load_permyriad;
    j["sensor_health"] = st->sensor_health;
    j["i2c_errors_imu"] = st->i2c_errors_imu;
    j["i2c_errors_mag"] = st->i2c_errors_mag;
    j["i2c_errors_baro"] = st->i2c_errors_baro;
    j["dropped_samples"] = st->dropped_samples;
    j["tx_frames_dropped"] = st->tx_frames_dropped;
    j["rx_frames_rejected"] = st->rx_frames_rejected;
    j["calibration_state"] = raw(st->calibration_state);
    j["calibration_state_name"] = calibration_state_name(st->calibration_state);
    j["self_test"] = st->self_test;
  } else if (auto* cal = m.get<Calibration>()) {
    put_model(j, cal->model);
  } else if (auto* ack = m.get<Ack>()) {
    j["command_seq"] = ack->command_seq;
    j["command_type"] = raw(ack->command_type);
    const char* name = message_type_name(ack->command_type);
    j["command_type_name"] = name ? name : "unknown";
    j["result"] = raw(ack->result);
    j["result_name"] = result_name(ack->result);
  } else if (auto* nack = m.get<Nack>()) {
    j["command_seq"] = nack->command_seq;
    j["command_type"] = raw(nack->command_type);
    const char* name = message_type_name(nack->command_type);
    j["command_type_name"] = name ? name : "unknown";
    j["result"] = raw(nack->result);
    j["result_name"] = result_name(nack->result);
  } else if (auto* tsr = m.get<TimeSyncReply>()) {
    j["host_time_us"] = tsr->host_time_us;
    j["device_rx_us"] = tsr->device_rx_us;
    j["device_tx_us"] = tsr->device_tx_us;
  } else if (auto* text = m.get<Text>()) {
    j["severity"] = raw(text->severity);
    j["severity_name"] = severity_name(text->severity);
    j["text"] = std::string(text->text, text->length);
  } else if (auto* rates = m.get<SetRates>()) {
    put_rates(j, rates->rates);
  } else if (auto* est = m.get<SetEstimator>()) {
    j["estimator_id"] = raw(est->estimator_id);
    j["estimator_name"] = estimator_name(est->estimator_id);
  } else if (auto* start = m.get<StartCalibration>()) {
    j["kind"] = raw(start->kind);
    j["duration_s"] = start->duration_s;
  } else if (auto* set = m.get<SetCalibration>()) {
    put_model(j, set->model);
  } else if (auto* save = m.get<SaveParams>()) {
    j["magic"] = save->magic;
  } else if (auto* reboot = m.get<Reboot>()) {
    j["magic"] = reboot->magic;
    j["mode"] = raw(reboot->mode);
  } else if (auto* sync = m.get<TimeSync>()) {
    j["host_time_us"] = sync->host_time_us;
  }
  // GET_INFO has no payload.
}

}  // namespace

Json message_to_json(const Message& m, const std::optional<DeviceInfo>& info, const ReceiverState& rx) {
  Json j;
  const char* name = message_type_name(m.type());
  j["type"] = name ? name : "UNKNOWN";
  j["proto_major"] = m.header.proto_major;
  j["proto_minor"] = m.header.proto_minor;
  j["seq"] = m.header.seq;
  j["flags"] = m.header.flags;
  j["t_dev_us"] = m.header.t_dev_us;
  put_payload(j, m, info);
  j["recv_offset"] = rx.offset;
  j["recv_t_dev_us_unwrapped"] = rx.t_dev_us_unwrapped;
  j["recv_time_anchored"] = rx.time_anchored;
  j["recv_seq_gap"] = rx.seq_gap;
  j["recv_frames_lost_before"] = rx.lost_before;
  return j;
}

Json counters_to_json(const DecoderCounters& c) {
  Json j;
  j["bytes"] = c.bytes;
  j["frames_ok"] = c.frames_ok;
  j["crc_errors"] = c.crc_errors;
  j["cobs_errors"] = c.cobs_errors;
  j["short_frames"] = c.short_frames;
  j["oversize"] = c.oversize;
  j["unknown_type"] = c.unknown_type;
  j["bad_version"] = c.bad_version;
  j["seq_gaps"] = c.seq_gaps;
  j["frames_lost"] = c.frames_lost;
  j["skipped_bytes"] = c.skipped_bytes;
  j["truncated_tail"] = c.truncated_tail;
  return j;
}

}  // namespace compass::decode
