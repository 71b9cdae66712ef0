// Named sample messages with edge values, one or more per message type. The golden vectors file
// (firmware/protocol/golden_vectors.txt) is these messages encoded; tests compare both ways.
#pragma once

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "protocol/codec.hpp"
#include "core/estimator.hpp"

namespace compass::protocol::testing {

struct NamedMessage {
  std::string name;
  Message message;
};

// Header-and-payload equality (payload compared by its wire bytes, so NaN == NaN bitwise).
inline bool messages_equal(const Message& a, const Message& b) {
  if (a.header.proto_major != b.header.proto_major || a.header.proto_minor != b.header.proto_minor ||
      a.header.type != b.header.type || a.header.flags != b.header.flags || a.header.seq != b.header.seq ||
      a.header.t_dev_us != b.header.t_dev_us)
    return false;
  std::uint8_t pa[kMaxPayloadSize], pb[kMaxPayloadSize];
  bool oka = false, okb = false;
  const std::size_t na = write_payload(a, pa, sizeof pa, &oka);
  const std::size_t nb = write_payload(b, pb, sizeof pb, &okb);
  return oka && okb && na == nb && std::memcmp(pa, pb, na) == 0;
}

inline CalibrationModel sample_calibration(bool edge) {
  CalibrationModel c;
  c.calibration_id = edge ? 0xFFFFFFFFu : 42u;
  const float hi[3] = {12.5f, -7.25f, 30.0f};
  for (int i = 0; i < 3; ++i) c.hard_iron_ut[i] = hi[i];
  const float s[9] = {1.02f, 0.01f, -0.003f, 0.01f, 0.98f, 0.002f, -0.003f, 0.002f, 1.005f};
  for (int i = 0; i < 9; ++i) c.soft_iron[i] = s[i];
  c.mag_to_imu_wxyz[0] = 0.99996192f;
  c.mag_to_imu_wxyz[3] = 0.00872654f;  // 1° about z
  c.gyro_bias_rad_s[0] = 0.0012f;
  c.gyro_bias_rad_s[1] = -0.0007f;
  c.gyro_bias_rad_s[2] = 0.0001f;
  c.acc_bias_m_s2[0] = 0.05f;
  c.acc_bias_m_s2[1] = -0.02f;
  c.acc_bias_m_s2[2] = 0.1f;
  c.acc_scale[0] = 1.001f;
  c.acc_scale[1] = 0.999f;
  c.acc_scale[2] = 1.002f;
  c.fit_residual_ut = 0.35f;
  c.coverage = 0.87f;
  // The 1.1 fields: a non-trivial misalignment, gyro matrix and tempcos.
  const float ma[9] = {1.0f, -0.0021f, 0.0034f, 0.0015f, 1.0f, -0.0042f, -0.0009f, 0.0027f, 1.0f};
  const float mg[9] = {1.0031f, 0.0012f, -0.0025f, -0.0018f, 0.9987f, 0.0033f, 0.0021f, -0.0014f, 1.0009f};
  for (int i = 0; i < 9; ++i) {
    c.acc_misalignment[i] = ma[i];
    c.gyro_matrix[i] = mg[i];
  }
  const float at[3] = {0.0012f, -0.0008f, 0.0021f}, gt[3] = {-1.5e-5f, 2.5e-5f, 4e-6f};
  for (int i = 0; i < 3; ++i) {
    c.acc_bias_tempco_m_s2_per_c[i] = at[i];
    c.gyro_bias_tempco_rad_s_per_c[i] = gt[i];
  }
  c.reference_temperature_c = 23.5f;
  if (edge) {
    c.gyro_matrix[4] = std::numeric_limits<float>::quiet_NaN();
    c.gyro_bias_tempco_rad_s_per_c[2] = -0.0f;
    c.reference_temperature_c = -std::numeric_limits<float>::infinity();
    c.hard_iron_ut[0] = -0.0f;
    c.hard_iron_ut[1] = std::numeric_limits<float>::denorm_min();
    c.hard_iron_ut[2] = std::numeric_limits<float>::max();
    c.acc_scale[0] = std::numeric_limits<float>::infinity();
    c.acc_scale[1] = -std::numeric_limits<float>::infinity();
    c.fit_residual_ut = std::numeric_limits<float>::quiet_NaN();
    c.coverage = 1.0f;
  }
  return c;
}

// The model as a 1.0 sender sends it: the fields 1.1 appended at their defaults.
inline CalibrationModel minor0_part(CalibrationModel c) {
  const CalibrationModel defaults{};
  for (int i = 0; i < 9; ++i) {
    c.acc_misalignment[i] = defaults.acc_misalignment[i];
    c.gyro_matrix[i] = defaults.gyro_matrix[i];
  }
  for (int i = 0; i < 3; ++i) {
    c.acc_bias_tempco_m_s2_per_c[i] = defaults.acc_bias_tempco_m_s2_per_c[i];
    c.gyro_bias_tempco_rad_s_per_c[i] = defaults.gyro_bias_tempco_rad_s_per_c[i];
  }
  c.reference_temperature_c = defaults.reference_temperature_c;
  return c;
}

inline DeviceInfo sample_device_info() {
  DeviceInfo d;
  d.proto_minor = 0;  // the vector of a 1.0 device (its golden line predates 1.1)
  d.fw_major = 0;
  d.fw_minor = 3;
  d.fw_patch = 513;
  d.fw_build_id = 0x00c0ffeeu;
  const std::uint8_t uid[12] = {0x36, 0xFF, 0x6B, 0x06, 0x00, 0x00, 0x47, 0x57, 0x12, 0x40, 0x00, 0xA1};
  std::memcpy(d.uid, uid, sizeof uid);
  d.boot_counter = 0xFFFFFFFFu;
  d.reset_cause = ResetCause::kIndependentWatchdog;
  d.imu_chip_id = 0x05;
  d.imu_revision = 0x7C;
  d.mag_chip_id = 0xFF;
  d.baro_chip_id = 0x10;
  d.acc_full_scale_m_s2 = 16.0f * 9.80665f;
  d.gyro_full_scale_rad_s = 1024.0f * 3.14159265f / 180.0f;
  d.mag_full_scale_ut = 800.0f;
  d.acc_m_s2_per_count = 9.80665f / 2048.0f;
  d.gyro_rad_s_per_count = 3.14159265f / 180.0f / 32.0f;
  d.imu_temp_c_per_count = 1.0f / 256.0f;
  d.mag_ut_per_count = 1.0f / 30.0f;
  d.mag_temp_c_per_count = 0.01f;
  d.pressure_pa_per_count = 1.0f / 64.0f;
  d.baro_temp_c_per_count = 0.01f;
  d.rates = Rates{22420, 10000, 10000, 1000, 100, 5000};
  d.estimator_id = core::EstimatorId::kAhrs;
  d.uart_baud = 230400;
  d.calibration_id = 42;
  return d;
}

// Minor 0 by default: the vectors of types 1.1 left alone stay the 1.0 frames they always were.
inline Message with_header(Message m, std::uint16_t seq, std::uint32_t t_dev_us, std::uint8_t flags = 0,
                           std::uint8_t minor = 0) {
  m.header.proto_minor = minor;
  m.header.seq = seq;
  m.header.t_dev_us = t_dev_us;
  m.header.flags = flags;
  return m;
}

inline std::vector<NamedMessage> sample_messages() {
  std::vector<NamedMessage> out;
  auto add = [&](const char* name, const Message& m) { out.push_back({name, m}); };

  add("DEVICE_INFO", with_header(make_message(sample_device_info()), 0, 1500, kHeaderFlagSeqRestart));

  RawImu imu;
  imu.acc_counts[0] = -32768;
  imu.acc_counts[1] = 0;
  imu.acc_counts[2] = 32767;
  imu.gyro_counts[0] = -1;
  imu.gyro_counts[1] = 1;
  imu.gyro_counts[2] = 256;
  imu.temp_counts = 25 * 256 + 128;
  imu.saturation = kSatAccX | kSatAccZ;
  add("RAW_IMU", with_header(make_message(imu), 1, 4460));

  RawImu imu0;  // all zero counts: the longest zero runs
  imu0.saturation = 0x3F;
  add("RAW_IMU_ZERO", with_header(make_message(imu0), 0xFFFF, 0xFFFFFFFFu));

  RawMag mag;
  mag.mag_counts[0] = 601;
  mag.mag_counts[1] = -1203;
  mag.mag_counts[2] = -32768;
  mag.temp_counts = -1234;
  mag.status = kMagStatusDataReady | kMagStatusOverflow;
  add("RAW_MAG", with_header(make_message(mag), 2, 10000));

  Environment env;
  env.pressure_counts = 101325 * 64;
  env.temp_counts = -4000;
  env.valid = kEnvPressureValid | kEnvTemperatureValid;
  add("ENVIRONMENT", with_header(make_message(env), 3, 100000));

  Attitude att;
  att.q_counts[0] = 11585;  // 90° about z: w = x = sqrt(1/2)
  att.q_counts[1] = 0;
  att.q_counts[2] = 0;
  att.q_counts[3] = 11585;
  att.estimator_id = core::EstimatorId::kThesis;
  att.flags = core::kFlagMagDisturbance | core::kFlagAccRejected | core::kFlagGyroBiasConverged;
  att.heading_accuracy_counts = 349;  // 2°
  add("ATTITUDE", with_header(make_message(att), 4, 123456789));

  Attitude att_edge;
  att_edge.q_counts[0] = -16384;
  att_edge.q_counts[1] = 16384;
  att_edge.q_counts[2] = -32768;
  att_edge.q_counts[3] = 32767;
  att_edge.estimator_id = static_cast<core::EstimatorId>(0xFE);  // unknown ids pass through
  att_edge.flags = 0xFFFF;
  att_edge.heading_accuracy_counts = kHeadingAccuracyUnknown;
  add("ATTITUDE_EDGE", with_header(make_message(att_edge), 5, 0));

  Status st;
  st.uptime_us = 0x00000001'2345'6789ull;
  st.loop_load_permyriad = 4321;
  st.sensor_health = kHealthImuOk | kHealthMagOk | kHealthBaroOk;
  st.i2c_errors_imu = 0;
  st.i2c_errors_mag = 3;
  st.i2c_errors_baro = 65535;
  st.dropped_samples = 17;
  st.tx_frames_dropped = 0;
  st.rx_frames_rejected = 2;
  st.calibration_state = CalibrationState::kLoaded;
  st.self_test = 0x55;  // all pass
  add("STATUS", with_header(make_message(st), 6, 0x23456789u));

  Status st_max;
  st_max.uptime_us = 0xFFFFFFFFFFFFFFFFull;
  st_max.loop_load_permyriad = 0xFFFF;
  st_max.sensor_health = 0xFF;
  st_max.i2c_errors_imu = st_max.i2c_errors_mag = st_max.i2c_errors_baro = 0xFFFF;
  st_max.dropped_samples = st_max.tx_frames_dropped = 0xFFFFFFFFu;
  st_max.rx_frames_rejected = 0xFFFF;
  st_max.calibration_state = static_cast<CalibrationState>(0xFF);
  st_max.self_test = 0xFF;
  add("STATUS_MAX", with_header(make_message(st_max), 7, 0xFFFFFFFFu));

  add("CALIBRATION", with_header(make_message(Calibration{sample_calibration(false)}), 8, 2000000, 0, 1));
  add("CALIBRATION_EDGE", with_header(make_message(Calibration{sample_calibration(true)}), 9, 2000001, 0, 1));

  add("ACK", with_header(make_message(Ack{0x1234, MessageType::kSetRates, ResultCode::kOk}), 10, 3000000,
                         kHeaderFlagReply));
  add("NACK", with_header(make_message(Nack{0xFFFF, MessageType::kSaveParams, ResultCode::kBadMagic}), 11,
                          3000001, kHeaderFlagReply));

  add("TIME_SYNC_REPLY",
      with_header(make_message(TimeSyncReply{0xFFFFFFFFFFFFFFFFull, 4000000, 4000123}), 12, 4000123,
                  kHeaderFlagReply));

  Text empty;
  empty.severity = TextSeverity::kDebug;
  add("TEXT_EMPTY", with_header(make_message(empty), 13, 5));

  Text hello;
  hello.severity = TextSeverity::kWarning;
  const char* msg = "mag rejected: |B| 71.2 \xc2\xb5T \"quoted\" \\ tab\t";
  hello.length = static_cast<std::uint8_t>(std::strlen(msg));
  std::memcpy(hello.text, msg, hello.length);
  add("TEXT", with_header(make_message(hello), 14, 6));

  Text longest;  // a 254-byte frame: the largest the protocol allows
  longest.severity = TextSeverity::kError;
  longest.length = kMaxTextSize;
  for (std::size_t i = 0; i < kMaxTextSize; ++i) longest.text[i] = static_cast<char>('A' + i % 26);
  add("TEXT_MAX", with_header(make_message(longest), 15, 7));

  add("GET_INFO", with_header(make_message(GetInfo{}), 0, 100, kHeaderFlagSeqRestart));
  add("SET_RATES", with_header(make_message(SetRates{Rates{11210, 5000, 5000, 1000, 100, 5000}}), 1, 200));
  add("SET_ESTIMATOR", with_header(make_message(SetEstimator{core::EstimatorId::kThesis}), 2, 300));
  add("START_CALIBRATION",
      with_header(make_message(StartCalibration{CalibrationKind::kMagnetometer, 60}), 3, 400));
  add("SET_CALIBRATION", with_header(make_message(SetCalibration{sample_calibration(false)}), 4, 500, 0, 1));
  add("SAVE_PARAMS", with_header(make_message(SaveParams{}), 5, 600));
  add("REBOOT", with_header(make_message(Reboot{kRebootMagic, RebootMode::kBootloader}), 6, 700));
  add("TIME_SYNC", with_header(make_message(TimeSync{0x0123456789ABCDEFull}), 7, 0x89ABCDEFu));
  return out;
}

}  // namespace compass::protocol::testing
