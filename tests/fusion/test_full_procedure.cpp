// The whole procedure on a synthetic user calibration (six faces, then a tumble with rests) of a
// unit with a non-symmetric accelerometer matrix and a gyroscope matrix: the order accelerometer ->
// magnetometer + alignment -> gyroscope must recover all of them.
#include <gtest/gtest.h>

#include "bridge/fusion/calibration_procedure.hpp"
#include "synthetic.hpp"

using namespace compass::fusion;
using namespace synth;

namespace {

constexpr double kG = 9.80665;
const Eigen::Vector3d kField(0, 20, -44);
const Eigen::Vector3d kHardIron(25.0, -14.0, 40.0);
const Eigen::Vector3d kAccBias(0.15, -0.1, 0.2);
const Eigen::Vector3d kGyroBias(0.004, -0.006, 0.003);

Eigen::Matrix3d acc_matrix() {
  Eigen::Matrix3d c;
  c << 1.006, 0.004, -0.007, -0.003, 0.992, 0.005, 0.006, -0.002, 1.011;
  return c;
}
Eigen::Matrix3d gyro_matrix() {  // the correction: raw = G⁻¹ ω + bias
  Eigen::Matrix3d g;
  g << 1.028, 0.006, -0.004, -0.005, 0.976, 0.007, 0.003, -0.006, 1.012;
  return g;
}

// Moves about a fixed body axis with a raised-cosine rate, scaled so that the trapezoid sum of the
// rates (how the truth is integrated) lands exactly on the target.
Recording user_calibration(double mag_noise_ut, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, 1);
  const Eigen::Matrix3d c = acc_matrix(), g_inv = gyro_matrix().inverse(), d = distortion();
  Recording rec;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d prev_w = Eigen::Vector3d::Zero();
  std::uint64_t t = 0;
  int i = 0;
  auto sample = [&](const Eigen::Vector3d& w) {
    const Eigen::Vector3d phi = 0.5 * (prev_w + w) * 0.005;
    if (phi.norm() > 0) q = (q * Eigen::Quaterniond(Eigen::AngleAxisd(phi.norm(), phi.normalized()))).normalized();
    prev_w = w;
    t += 5000;
    const Eigen::Matrix3d r = q.toRotationMatrix();
    rec.imu.push_back({t, a3(c * (r.transpose() * Eigen::Vector3d(0, 0, kG)) + kAccBias), a3(g_inv * w + kGyroBias)});
    if (i++ % 2 == 0) {
      Eigen::Vector3d m = d * (r.transpose() * kField) + kHardIron;
      if (mag_noise_ut > 0) m += mag_noise_ut * Eigen::Vector3d(n(rng), n(rng), n(rng));
      rec.mag.push_back({t, a3(m)});
      rec.truth_at_mag.push_back(r);
    }
  };
  auto hold = [&](double s) {
    for (int k = 0; k < int(s / 0.005); ++k) sample(Eigen::Vector3d::Zero());
  };
  auto move_to = [&](const Eigen::Quaterniond& target) {
    const Eigen::AngleAxisd rel(q.conjugate() * target);
    const int steps = 300;
    double sum = 0;
    std::vector<double> f(steps + 1, 0.0);
    for (int k = 1; k <= steps; ++k) {
      f[k] = std::sin(M_PI * k / steps);
      sum += 0.5 * (f[k - 1] + f[k]) * 0.005;
    }
    for (int k = 1; k <= steps; ++k) sample(rel.angle() * f[k] / sum * rel.axis());
    q = target;  // remove the last rounding
  };
  hold(4);
  const Eigen::Quaterniond faces[6] = {
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX())),   // +y up
      Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY())),  // +x up
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX())),       // -z up
      Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitX())),  // -y up
      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY())),   // -x up
      Eigen::Quaterniond::Identity()};                                             // +z up
  for (int k = 0; k < 6; ++k) {
    const Eigen::Quaterniond heading(Eigen::AngleAxisd(0.9 * k, Eigen::Vector3d::UnitZ()));
    move_to(heading * faces[k]);
    hold(3);
  }
  for (int k = 0; k < 30; ++k) {
    Eigen::Quaterniond target;
    do {
      target = Eigen::Quaterniond(random_rotation(rng));
    } while ((target.toRotationMatrix().transpose() * Eigen::Vector3d::UnitZ()).cwiseAbs().maxCoeff() > 0.97);
    move_to(target);
    hold(1.2);
  }
  return rec;
}

Eigen::Matrix3d acc_correction(const CalibrationModel& m) {
  Eigen::Matrix3d a = from_mat(m.acc_misalignment);
  for (int j = 0; j < 3; ++j) a.col(j) *= m.acc_scale[j];
  return a;
}

}  // namespace

TEST(FullProcedure, RecoversAccelerometerMagnetometerAndGyroscope) {
  const Recording rec = user_calibration(0, 1);
  const CalibrationReport rep = run_calibration(rec.imu, rec.mag);
  ASSERT_TRUE(rep.pass) << (rep.reasons.empty() ? "" : rep.reasons[0]);
  ASSERT_TRUE(rep.six_face_used) << (rep.acc_full.reasons.empty() ? "" : rep.acc_full.reasons[0]);
  EXPECT_LT((acc_correction(rep.model) * acc_matrix() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((e3(rep.model.acc_bias_m_s2) - kAccBias).norm(), 1e-9);
  ASSERT_TRUE(rep.gyro_matrix_used) << (rep.gyro_fit.reasons.empty() ? "" : rep.gyro_fit.reasons[0]);
  EXPECT_GE(rep.gyro_fit.moves, 30u);
  EXPECT_LT((from_mat(rep.model.gyro_matrix) - gyro_matrix()).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT(rep.gyro_fit.residual_deg, 1e-3);
  // The magnetometer chain lands in the body frame the faces defined.
  const Eigen::Matrix3d rsd = from_mat(rep.model.mag_to_imu) * from_mat(rep.model.mag_soft_iron) * distortion();
  EXPECT_LT((rsd / std::cbrt(rsd.determinant()) - Eigen::Matrix3d::Identity()).norm(), 1e-4);
}

TEST(FullProcedure, NoisyMagnetometerStillGivesTheGyroscopeMatrix) {
  const Recording rec = user_calibration(0.15, 2);
  const CalibrationReport rep = run_calibration(rec.imu, rec.mag);
  ASSERT_TRUE(rep.pass) << (rep.reasons.empty() ? "" : rep.reasons[0]);
  ASSERT_TRUE(rep.gyro_matrix_used) << (rep.gyro_fit.reasons.empty() ? "" : rep.gyro_fit.reasons[0]);
  EXPECT_LT((from_mat(rep.model.gyro_matrix) - gyro_matrix()).cwiseAbs().maxCoeff(), 2e-3);
  EXPECT_GT(rep.gyro_fit.residual_deg, 0.005);
}

TEST(FullProcedure, WithoutFacesFallsBackAndSaysSo) {
  // A hand tumble: no axis-aligned faces; the accelerometer comes from the tumble fit.
  const Recording rec = tumble_recording(90, distortion(), kHardIron, kGyroBias, 0.0, 31);
  const CalibrationReport rep = run_calibration(rec.imu, rec.mag);
  ASSERT_TRUE(rep.pass) << (rep.reasons.empty() ? "" : rep.reasons[0]);
  EXPECT_FALSE(rep.six_face_used);
  EXPECT_FALSE(rep.acc_full.missing.empty());
  bool said = false;
  for (const auto& w : rep.warnings) said = said || w.find("six-face fit not used") != std::string::npos;
  EXPECT_TRUE(said);
  EXPECT_EQ(from_mat(rep.model.acc_misalignment), Eigen::Matrix3d::Identity());
}

TEST(FullProcedure, RequiredSixFaceFailsWithoutTheFaces) {
  const Recording rec = tumble_recording(90, distortion(), kHardIron, kGyroBias, 0.0, 31);
  CalibrationSettings s;
  s.six_face = true;
  const CalibrationReport rep = run_calibration(rec.imu, rec.mag, s);
  EXPECT_FALSE(rep.pass);
  ASSERT_FALSE(rep.reasons.empty());
  EXPECT_NE(rep.reasons[0].find("accelerometer six-face"), std::string::npos);
}

TEST(FullProcedure, BiasAndScaleOnlyPathStillAvailable) {
  const Recording rec = user_calibration(0, 3);
  CalibrationSettings s;
  s.six_face = true;
  s.acc_full_matrix = false;
  const CalibrationReport rep = run_calibration(rec.imu, rec.mag, s);
  ASSERT_TRUE(rep.pass) << (rep.reasons.empty() ? "" : rep.reasons[0]);
  EXPECT_TRUE(rep.six_face_used);
  EXPECT_TRUE(rep.acc.solved);
  EXPECT_EQ(from_mat(rep.model.acc_misalignment), Eigen::Matrix3d::Identity());
  // The classic up/down figures, undisturbed by the tumble's rests (30 of them, some with >80 % of g
  // on one axis): bias exact, scale 1/C_ii.
  EXPECT_LT((e3(rep.model.acc_bias_m_s2) - kAccBias).norm(), 1e-9);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(rep.model.acc_scale[i], 1.0 / acc_matrix()(i, i), 1e-9);
}
