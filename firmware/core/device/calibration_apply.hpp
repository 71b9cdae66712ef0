// The calibration model of the protocol (CALIBRATION / SET_CALIBRATION) applied to raw SI samples,
// the way the device does it: in float on the device and in compass-eval's device pipeline, in
// double where compassd's sample mapper fills RawMag.field_calibrated_ut. One place, so they cannot
// drift apart; host fusion's own model (fitted matrices, bridge/fusion/calibration_model.hpp) is
// held equal to it by tests/device/test_calibration_apply.cpp. Header-only, no heap, C++17.
//   acc_cal  = M_a · diag(acc_scale) · (acc − acc_bias − acc_bias_tempco · dT)
//   gyro_cal = M_g · (gyro − gyro_bias − gyro_bias_tempco · dT)
//   mag_cal  = R(mag_to_imu) · S · (mag − hard_iron)
// dT = IMU temperature − reference_temperature_c, or 0 when the temperature is unknown (NaN).
#pragma once

#include <cmath>

#include "protocol/messages.hpp"

namespace compass::core::device {

// °C off the model's reference; 0 for a NaN/inf reading, so the biases apply as at the reference.
template <typename T>
T calibration_temperature_offset_c(const protocol::CalibrationModel& c, T temperature_c) {
  return std::isfinite(temperature_c) ? temperature_c - c.reference_temperature_c : T(0);
}

// out = m · v for a row-major 3×3 matrix.
template <typename M, typename T>
void calibration_mat_vec(const M m[9], const T v[3], T out[3]) {
  for (int r = 0; r < 3; ++r) out[r] = m[3 * r] * v[0] + m[3 * r + 1] * v[1] + m[3 * r + 2] * v[2];
}

template <typename T>
void apply_acc_calibration(const protocol::CalibrationModel& c, const T acc_m_s2[3], T temperature_c, T out_m_s2[3]) {
  const T dt = calibration_temperature_offset_c(c, temperature_c);
  T s[3];
  for (int i = 0; i < 3; ++i)
    s[i] = c.acc_scale[i] * (acc_m_s2[i] - c.acc_bias_m_s2[i] - c.acc_bias_tempco_m_s2_per_c[i] * dt);
  calibration_mat_vec(c.acc_misalignment, s, out_m_s2);
}

template <typename T>
void apply_gyro_calibration(const protocol::CalibrationModel& c, const T gyro_rad_s[3], T temperature_c,
                            T out_rad_s[3]) {
  const T dt = calibration_temperature_offset_c(c, temperature_c);
  T d[3];
  for (int i = 0; i < 3; ++i) d[i] = gyro_rad_s[i] - c.gyro_bias_rad_s[i] - c.gyro_bias_tempco_rad_s_per_c[i] * dt;
  calibration_mat_vec(c.gyro_matrix, d, out_rad_s);
}

// The rotation matrix of the mag_to_imu quaternion (w, x, y, z). Scaled by 2/|q|², so a quaternion
// a little off unit length (f32 rounding; validation allows 2 %) still gives a pure rotation.
template <typename T>
void calibration_mag_rotation(const protocol::CalibrationModel& c, T r[9]) {
  const T w = c.mag_to_imu_wxyz[0], x = c.mag_to_imu_wxyz[1], y = c.mag_to_imu_wxyz[2], z = c.mag_to_imu_wxyz[3];
  const T n2 = w * w + x * x + y * y + z * z;
  const T k = n2 > T(0) ? T(2) / n2 : T(0);
  r[0] = 1 - k * (y * y + z * z); r[1] = k * (x * y - w * z);     r[2] = k * (x * z + w * y);
  r[3] = k * (x * y + w * z);     r[4] = 1 - k * (x * x + z * z); r[5] = k * (y * z - w * x);
  r[6] = k * (x * z - w * y);     r[7] = k * (y * z + w * x);     r[8] = 1 - k * (x * x + y * y);
}

template <typename T>
void apply_mag_calibration(const protocol::CalibrationModel& c, const T mag_ut[3], T out_ut[3]) {
  T d[3], s[3], r[9];
  for (int i = 0; i < 3; ++i) d[i] = mag_ut[i] - c.hard_iron_ut[i];
  calibration_mat_vec(c.soft_iron, d, s);
  calibration_mag_rotation(c, r);
  calibration_mat_vec(r, s, out_ut);
}

}  // namespace compass::core::device
