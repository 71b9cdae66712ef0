#include "bridge/fusion/calibration_wire.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace compass::fusion {

protocol::CalibrationModel to_protocol(const CalibrationModel& c) {
  protocol::CalibrationModel w{};
  w.calibration_id = c.id;
  for (int i = 0; i < 3; ++i) {
    w.hard_iron_ut[i] = float(c.mag_hard_iron_ut[i]);
    w.gyro_bias_rad_s[i] = float(c.gyro_bias_rad_s[i]);
    w.acc_bias_m_s2[i] = float(c.acc_bias_m_s2[i]);
    w.acc_scale[i] = float(c.acc_scale[i]);
    w.acc_bias_tempco_m_s2_per_c[i] = float(c.acc_bias_tempco_m_s2_per_c[i]);
    w.gyro_bias_tempco_rad_s_per_c[i] = float(c.gyro_bias_tempco_rad_s_per_c[i]);
    for (int k = 0; k < 3; ++k) {
      w.soft_iron[i * 3 + k] = float(c.mag_soft_iron[i][k]);
      w.acc_misalignment[i * 3 + k] = float(c.acc_misalignment[i][k]);
      w.gyro_matrix[i * 3 + k] = float(c.gyro_matrix[i][k]);
    }
  }
  w.reference_temperature_c = float(c.reference_temperature_c);
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) r(i, k) = c.mag_to_imu[i][k];
  Eigen::Quaterniond q(r);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1;
  w.mag_to_imu_wxyz[0] = float(q.w());
  w.mag_to_imu_wxyz[1] = float(q.x());
  w.mag_to_imu_wxyz[2] = float(q.y());
  w.mag_to_imu_wxyz[3] = float(q.z());
  w.fit_residual_ut = c.id == 0 ? std::nanf("") : float(c.fit_residual_ut);
  w.coverage = float(c.coverage);
  return w;
}

CalibrationModel from_protocol(const protocol::CalibrationModel& w) {
  CalibrationModel c{};
  c.id = w.calibration_id;
  for (int i = 0; i < 3; ++i) {
    c.mag_hard_iron_ut[i] = w.hard_iron_ut[i];
    c.gyro_bias_rad_s[i] = w.gyro_bias_rad_s[i];
    c.acc_bias_m_s2[i] = w.acc_bias_m_s2[i];
    c.acc_scale[i] = w.acc_scale[i];
    c.acc_bias_tempco_m_s2_per_c[i] = w.acc_bias_tempco_m_s2_per_c[i];
    c.gyro_bias_tempco_rad_s_per_c[i] = w.gyro_bias_tempco_rad_s_per_c[i];
    for (int k = 0; k < 3; ++k) {
      c.mag_soft_iron[i][k] = w.soft_iron[i * 3 + k];
      c.acc_misalignment[i][k] = w.acc_misalignment[i * 3 + k];
      c.gyro_matrix[i][k] = w.gyro_matrix[i * 3 + k];
    }
  }
  c.reference_temperature_c = w.reference_temperature_c;
  const Eigen::Quaterniond q(w.mag_to_imu_wxyz[0], w.mag_to_imu_wxyz[1], w.mag_to_imu_wxyz[2],
                             w.mag_to_imu_wxyz[3]);
  const double n = q.norm();
  if (std::isfinite(n) && n > 0.5 && n < 1.5) {
    const Eigen::Matrix3d r = q.normalized().toRotationMatrix();
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) c.mag_to_imu[i][k] = r(i, k);
  } else {
    // Not a unit quaternion: make the model fail sanity_problems() rather than guess.
    for (auto& row : c.mag_to_imu) row = {NAN, NAN, NAN};
  }
  c.fit_residual_ut = std::isfinite(w.fit_residual_ut) ? w.fit_residual_ut : 0.0;
  c.coverage = w.coverage;
  return c;
}

}  // namespace compass::fusion
