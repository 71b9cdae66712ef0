// The six-face fit of the full accelerometer model (bias + general matrix) on rests with known answers.
#include <gtest/gtest.h>

#include "bridge/fusion/imu_calibration.hpp"
#include "synthetic.hpp"

using namespace compass::fusion;
using namespace synth;

namespace {

constexpr double kG = 9.80665;

// A non-symmetric sensor matrix: scale, cross-axis and a 0.5° rotation against the body.
Eigen::Matrix3d sensor_matrix() {
  Eigen::Matrix3d c;
  c << 1.006, 0.004, -0.007, -0.003, 0.992, 0.005, 0.006, -0.002, 1.011;
  return c * Eigen::AngleAxisd(0.009, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
}
const Eigen::Vector3d kBias(0.18, -0.12, 0.21);

RestPeriod rest(const Eigen::Vector3d& body_up, double seconds, const Eigen::Matrix3d& c, const Eigen::Vector3d& b,
                const Eigen::Vector3d& noise = Eigen::Vector3d::Zero()) {
  RestPeriod r{};
  r.duration_s = seconds;
  r.mean_acc_m_s2 = a3(c * (kG * body_up.normalized()) + b + noise);
  return r;
}

std::vector<RestPeriod> faces(const Eigen::Matrix3d& c, const Eigen::Vector3d& b, int repeat, double noise, unsigned seed,
                              int skip = -1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, noise);
  std::vector<RestPeriod> out;
  const Eigen::Vector3d up[6] = {Eigen::Vector3d::UnitX(),  -Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                 -Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ(),  -Eigen::Vector3d::UnitZ()};
  for (int f = 0; f < 6; ++f) {
    if (f == skip) continue;
    for (int k = 0; k < repeat; ++k) out.push_back(rest(up[f], 4.0 - k, c, b, Eigen::Vector3d(n(rng), n(rng), n(rng))));
  }
  // Tumble rests, far from every face: the independent |g| check.
  for (int k = 0; k < 8; ++k) out.push_back(rest(Eigen::Vector3d(1 + k % 3, -2 + k, 1.5 - 0.3 * k), 1.2, c, b));
  return out;
}

double correction_error(const SixFaceFullResult& r, const Eigen::Matrix3d& c) {
  Eigen::Matrix3d a = from_mat(r.misalignment);
  for (int j = 0; j < 3; ++j) a.col(j) *= r.scale[j];
  return (a * c - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
}

}  // namespace

TEST(SixFaceFull, RecoversTheWholeMatrixExactlyWithoutNoise) {
  const Eigen::Matrix3d c = sensor_matrix();
  auto rests = faces(c, kBias, 1, 0, 1);
  // A tumble rest 3° off the +x face: near enough to look like one, too far to be the face hold.
  rests.push_back(rest(Eigen::Vector3d(1, std::tan(3 * M_PI / 180), 0), 1.0, c, kBias));
  const SixFaceFullResult r = fit_six_face_full(rests);
  ASSERT_TRUE(r.solved) << (r.reasons.empty() ? "" : r.reasons[0]);
  EXPECT_LT(correction_error(r, c), 1e-9);
  EXPECT_LT((e3(r.bias_m_s2) - kBias).norm(), 1e-9);
  EXPECT_LT((from_mat(r.sensor_matrix) - c).norm(), 1e-9);
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(r.misalignment[i][i], 1.0);
  EXPECT_EQ(r.dropped_rests, 1u);
  for (std::size_t n : r.face_rests) EXPECT_EQ(n, 1u);
  EXPECT_EQ(r.check_rests, 8u);
  EXPECT_LT(r.check_residual_m_s2, 1e-9);
  // Not a symmetric matrix: the rest-only (|g|) methods could not have found it.
  EXPECT_GT((c - c.transpose()).cwiseAbs().maxCoeff(), 5e-3);
}

TEST(SixFaceFull, BoundedErrorWithNoise) {
  const Eigen::Matrix3d c = sensor_matrix();
  // 3 rests per face, 5 mm/s² of noise on each mean (a few seconds of 150 µg/√Hz plus vibration).
  const SixFaceFullResult r = fit_six_face_full(faces(c, kBias, 3, 0.005, 2));
  ASSERT_TRUE(r.solved);
  EXPECT_LT(correction_error(r, c), 1.5e-3);
  EXPECT_LT((e3(r.bias_m_s2) - kBias).norm(), 0.01);
  EXPECT_GT(r.residual_m_s2, 1e-4);  // repeated faces: a real misfit figure
  EXPECT_LT(r.residual_m_s2, 0.02);
  // Far better than ignoring the cross-axis terms.
  EXPECT_LT(correction_error(r, c), 0.2 * (c - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff());
}

TEST(SixFaceFull, NamesTheMissingFace) {
  const SixFaceFullResult r = fit_six_face_full(faces(sensor_matrix(), kBias, 1, 0, 3, /*skip -y*/ 3));
  EXPECT_FALSE(r.solved);
  ASSERT_EQ(r.missing.size(), 1u);
  EXPECT_EQ(r.missing[0], "-y");
  ASSERT_FALSE(r.reasons.empty());
  EXPECT_NE(r.reasons[0].find("-y"), std::string::npos);
}

TEST(SixFaceFull, RejectsAnImplausibleScale) {
  Eigen::Matrix3d c = sensor_matrix();
  c(1, 1) = 1.6;  // y reads 60 % high: not a sensor to calibrate, a wrong range setting
  const SixFaceFullResult r = fit_six_face_full(faces(c, kBias, 1, 0, 4));
  EXPECT_FALSE(r.solved);
  ASSERT_FALSE(r.reasons.empty());
  EXPECT_NE(r.reasons[0].find("scale of y"), std::string::npos);
}
