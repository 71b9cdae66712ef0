// The gyroscope's full matrix G (scale, cross-axis, rotation to the body frame; gyro_cal =
// G (raw - bias)) from a recording with rests between rotations: the attitude at each rest comes
// from the calibrated accelerometer and magnetometer, and G must make the gyroscope, integrated over
// each move, reproduce the rotation between the two rests. Gauss-Newton on those rotation residuals.
// Errors of the rest attitudes that are common to both ends (declination, a heading offset) cancel
// in the rotation between them.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "bridge/fusion/calibration_model.hpp"
#include "bridge/fusion/imu_calibration.hpp"

namespace compass::fusion {

struct GyroFitSettings {
  double min_move_deg{10};              // moves turning less carry no scale information: skipped
  double max_move_s{20};                // longer moves (rest to rest) are skipped: bias drift
  double max_rest_rate_dev_rad_s{0.02}; // a rest whose mean rate is this far off the bias is a slow
                                        // turn, not a rest: no anchor
  std::size_t min_moves{6};
  double min_axis_rotation_deg{90};     // total |rotation| about each body axis over the moves used
  double min_information_ratio{1e-4};   // smallest/largest eigenvalue of JᵀJ (the terms separate)
  double max_residual_deg{0.5};         // RMS rotation misfit per move allowed
  double outlier_deg{1.0};              // moves misfitting by more than this (and 4x the RMS) are dropped once
  int max_iterations{12};
};

struct GyroMatrixFit {
  bool solved{false};
  Mat3d matrix{kIdentity3};             // G
  double residual_deg{0};               // RMS |rotation misfit| per move with G
  double max_residual_deg{0};
  double residual_before_deg{0};        // the same with the initial matrix
  std::size_t moves{0};                 // moves used
  std::size_t moves_skipped{0};         // too small, too long, no anchor, or dropped as outliers
  Vec3d axis_rotation_deg{0, 0, 0};     // total |rotation| about body x, y, z over the moves used
  double information_ratio{0};
  int iterations{0};
  std::vector<std::string> reasons;
};

// rest_body_to_world[k]: the attitude at rests[k] (maps a body vector to ENU); rest_valid[k] false
// where no attitude could be formed. Each move runs from the middle of one rest to the middle of the
// next; its bias is the mean rate of those two rests. bias_rad_s (from all rests) decides
// which rests are real. imu must be in time order.
GyroMatrixFit fit_gyro_matrix(const std::vector<ImuSample>& imu, const std::vector<RestPeriod>& rests,
                              const std::vector<Mat3d>& rest_body_to_world, const std::vector<bool>& rest_valid,
                              const Vec3d& bias_rad_s, const Mat3d& initial = kIdentity3,
                              const GyroFitSettings& s = {});

// Attitude from gravity (up, the primary) and the field (secondary): TRIAD. Rows of the result are
// east, north, up in body coordinates, so it maps body vectors to ENU.
Mat3d triad_body_to_world(const Vec3d& acc_m_s2, const Vec3d& mag_ut);

}  // namespace compass::fusion
