// The recording a user makes to calibrate, as both calibrating commands of compass-eval use it:
// 10 s still, then one pass of the `calibration` profile (six faces on a level table, then a tumble
// with short rests), through the firmware core (firmware = true) or the models with the drivers.
// Also the unit's true IMU matrices, to compare a fit with.
#pragma once

#include <cstdint>
#include <string>

#include "sim_pipeline.hpp"

namespace compass::eval {

bool record_user_calibration(std::uint64_t seed, const sim::ErrorSpec& errors, const sim::EnvironmentSettings& env,
                             bool firmware, Recording& out, std::string& error);

struct UnitImuTruth {
  fusion::Mat3d acc_matrix{};   // raw = acc_matrix * body + bias (scale and cross-axis)
  fusion::Vec3d acc_bias_m_s2{};
  fusion::Mat3d gyro_matrix{};  // raw = gyro_matrix * body + bias
};
UnitImuTruth unit_imu_truth(std::uint64_t seed, const sim::ErrorSpec& errors, const sim::EnvironmentSettings& env);

// Largest |element| of (correction * truth - I): how far a fitted correction is from undoing the
// true sensor matrix (0 = exact).
double correction_error(const fusion::Mat3d& correction, const fusion::Mat3d& truth);

}  // namespace compass::eval
