// The calibration model of the protocol (CALIBRATION / SET_CALIBRATION) applied to raw SI samples in
// float, the way the device does it. One place, so the firmware loop and compass-eval's device
// pipeline cannot drift apart; the host's double version is bridge/fusion/calibration_model.hpp and
// tests/device/test_calibration_apply.cpp holds the two equal. Header-only, no heap, C++17.
//   acc_cal  = M_a · diag(acc_scale) · (acc − acc_bias − acc_bias_tempco · dT)
//   gyro_cal = M_g · (gyro − gyro_bias − gyro_bias_tempco · dT)
//   mag_cal  = R(mag_to_imu) · S · (mag − hard_iron)
// dT = IMU temperature − reference_temperature_c, or 0 when the temperature is unknown (NaN).
#pragma once

#include <cmath>

#include "protocol/messages.hpp"

namespace compass::core::device {

// °C off the model's reference; 0 for a NaN/inf reading, so the biases apply as at the reference.
inline float calibration_temperature_offset_c(const protocol::CalibrationModel& c, float temperature_c) {
  return std::isfinite(temperature_c) ? temperature_c - c.reference_temperature_c : 0.f;
}

// out = m · v for a row-major 3×3 matrix.
inline void calibration_mat_vec(const float m[9], const float v[3], float out[3]) {
  for (int r = 0; r < 3; ++r) out[r] = m[3 * r] * v[0] + m[3 * r + 1] * v[1] + m[3 * r + 2] * v[2];
}

inline void apply_acc_calibration(const protocol::CalibrationModel& c, const float acc_m_s2[3], float temperature_c,
                                  float out_m_s2[3]) {
  const float dt = calibration_temperature_offset_c(c, temperature_c);
  float s[3];
  for (int i = 0; i < 3; ++i)
    s[i] = c.acc_scale[i] * (acc_m_s2[i] - c.acc_bias_m_s2[i] - c.acc_bias_tempco_m_s2_per_c[i] * dt);
  calibration_mat_vec(c.acc_misalignment, s, out_m_s2);
}

inline void apply_gyro_calibration(const protocol::CalibrationModel& c, const float gyro_rad_s[3], float temperature_c,
                                   float out_rad_s[3]) {
  const float dt = calibration_temperature_offset_c(c, temperature_c);
  float d[3];
  for (int i = 0; i < 3; ++i) d[i] = gyro_rad_s[i] - c.gyro_bias_rad_s[i] - c.gyro_bias_tempco_rad_s_per_c[i] * dt;
  calibration_mat_vec(c.gyro_matrix, d, out_rad_s);
}

// The rotation matrix of the mag_to_imu quaternion (w, x, y, z). Scaled by 2/|q|², so a quaternion
// a little off unit length (f32 rounding; validation allows 2 %) still gives a pure rotation.
inline void calibration_mag_rotation(const protocol::CalibrationModel& c, float r[9]) {
  const float w = c.mag_to_imu_wxyz[0], x = c.mag_to_imu_wxyz[1], y = c.mag_to_imu_wxyz[2], z = c.mag_to_imu_wxyz[3];
  const float n2 = w * w + x * x + y * y + z * z;
  const float k = n2 > 0.f ? 2.f / n2 : 0.f;
  r[0] = 1 - k * (y * y + z * z); r[1] = k * (x * y - w * z);     r[2] = k * (x * z + w * y);
  r[3] = k * (x * y + w * z);     r[4] = 1 - k * (x * x + z * z); r[5] = k * (y * z - w * x);
  r[6] = k * (x * z - w * y);     r[7] = k * (y * z + w * x);     r[8] = 1 - k * (x * x + y * y);
}

inline void apply_mag_calibration(const protocol::CalibrationModel& c, const float mag_ut[3], float out_ut[3]) {
  float d[3], s[3], r[9];
  for (int i = 0; i < 3; ++i) d[i] = mag_ut[i] - c.hard_iron_ut[i];
  calibration_mat_vec(c.soft_iron, d, s);
  calibration_mag_rotation(c, r);
  calibration_mat_vec(r, s, out_ut);
}

}  // namespace compass::core::device
