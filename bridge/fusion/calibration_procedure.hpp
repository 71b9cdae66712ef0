// One calibration run over a recording, in this order (each step uses the ones before it):
//   1. gyroscope bias from the rests;
//   2. the accelerometer: six-face full matrix when the rests show all six faces (or bias and scale
//      from the six faces, or from an ellipsoid through the tumble's rests);
//   3. the magnetometer fit (ellipsoid or the thesis's min/max) and its alignment to the calibrated
//      accelerometer;
//   4. the gyroscope matrix from the moves between rests, the rest attitudes from 2 and 3;
// and a CalibrationModel with a pass/fail and its reasons.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bridge/fusion/alignment.hpp"
#include "bridge/fusion/calibration_model.hpp"
#include "bridge/fusion/gyro_matrix_fit.hpp"
#include "bridge/fusion/imu_calibration.hpp"
#include "bridge/fusion/mag_fit.hpp"

namespace compass::fusion {

struct MagSample {
  std::uint64_t time_us{0};
  Vec3d mag_ut{0, 0, 0};
};

enum class MagMethod : std::uint8_t { kEllipsoid, kMinMax };

struct CalibrationSettings {
  MagMethod method{MagMethod::kEllipsoid};
  MagFitSettings mag{};
  RestSettings rest{};
  bool align{true};               // fit the magnetometer->accelerometer rotation (ellipsoid only)
  bool gyro_bias{true};           // from the rest periods, if there are any
  bool six_face{false};           // require the six-face accelerometer fit: fail without all six faces
  bool six_face_when_available{true};  // use the six-face full-matrix fit when the rests show all six
                                       // faces; otherwise fall back to acc_from_tumble
  bool acc_full_matrix{true};     // six-face: bias + full matrix (scale, cross-axis, rotation to the
                                  // body); false: bias and per-axis scale only (six_face on only)
  SixFaceFullSettings six_face_fit{};  // its gravity_m_s2 is taken from rest.gravity_m_s2
  bool acc_from_tumble{true};     // else: accelerometer bias and scale from an ellipsoid through the
                                  // means of the tumble's rests (when no six-face fit is used)
  bool gyro_matrix{true};         // fit the gyroscope matrix from the moves between rests when the
                                  // moves excite all three axes (needs the magnetometer fit)
  GyroFitSettings gyro_fit{};
  double acc_min_coverage{0.2};   // sphere coverage (100 cells) of the rests' gravity directions
  double pair_max_gap_s{0.01};    // s, a field sample pairs with an IMU sample this close in time
  double quasi_static_gyro_rad_s{0.5};  // rad/s, |gyro| limit for a pair used by the alignment
  double quasi_static_acc_tolerance{0.01};  // relative | |acc| - g | limit for such a pair
  std::uint32_t id{0};            // calibration id to give the model; 0 = derived from its content
};

struct CalibrationReport {
  CalibrationModel model{};
  MagFit mag{};
  AlignmentResult alignment{};
  GyroBiasResult gyro{};
  SixFaceResult acc{};             // six-face bias/scale result (six_face on, acc_full_matrix off)
  SixFaceFullResult acc_full{};    // six-face full-matrix result (tried when six_face or when_available)
  bool six_face_used{false};       // the model's accelerometer part comes from the six faces
  GyroMatrixFit gyro_fit{};        // the gyroscope matrix fit (gyro_matrix on)
  bool gyro_matrix_used{false};    // the model's gyro_matrix comes from this run
  MagFit acc_tumble{};             // ellipsoid through the tumble's gravity samples (acc_from_tumble on)
  std::size_t alignment_pairs{0};
  double heading_change_rms_deg{0};     // RMS heading change vs the previous model over the recording
  double heading_error_after_deg{0};    // expected heading error from the fit residual
  bool pass{false};
  std::vector<std::string> reasons;     // why it failed
  std::vector<std::string> warnings;    // worth knowing, not failing
};

CalibrationReport run_calibration(const std::vector<ImuSample>& imu, const std::vector<MagSample>& mag,
                                  const CalibrationSettings& settings = {},
                                  const CalibrationModel& previous = {});

// Tilt-compensated heading (clockwise from magnetic north of body +y), degrees 0..360.
double tilt_compensated_heading_deg(const Vec3d& acc_m_s2, const Vec3d& mag_ut);

// A non-zero id derived from the model's values (FNV-1a).
std::uint32_t content_id(const CalibrationModel& model);

}  // namespace compass::fusion
