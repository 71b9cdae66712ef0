// The gyroscope matrix from rotations between rests, on synthetic recordings with a known matrix.
#include <gtest/gtest.h>

#include "bridge/fusion/gyro_matrix_fit.hpp"
#include "synthetic.hpp"

using namespace compass::fusion;
using namespace synth;

namespace {

constexpr double kG = 9.80665;
const Eigen::Vector3d kBias(0.004, -0.006, 0.003);

// raw = G_true⁻¹ ω + bias: the matrix the fit must find is G_true. Scale ±3 %, cross-axis 0.5 %.
Eigen::Matrix3d true_gyro_matrix() {
  Eigen::Matrix3d g;
  g << 1.028, 0.006, -0.004, -0.005, 0.976, 0.007, 0.003, -0.006, 1.012;
  return g;
}

struct Synthetic {
  std::vector<ImuSample> imu;
  std::vector<Eigen::Matrix3d> rest_truth;  // attitude during each rest, in order
};

// 1.2 s rests and 1.5 s raised-cosine moves about random axes (or `axis` only) at 200 Hz. The truth
// is integrated with the trapezoid of neighbouring rates, as the fit does, so that an exact G
// reproduces it exactly.
Synthetic recording(int moves, double gyro_noise, unsigned seed, const Eigen::Vector3d& axis = Eigen::Vector3d::Zero()) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> u(0, 1);
  const Eigen::Matrix3d g_inv = true_gyro_matrix().inverse();
  Synthetic s;
  Eigen::Quaterniond q(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  const double dt = 0.005;
  std::uint64_t t = 0;
  Eigen::Vector3d prev_w = Eigen::Vector3d::Zero();
  auto step = [&](const Eigen::Vector3d& w) {
    const Eigen::Vector3d phi = 0.5 * (prev_w + w) * dt;
    if (phi.norm() > 0) q = (q * Eigen::Quaterniond(Eigen::AngleAxisd(phi.norm(), phi.normalized()))).normalized();
    prev_w = w;
    t += 5000;
    const Eigen::Matrix3d r = q.toRotationMatrix();
    const Eigen::Vector3d acc = r.transpose() * Eigen::Vector3d(0, 0, kG);
    const Eigen::Vector3d raw = g_inv * w + kBias + gyro_noise * Eigen::Vector3d(n(rng), n(rng), n(rng));
    s.imu.push_back({t, a3(acc), a3(raw)});
  };
  for (int m = 0; m <= moves; ++m) {
    for (int i = 0; i < 240; ++i) step(Eigen::Vector3d::Zero());
    s.rest_truth.push_back(q.toRotationMatrix());
    if (m == moves) break;
    const Eigen::Vector3d a = axis.norm() > 0 ? axis.normalized() : Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    const double angle = (40 + 100 * u(rng)) * M_PI / 180 * (u(rng) < 0.5 ? -1 : 1);
    const int steps = 300;
    for (int i = 1; i <= steps; ++i) {
      const double rate = angle * 0.5 * M_PI * std::sin(M_PI * i / steps) / (steps * dt);
      step(rate * a);
    }
  }
  return s;
}

struct Fit {
  GyroMatrixFit fit;
  std::size_t rests{0};
};

Fit run_fit(const Synthetic& s, double attitude_noise_deg, unsigned seed) {
  const std::vector<RestPeriod> rests = find_rest_periods(s.imu);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, 1);
  std::vector<Mat3d> att;
  std::vector<bool> valid;
  for (std::size_t k = 0; k < rests.size() && k < s.rest_truth.size(); ++k) {
    const Eigen::Vector3d e(n(rng), n(rng), n(rng));
    const Eigen::Matrix3d err = Eigen::AngleAxisd(attitude_noise_deg * M_PI / 180 * e.norm() / std::sqrt(3.0),
                                                  e.normalized()).toRotationMatrix();
    const Eigen::Matrix3d r = err * s.rest_truth[k];
    Mat3d m{};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m[i][j] = r(i, j);
    att.push_back(m);
    valid.push_back(true);
  }
  return {fit_gyro_matrix(s.imu, rests, att, valid, a3(kBias)), rests.size()};
}

double matrix_error(const GyroMatrixFit& f) {
  return (from_mat(f.matrix) - true_gyro_matrix()).cwiseAbs().maxCoeff();
}

}  // namespace

TEST(GyroMatrixFit, ExactWithoutNoise) {
  const Synthetic s = recording(16, 0, 1);
  const Fit f = run_fit(s, 0, 1);
  ASSERT_EQ(f.rests, 17u);
  ASSERT_TRUE(f.fit.solved) << (f.fit.reasons.empty() ? "" : f.fit.reasons[0]);
  EXPECT_EQ(f.fit.moves, 16u);
  EXPECT_LT(matrix_error(f.fit), 1e-7);
  EXPECT_LT(f.fit.residual_deg, 1e-5);
  EXPECT_GT(f.fit.residual_before_deg, 0.5);  // identity misfits by the ±3 % scale
  for (double r : f.fit.axis_rotation_deg) EXPECT_GT(r, 90);
}

TEST(GyroMatrixFit, BoundedWithNoise) {
  // 15 mdps/√Hz at 200 Hz is ~0.004 rad/s per sample; rest attitudes good to ~0.1° (acc + mag).
  const Synthetic s = recording(30, 0.004, 2);
  const Fit f = run_fit(s, 0.1, 2);
  ASSERT_TRUE(f.fit.solved) << (f.fit.reasons.empty() ? "" : f.fit.reasons[0]);
  EXPECT_LT(matrix_error(f.fit), 2e-3);  // against 3 % scale errors
  EXPECT_GT(f.fit.residual_deg, 0.01);
  EXPECT_LT(f.fit.residual_deg, 0.3);
}

TEST(GyroMatrixFit, FailsWhenOnlyOneAxisTurns) {
  const Synthetic s = recording(12, 0, 3, Eigen::Vector3d::UnitZ());
  const Fit f = run_fit(s, 0, 3);
  EXPECT_FALSE(f.fit.solved);
  ASSERT_GE(f.fit.reasons.size(), 2u);
  EXPECT_NE(f.fit.reasons[0].find("about body x"), std::string::npos) << f.fit.reasons[0];
  EXPECT_NE(f.fit.reasons[1].find("about body y"), std::string::npos) << f.fit.reasons[1];
  // The matrix it reports is the initial one, not a guess.
  EXPECT_EQ(from_mat(f.fit.matrix), Eigen::Matrix3d::Identity());
}

TEST(GyroMatrixFit, FailsWithTooFewMoves) {
  const Synthetic s = recording(3, 0, 4);
  const Fit f = run_fit(s, 0, 4);
  EXPECT_FALSE(f.fit.solved);
  ASSERT_FALSE(f.fit.reasons.empty());
  EXPECT_NE(f.fit.reasons[0].find("moves between rests"), std::string::npos);
}

TEST(GyroMatrixFit, TriadGivesTheAttitude) {
  std::mt19937 rng(5);
  const Eigen::Vector3d field(0, 20, -44);
  for (int k = 0; k < 10; ++k) {
    const Eigen::Matrix3d r = random_rotation(rng);
    const Mat3d est = triad_body_to_world(a3(r.transpose() * Eigen::Vector3d(0, 0, kG)), a3(r.transpose() * field));
    EXPECT_LT((from_mat(est) - r).norm(), 1e-12);
  }
}
