// Member-by-member access to the own IDL samples, in IDL order with the IDL member names, for
// printing (compass-echo's JSON and text), recording and tests. v(name, value) is called with the
// member itself: char[N] is a string, unsigned char[N] / double[N] are arrays, enums are the C
// enum types (enum_name() gives their IDL names). tests/bridge checks these lists against
// idl/compass.idl, so a member added there and not here fails a test.
#pragma once

#include "compass.h"

namespace compass::bridge::fields {

template <class V>
void for_each_field(const compass_msg_Attitude& s, V&& v) {
  v("device_id", s.device_id);
  v("source", s.source);
  v("device_time_us", s.device_time_us);
  v("host_receive_time_ns", s.host_receive_time_ns);
  v("sample_time_ns", s.sample_time_ns);
  v("frame_seq", s.frame_seq);
  v("q_body_to_enu", s.q_body_to_enu);
  v("roll_deg", s.roll_deg);
  v("pitch_deg", s.pitch_deg);
  v("heading_magnetic_deg", s.heading_magnetic_deg);
  v("heading_true_deg", s.heading_true_deg);
  v("declination_deg", s.declination_deg);
  v("heading_accuracy_deg", s.heading_accuracy_deg);
  v("flags", s.flags);
  v("estimator_id", s.estimator_id);
}

template <class V>
void for_each_field(const compass_msg_RawImu& s, V&& v) {
  v("device_id", s.device_id);
  v("device_time_us", s.device_time_us);
  v("host_receive_time_ns", s.host_receive_time_ns);
  v("sample_time_ns", s.sample_time_ns);
  v("frame_seq", s.frame_seq);
  v("accel_m_s2", s.accel_m_s2);
  v("gyro_rad_s", s.gyro_rad_s);
  v("temperature_c", s.temperature_c);
  v("saturation_flags", s.saturation_flags);
}

template <class V>
void for_each_field(const compass_msg_RawMag& s, V&& v) {
  v("device_id", s.device_id);
  v("device_time_us", s.device_time_us);
  v("host_receive_time_ns", s.host_receive_time_ns);
  v("sample_time_ns", s.sample_time_ns);
  v("frame_seq", s.frame_seq);
  v("field_measured_ut", s.field_measured_ut);
  v("field_calibrated_ut", s.field_calibrated_ut);
  v("calibrated", s.calibrated);
  v("status", s.status);
}

template <class V>
void for_each_field(const compass_msg_Environment& s, V&& v) {
  v("device_id", s.device_id);
  v("device_time_us", s.device_time_us);
  v("host_receive_time_ns", s.host_receive_time_ns);
  v("sample_time_ns", s.sample_time_ns);
  v("frame_seq", s.frame_seq);
  v("pressure_pa", s.pressure_pa);
  v("temperature_c", s.temperature_c);
  v("altitude_m", s.altitude_m);
}

template <class V>
void for_each_field(const compass_msg_DeviceInfo& s, V&& v) {
  v("device_id", s.device_id);
  v("device_time_us", s.device_time_us);
  v("host_receive_time_ns", s.host_receive_time_ns);
  v("sample_time_ns", s.sample_time_ns);
  v("device_name", s.device_name);
  v("hostname", s.hostname);
  v("publisher", s.publisher);
  v("port", s.port);
  v("ros2_namespace", s.ros2_namespace);
  v("unique_id", s.unique_id);
  v("unique_id_hex", s.unique_id_hex);
  v("protocol_major", s.protocol_major);
  v("protocol_minor", s.protocol_minor);
  v("firmware_version", s.firmware_version);
  v("firmware_build_id", s.firmware_build_id);
  v("boot_count", s.boot_count);
  v("reset_cause", s.reset_cause);
  v("imu_chip_id", s.imu_chip_id);
  v("imu_revision", s.imu_revision);
  v("mag_chip_id", s.mag_chip_id);
  v("baro_chip_id", s.baro_chip_id);
  v("accel_range_m_s2", s.accel_range_m_s2);
  v("gyro_range_rad_s", s.gyro_range_rad_s);
  v("mag_range_ut", s.mag_range_ut);
  v("accel_scale_m_s2", s.accel_scale_m_s2);
  v("gyro_scale_rad_s", s.gyro_scale_rad_s);
  v("mag_scale_ut", s.mag_scale_ut);
  v("imu_temperature_scale_c", s.imu_temperature_scale_c);
  v("pressure_scale_pa", s.pressure_scale_pa);
  v("baro_temperature_scale_c", s.baro_temperature_scale_c);
  v("imu_rate_hz", s.imu_rate_hz);
  v("mag_rate_hz", s.mag_rate_hz);
  v("attitude_rate_hz", s.attitude_rate_hz);
  v("environment_rate_hz", s.environment_rate_hz);
  v("status_rate_hz", s.status_rate_hz);
  v("info_period_s", s.info_period_s);
  v("estimator_id", s.estimator_id);
  v("uart_baud", s.uart_baud);
  v("calibration_id", s.calibration_id);
}

template <class V>
void for_each_field(const compass_msg_DeviceStatus& s, V&& v) {
  v("device_id", s.device_id);
  v("device_time_us", s.device_time_us);
  v("host_receive_time_ns", s.host_receive_time_ns);
  v("sample_time_ns", s.sample_time_ns);
  v("link_state", s.link_state);
  v("port", s.port);
  v("firmware_version", s.firmware_version);
  v("last_error", s.last_error);
  v("duplicate_device_id", s.duplicate_device_id);
  v("bytes_received", s.bytes_received);
  v("frames_ok", s.frames_ok);
  v("crc_errors", s.crc_errors);
  v("cobs_errors", s.cobs_errors);
  v("resyncs", s.resyncs);
  v("sequence_gaps", s.sequence_gaps);
  v("frames_lost", s.frames_lost);
  v("unknown_types", s.unknown_types);
  v("bad_versions", s.bad_versions);
  v("short_frames", s.short_frames);
  v("reconnects", s.reconnects);
  v("link_load", s.link_load);
  v("clock_offset_ns", s.clock_offset_ns);
  v("clock_drift_ppm", s.clock_drift_ppm);
  v("divergence_deg", s.divergence_deg);
  v("divergence_warning", s.divergence_warning);
  v("device_uptime_us", s.device_uptime_us);
  v("device_loop_load", s.device_loop_load);
  v("sensor_health", s.sensor_health);
  v("self_test", s.self_test);
  v("i2c_errors", s.i2c_errors);
  v("dropped_samples", s.dropped_samples);
  v("device_tx_frames_dropped", s.device_tx_frames_dropped);
  v("device_rx_frames_rejected", s.device_rx_frames_rejected);
  v("calibration_state", s.calibration_state);
  v("commands_accepted", s.commands_accepted);
  v("foreign_writers", s.foreign_writers);
  v("in_run_calibration", s.in_run_calibration);
}

// The calibration model's members, which Calibration and CommandRequest both carry in this order.
template <class S, class V>
void calibration_model_fields(const S& s, V& v) {
  v("hard_iron_ut", s.hard_iron_ut);
  v("soft_iron", s.soft_iron);
  v("mag_to_imu_wxyz", s.mag_to_imu_wxyz);
  v("gyro_bias_rad_s", s.gyro_bias_rad_s);
  v("accel_bias_m_s2", s.accel_bias_m_s2);
  v("accel_scale", s.accel_scale);
  v("fit_residual_ut", s.fit_residual_ut);
  v("coverage", s.coverage);
  v("accel_misalignment", s.accel_misalignment);
  v("gyro_matrix", s.gyro_matrix);
  v("accel_bias_tempco_m_s2_per_c", s.accel_bias_tempco_m_s2_per_c);
  v("gyro_bias_tempco_rad_s_per_c", s.gyro_bias_tempco_rad_s_per_c);
  v("reference_temperature_c", s.reference_temperature_c);
}

template <class V>
void for_each_field(const compass_msg_Calibration& s, V&& v) {
  v("device_id", s.device_id);
  v("device_time_us", s.device_time_us);
  v("host_receive_time_ns", s.host_receive_time_ns);
  v("sample_time_ns", s.sample_time_ns);
  v("calibration_id", s.calibration_id);
  v("state", s.state);
  calibration_model_fields(s, v);
}

template <class V>
void for_each_field(const compass_msg_CommandRequest& s, V&& v) {
  v("device_id", s.device_id);
  v("client_id", s.client_id);
  v("request_id", s.request_id);
  v("kind", s.kind);
  v("imu_rate_hz", s.imu_rate_hz);
  v("mag_rate_hz", s.mag_rate_hz);
  v("attitude_rate_hz", s.attitude_rate_hz);
  v("environment_rate_hz", s.environment_rate_hz);
  v("status_rate_hz", s.status_rate_hz);
  v("estimator_id", s.estimator_id);
  v("calibration_kind", s.calibration_kind);
  v("calibration_duration_s", s.calibration_duration_s);
  v("calibration_id", s.calibration_id);
  calibration_model_fields(s, v);
}

template <class V>
void for_each_field(const compass_msg_CommandReply& s, V&& v) {
  v("device_id", s.device_id);
  v("client_id", s.client_id);
  v("request_id", s.request_id);
  v("kind", s.kind);
  v("result", s.result);
  v("device_code", s.device_code);
  v("message", s.message);
}

}  // namespace compass::bridge::fields
