// The protocol's calibration model into an IDL sample that carries it under the IDL member names
// (compass::msg::Calibration, the published state, and CommandRequest, SET_CALIBRATION): one copy
// of the member list for both. Float to double widening only; the reverse direction validates
// first (command_mapping.cpp).
#pragma once

#include "protocol/messages.hpp"

namespace compass::bridge {

template <class IdlCalibration>
void copy_calibration_model(const protocol::CalibrationModel& m, IdlCalibration& s) {
  s.calibration_id = m.calibration_id;
  for (int i = 0; i < 3; ++i) {
    s.hard_iron_ut[i] = m.hard_iron_ut[i];
    s.gyro_bias_rad_s[i] = m.gyro_bias_rad_s[i];
    s.accel_bias_m_s2[i] = m.acc_bias_m_s2[i];
    s.accel_scale[i] = m.acc_scale[i];
    s.accel_bias_tempco_m_s2_per_c[i] = m.acc_bias_tempco_m_s2_per_c[i];
    s.gyro_bias_tempco_rad_s_per_c[i] = m.gyro_bias_tempco_rad_s_per_c[i];
  }
  for (int i = 0; i < 9; ++i) {
    s.soft_iron[i] = m.soft_iron[i];
    s.accel_misalignment[i] = m.acc_misalignment[i];
    s.gyro_matrix[i] = m.gyro_matrix[i];
  }
  s.reference_temperature_c = m.reference_temperature_c;
  for (int i = 0; i < 4; ++i) s.mag_to_imu_wxyz[i] = m.mag_to_imu_wxyz[i];
  s.fit_residual_ut = m.fit_residual_ut;
  s.coverage = m.coverage;
}

}  // namespace compass::bridge
