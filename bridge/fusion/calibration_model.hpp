// The sensor calibration the host and the device apply to raw SI samples, and how it is applied.
// Mirrors the protocol's CalibrationModel (calibration_wire.hpp converts); here it is plain doubles
// so host code needs no wire types.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace compass::fusion {

using Vec3d = std::array<double, 3>;
using Mat3d = std::array<std::array<double, 3>, 3>;  // row-major: m[row][col]

constexpr Mat3d kIdentity3{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};

// Applied as (dT = sensor temperature - reference_temperature_c; dT = 0 when it is unknown)
//   mag_cal_ut   = mag_to_imu * mag_soft_iron * (mag_raw_ut - mag_hard_iron_ut)
//   acc_cal_m_s2 = acc_misalignment * diag(acc_scale) * (acc_raw_m_s2 - acc_bias_m_s2 - acc_bias_tempco * dT)
//   gyro_cal     = gyro_matrix * (gyro_raw_rad_s - gyro_bias_rad_s - gyro_bias_tempco * dT)
// acc_misalignment carries the accelerometer's cross-axis terms and its rotation to the body (case)
// frame; gyro_matrix the gyroscope's scale, cross-axis and rotation to the body frame. A reader that
// knows only the protocol's minor version 0 fields gets the diagonal part of the model.
struct CalibrationModel {
  std::uint32_t id{0};                 // 0 = identity (never calibrated); otherwise unique per fit
  Vec3d mag_hard_iron_ut{0, 0, 0};     // µT, offset in the raw magnetometer frame
  Mat3d mag_soft_iron{kIdentity3};     // unitless; symmetric from the ellipsoid fit, diagonal from min/max
  Mat3d mag_to_imu{kIdentity3};        // rotation, magnetometer frame -> accelerometer (body) frame
  Vec3d gyro_bias_rad_s{0, 0, 0};      // rad/s
  Vec3d acc_bias_m_s2{0, 0, 0};        // m/s²
  Vec3d acc_scale{1, 1, 1};            // unitless, per axis
  Mat3d acc_misalignment{kIdentity3};  // unitless, near identity: cross-axis + rotation to the body frame
  Mat3d gyro_matrix{kIdentity3};       // unitless, near identity: scale, cross-axis, rotation to body
  Vec3d acc_bias_tempco_m_s2_per_c{0, 0, 0};     // m/s²/°C, bias change with temperature
  Vec3d gyro_bias_tempco_rad_s_per_c{0, 0, 0};   // rad/s/°C
  double reference_temperature_c{25};  // °C, the temperature the biases above hold at
  double field_strength_ut{0};         // µT, |calibrated field| the fit produced (0 = unknown)
  double fit_residual_ut{0};           // µT RMS of the fit (0 = unknown)
  double coverage{0};                  // 0..1 sphere coverage of the fit's samples (0 = unknown)
};

// Apply one part of the calibration. temperature_c is the IMU's own temperature sensor; NaN (no
// reading) applies the biases as at the reference temperature.
Vec3d apply_mag(const CalibrationModel& c, const Vec3d& mag_raw_ut);
Vec3d apply_acc(const CalibrationModel& c, const Vec3d& acc_raw_m_s2, double temperature_c = NAN);
Vec3d apply_gyro(const CalibrationModel& c, const Vec3d& gyro_raw_rad_s, double temperature_c = NAN);

// Basic sanity of a model that arrives from outside (file, DDS, device): finite values, a soft-iron
// matrix that is invertible and not absurd, scales near 1. Returns the reasons it is not sane.
std::vector<std::string> sanity_problems(const CalibrationModel& c);

}  // namespace compass::fusion
