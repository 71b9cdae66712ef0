// IMU calibration: rest periods found in a stream, the gyroscope bias from them, and the
// accelerometer from a six-face procedure (each body axis up and down on a level surface, at rest):
// bias and scale only, or the full model (bias + a general 3x3 matrix: scale, cross-axis and the
// rotation of the sensor's frame against the body, which rest data of unknown orientation cannot see).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "bridge/fusion/calibration_model.hpp"

namespace compass::fusion {

struct ImuSample {
  std::uint64_t time_us{0};
  Vec3d acc_m_s2{0, 0, 0};
  Vec3d gyro_rad_s{0, 0, 0};
};

struct RestSettings {
  double window_s{0.5};            // s, the length a rest must last
  double max_gyro_std_rad_s{0.01}; // rad/s, per-axis standard deviation within the window
  double max_acc_std_m_s2{0.08};   // m/s², per-axis standard deviation within the window
  double max_gyro_mean_rad_s{0.1}; // rad/s, |mean rate|: above any real zero-rate offset, below a
                                   // steady turn about the vertical (which leaves acc unchanged)
  double gravity_tolerance{0.1};   // relative |acc| deviation from g allowed
  double gravity_m_s2{9.80665};    // m/s², local gravity (see normal_gravity)
};

struct RestPeriod {
  std::size_t begin{0}, end{0};    // sample indices [begin, end)
  double duration_s{0};
  Vec3d mean_acc_m_s2{0, 0, 0};
  Vec3d mean_gyro_rad_s{0, 0, 0};
};

// Maximal runs of back-to-back rest windows.
std::vector<RestPeriod> find_rest_periods(const std::vector<ImuSample>& samples, const RestSettings& s = {});

struct GyroBiasResult {
  bool solved{false};
  Vec3d bias_rad_s{0, 0, 0};       // duration-weighted mean of the rest periods' gyro means
  double rest_s{0};                // total rest time used
  std::size_t periods{0};
  double spread_rad_s{0};          // largest per-axis deviation of one period from the mean (drift, T)
  std::vector<std::string> reasons;
};
GyroBiasResult fit_gyro_bias(const std::vector<RestPeriod>& rests, double min_rest_s = 1.0);

struct SixFaceResult {
  bool solved{false};
  Vec3d bias_m_s2{0, 0, 0};
  Vec3d scale{1, 1, 1};
  double residual_m_s2{0};           // RMS of |calibrated| - g over the faces
  std::vector<std::string> missing;  // faces never seen at rest, e.g. "-y"
  std::vector<std::string> reasons;
};
// rest_means: one mean acceleration per face rest, any order; faces recognised by the axis
// carrying more than 80 % of g, so every mean is taken for a face: pass face rests only (a tumble
// rest would be averaged into a face). fit_six_face_full picks the faces itself.
SixFaceResult fit_six_face(const std::vector<Vec3d>& rest_means_m_s2, double gravity_m_s2 = 9.80665);

struct SixFaceFullSettings {
  double gravity_m_s2{9.80665};  // m/s², local gravity
  double face_tolerance_deg{6};  // a rest is a face if its raw direction is this close to ±e_i
                                 // (raw: bias 20 mg and cross-axis terms tilt it by ~1-2°)
  double face_spread_deg{1.0};   // rests of one face further than this from the face's longest
                                 // rest are dropped (a tumble rest that happened to lie near a face)
  double max_scale_error{0.2};   // |scale - 1| allowed
  double max_cross_axis{0.1};    // |off-diagonal| of the misalignment allowed
};

struct SixFaceFullResult {
  bool solved{false};
  Vec3d bias_m_s2{0, 0, 0};
  Vec3d scale{1, 1, 1};               // acc_misalignment * diag(scale) = A = C⁻¹
  Mat3d misalignment{kIdentity3};     // unit diagonal
  Mat3d sensor_matrix{kIdentity3};    // C: raw = C * body + bias (the inverse of the correction)
  double residual_m_s2{0};            // RMS |A (m - b) - g u| over the face rests (0 with one rest a face)
  double check_residual_m_s2{0};      // RMS | |A (m - b)| - g | over the other rests (independent check)
  std::size_t check_rests{0};         // how many other rests that check used
  std::size_t face_rests[6]{};        // rests used per face, order +x -x +y -y +z -z
  std::size_t dropped_rests{0};       // near a face but off its longest rest by > face_spread_deg
  std::vector<std::string> missing;   // faces never seen at rest, e.g. "-y"
  std::vector<std::string> reasons;
};
// Least squares over the face rests of m_k = C (g u_k) + b, u_k = ±e_i the known body direction of
// gravity; weights are the rests' durations. rests: every rest of the recording, any order.
SixFaceFullResult fit_six_face_full(const std::vector<RestPeriod>& rests, const SixFaceFullSettings& s = {});

// Normal gravity on the WGS-84 ellipsoid (Somigliana) with the free-air height correction, m/s².
double normal_gravity(double latitude_deg, double height_m);

}  // namespace compass::fusion
