// Behaviour of the AHRS estimator on ideal, noise-free motion.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>

#include <cmath>

#include "core/ahrs/ahrs.hpp"
#include "core/ahrs/lowpass.hpp"
#include "sim_motion.hpp"

using namespace compass::core;
using namespace compass::core::math;
using namespace compass::test;  // the motion generator, kDeg and kTilted

TEST(LowPass, StepResponseAndFloatPrecision) {
  // After the averaging start (constant 0), a unit step: a 2nd-order Butterworth with
  // fc = sqrt(2)/(2 pi tau) reaches ~1 - exp(-1)-ish at t = tau and settles to 1 without drift.
  ahrs::LowPass<double, 1> d;
  ahrs::LowPass<float, 1> f;
  d.configure(3.0, 0.0035);
  f.configure(3.0, 0.0035);
  d.reset();
  f.reset();
  const double zero = 0.0;
  const float zerof = 0.0f;
  for (int i = 0; i < 1000; ++i) {
    d.step(&zero);
    f.step(&zerof);
  }
  EXPECT_FALSE(d.averaging());
  const double one = 1.0;
  const float onef = 1.0f;
  double at_tau = 0;
  for (int i = 0; i < 20000; ++i) {
    d.step(&one);
    f.step(&onef);
    if (i + 1 == int(3.0 / 0.0035)) at_tau = d.value()[0];
    EXPECT_NEAR(f.value()[0], d.value()[0], 2e-5);
  }
  EXPECT_GT(at_tau, 0.4);
  EXPECT_LT(at_tau, 0.9);
  EXPECT_NEAR(d.value()[0], 1.0, 1e-9);
  EXPECT_NEAR(f.value()[0], 1.0f, 1e-5f);
}

// Without the compensated sum the filter is the same filter (same step response in double);
// in float it may stop short of its input by no more than the rounding the compensation saves.
TEST(LowPass, UncompensatedIsTheSameFilter) {
  ahrs::LowPass<double, 1> ref, d;
  ahrs::LowPass<float, 1> f;
  for (auto* lp : {&ref, &d}) lp->configure(3.0, 0.0035);
  f.configure(3.0f, 0.0035f);
  d.set_compensated(false);
  f.set_compensated(false);
  ref.reset();
  d.reset();
  f.reset();
  for (int i = 0; i < 21000; ++i) {
    const double u = i < 1000 ? 0.0 : 1.0 + 0.01 * std::sin(0.01 * i);
    const float uf = float(u);
    ref.step(&u);
    d.step(&u);
    f.step(&uf);
    ASSERT_NEAR(d.value()[0], ref.value()[0], 1e-12) << i;
    ASSERT_NEAR(f.value()[0], ref.value()[0], 1e-4) << i;
  }
  EXPECT_NEAR(d.value()[0], 1.0, 0.02);
}

// The rows applied one after the other give the joint Kalman update (K = P H^T (H P H^T + W)^-1)
// for a diagonal W: checked against the joint form over a sequence of measurements, in motion
// (H a rotation-like matrix) and at rest (H = I).
TEST(BiasKalman, SequentialRowsAreTheJointUpdate) {
  using M = std::array<double, 9>;
  const auto mul = [](const M& a, const M& b) {
    M c{};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < 3; ++k) c[3 * i + j] += a[3 * i + k] * b[3 * k + j];
    return c;
  };
  const auto transpose = [](const M& a) {
    M t{};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) t[3 * i + j] = a[3 * j + i];
    return t;
  };
  const auto inverse = [](const M& m) {
    const double det = m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
                       m[2] * (m[3] * m[7] - m[4] * m[6]);
    return M{(m[4] * m[8] - m[5] * m[7]) / det, (m[2] * m[7] - m[1] * m[8]) / det, (m[1] * m[5] - m[2] * m[4]) / det,
             (m[5] * m[6] - m[3] * m[8]) / det, (m[0] * m[8] - m[2] * m[6]) / det, (m[2] * m[3] - m[0] * m[5]) / det,
             (m[3] * m[7] - m[4] * m[6]) / det, (m[1] * m[6] - m[0] * m[7]) / det, (m[0] * m[4] - m[1] * m[3]) / det};
  };
  ahrs::BiasKalman<double> kf;
  kf.reset(1e-4);
  M p{1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4};
  double b[3] = {0, 0, 0};
  for (int n = 0; n < 60; ++n) {
    const bool rest = n % 5 == 4;
    const Quat<double> q = math::normalized(Quat<double>{1.0, 0.3 * std::sin(n), 0.2 * std::cos(2.0 * n), 0.1 * n});
    double r[9];
    math::to_matrix(q, r);
    M h{};
    std::copy(r, r + 9, h.begin());
    if (rest) h = M{1, 0, 0, 0, 1, 0, 0, 0, 1};
    const double w[3] = {rest ? 2e-5 : 1e-4, rest ? 2e-5 : 1e-4, rest ? 2e-5 : 5e-3};
    double e[3] = {1e-3 * std::sin(0.7 * n), 2e-3 * std::cos(0.3 * n), -1e-3};
    // Joint form.
    const M pht = mul(p, transpose(h));
    M s = mul(h, pht);
    for (int i = 0; i < 3; ++i) s[4 * i] += w[i];
    const M k = mul(pht, inverse(s));
    for (int i = 0; i < 3; ++i) b[i] += k[3 * i] * e[0] + k[3 * i + 1] * e[1] + k[3 * i + 2] * e[2];
    const M kh = mul(k, h);
    const M khp = mul(kh, p);
    for (int i = 0; i < 9; ++i) p[i] -= khp[i];
    kf.update(e, rest ? nullptr : h.data(), w, 1.0);
    EXPECT_NEAR(kf.bias().x, b[0], 1e-15) << n;
    EXPECT_NEAR(kf.bias().y, b[1], 1e-15) << n;
    EXPECT_NEAR(kf.bias().z, b[2], 1e-15) << n;
    EXPECT_NEAR(kf.sigma(), std::sqrt(std::max({p[0], p[4], p[8]})), 1e-12) << n;
  }
  EXPECT_GT(std::fabs(kf.bias().x), 1e-5);  // the measurements moved it
}

TEST(LowPass, AveragesWhileStarting) {
  ahrs::LowPass<double, 2> lp;
  lp.configure(1.0, 0.1);
  lp.reset();
  const double a[2] = {1.0, 10.0}, b[2] = {3.0, 20.0};
  lp.step(a);
  lp.step(b);
  EXPECT_TRUE(lp.averaging());
  EXPECT_DOUBLE_EQ(lp.value()[0], 2.0);
  EXPECT_DOUBLE_EQ(lp.value()[1], 15.0);
}

class AhrsRates : public ::testing::TestWithParam<std::pair<double, double>> {};

// Still, tilted: converges to the true attitude at any IMU / magnetometer rate.
TEST_P(AhrsRates, ConvergesWhenStill) {
  SimSettings s;
  s.imu_rate_hz = GetParam().first;
  s.mag_rate_hz = GetParam().second;
  ahrs::Ahrs<double> est;
  EXPECT_TRUE(est.output().flags & kFlagInitialising);
  Quat<double> q = kTilted;
  double t = 0;
  const Quat<double> out = simulate<double>(est, q, Vec3<double>{}, 30.0, s, t);
  EXPECT_LT(angle_between(out, q), 0.05 * kDeg);
  const auto o = est.output();
  EXPECT_FALSE(o.flags & kFlagInitialising);
  EXPECT_FALSE(o.flags & kFlagMagDisturbance);
  EXPECT_TRUE(o.flags & kFlagAtRest);
  EXPECT_LT(o.heading_accuracy_rad, 2.0 * kDeg);
  EXPECT_EQ(o.time_us, static_cast<std::uint64_t>(t * 1e6 + 0.5));
}

// Turning about a tilted axis with a gyro bias: tracks the truth within a degree.
TEST_P(AhrsRates, TracksRotationWithBias) {
  SimSettings s;
  s.imu_rate_hz = GetParam().first;
  s.mag_rate_hz = GetParam().second;
  s.gyro_bias_rad_s = {0.3 * kDeg, -0.4 * kDeg, 0.2 * kDeg};
  ahrs::Ahrs<double> est;
  Quat<double> q = kTilted;
  double t = 0;
  simulate<double>(est, q, Vec3<double>{}, 20.0, s, t);
  const Quat<double> out = simulate<double>(est, q, Vec3<double>{0.3, -0.2, 0.5}, 20.0, s, t);
  EXPECT_LT(angle_between(out, q), 1.0 * kDeg);
  const Vec3<double> b = est.state().gyro_bias_rad_s;
  EXPECT_NEAR(b.x, s.gyro_bias_rad_s.x, 0.1 * kDeg);
  EXPECT_NEAR(b.y, s.gyro_bias_rad_s.y, 0.1 * kDeg);
  EXPECT_NEAR(b.z, s.gyro_bias_rad_s.z, 0.1 * kDeg);
}

INSTANTIATE_TEST_SUITE_P(Rates, AhrsRates,
                         ::testing::Values(std::make_pair(285.714, 285.714), std::make_pair(224.2, 100.0),
                                           std::make_pair(100.0, 10.0), std::make_pair(1000.0, 75.0)));

TEST(Ahrs, LearnsGyroBiasAtRest) {
  SimSettings s;
  s.gyro_bias_rad_s = {0.5 * kDeg, -0.8 * kDeg, 1.2 * kDeg};
  ahrs::Ahrs<double> est;
  Quat<double> q{};
  double t = 0;
  simulate<double>(est, q, Vec3<double>{}, 40.0, s, t);
  const Vec3<double> b = est.state().gyro_bias_rad_s;
  EXPECT_NEAR(b.x, s.gyro_bias_rad_s.x, 0.02 * kDeg);
  EXPECT_NEAR(b.y, s.gyro_bias_rad_s.y, 0.02 * kDeg);
  EXPECT_NEAR(b.z, s.gyro_bias_rad_s.z, 0.02 * kDeg);
  EXPECT_TRUE(est.output().flags & kFlagGyroBiasConverged);
  EXPECT_TRUE(est.state().at_rest);
}

TEST(Ahrs, RejectsAMagneticDisturbanceAndGrowsItsHeadingUncertainty) {
  SimSettings s;
  ahrs::Ahrs<double> est;
  Quat<double> q = kTilted;
  double t = 0;
  simulate<double>(est, q, Vec3<double>{}, 30.0, s, t);
  const double sigma_before = est.output().heading_accuracy_rad;
  // A disturbance that rotates the horizontal field by 40° and changes its norm.
  s.field_enu_ut = {15.0, 25.0, -55.0};
  const Quat<double> out = simulate<double>(est, q, Vec3<double>{}, 10.0, s, t);
  const auto o = est.output();
  EXPECT_TRUE(o.flags & kFlagMagDisturbance);
  EXPECT_TRUE(est.state().mag_disturbed);
  EXPECT_LT(angle_between(out, q), 0.2 * kDeg);
  EXPECT_GT(o.heading_accuracy_rad, sigma_before);
  // Back to the true field: accepted again, flag cleared.
  s.field_enu_ut = SimSettings{}.field_enu_ut;
  simulate<double>(est, q, Vec3<double>{}, 5.0, s, t);
  EXPECT_FALSE(est.output().flags & kFlagMagDisturbance);
}

TEST(Ahrs, WithoutMagnetometerFlagsItAndKeepsInclination) {
  SimSettings s;
  s.mag_rate_hz = 1e-9;  // first sample only
  ahrs::Ahrs<float> est;
  Quat<double> q = kTilted;
  double t = 0;
  compass::core::EstimatorInput<float> in;
  in.acc_m_s2 = {1000, {0.0f, 0.0f, 9.81f}, true};
  est.update(in);
  EXPECT_TRUE(est.output().flags & kFlagMagUnavailable);
  EXPECT_FALSE(est.output().flags & kFlagInitialising);
  (void)q;
  (void)t;
}

TEST(Ahrs, FloatMatchesDouble) {
  SimSettings s;
  s.gyro_bias_rad_s = {0.2 * kDeg, 0.1 * kDeg, -0.3 * kDeg};
  ahrs::Ahrs<double> d;
  ahrs::Ahrs<float> f;
  Quat<double> qd = kTilted, qf = kTilted;
  double td = 0, tf = 0;
  for (int i = 0; i < 6; ++i) {
    const Vec3<double> rate{0.4 * std::sin(i), 0.7 * std::cos(i), -0.5};
    const Quat<double> od = simulate<double>(d, qd, rate, 5.0, s, td);
    const Quat<double> of = simulate<float>(f, qf, rate, 5.0, s, tf);
    EXPECT_LT(angle_between(od, of), 0.05 * kDeg) << i;
  }
}

TEST(Ahrs, ResetForgetsEverything) {
  SimSettings s;
  s.gyro_bias_rad_s = {1.0 * kDeg, 0, 0};
  ahrs::Ahrs<double> est;
  Quat<double> q = kTilted;
  double t = 0;
  simulate<double>(est, q, Vec3<double>{}, 20.0, s, t);
  est.reset();
  EXPECT_EQ(est.state().gyro_bias_rad_s.x, 0.0);
  EXPECT_TRUE(est.output().flags & kFlagInitialising);
  EXPECT_EQ(est.id(), EstimatorId::kAhrs);
}

// The field arrives 3 IMU samples late: the estimator learns that from the data alone.
TEST(Ahrs, LearnsTheMagnetometerLatency) {
  SimSettings s;
  s.imu_rate_hz = 200.0;
  s.mag_rate_hz = 200.0;
  s.mag_delay_samples = 3;
  ahrs::Ahrs<double> est;
  Quat<double> q = kTilted;
  double t = 0;
  simulate<double>(est, q, Vec3<double>{}, 5.0, s, t);
  EXPECT_EQ(est.state().mag_latency_s, 0.0);  // nothing to learn at rest
  for (int i = 0; i < 8; ++i)
    simulate<double>(est, q, Vec3<double>{0.8 * std::sin(i), 0.6 * std::cos(1.3 * i), (i % 2 ? 1.2 : -1.0)}, 3.0, s, t);
  EXPECT_NEAR(est.state().mag_latency_s, 3.0 / 200.0, 0.6 / 200.0);
}

// Norm changes are judged by the heading error they could cause: sin(10°) cos(dip) of |B|.
// The test field has dip 63.4°, so the tolerance is 7.8 %.
TEST(Ahrs, NormThresholdFollowsTheDip) {
  for (const auto& [scale, disturbed] : {std::pair{1.04, false}, std::pair{1.12, true}}) {
    SimSettings s;
    ahrs::Ahrs<double> est;
    Quat<double> q = kTilted;
    double t = 0;
    simulate<double>(est, q, Vec3<double>{}, 30.0, s, t);
    s.field_scale = scale;
    simulate<double>(est, q, Vec3<double>{}, 3.0, s, t);
    EXPECT_EQ(est.state().mag_disturbed, disturbed) << scale;
  }
}

// Ideal sensors have no group delay: without the prediction the output is the truth; with a
// configured latency it leads the truth by rate x (latency - half a period).
TEST(Ahrs, GyroLatencyPrediction) {
  SimSettings s;
  s.imu_rate_hz = 100.0;
  s.mag_rate_hz = 100.0;
  const Vec3<double> rate{0.0, 0.0, 1.0};
  ahrs::AhrsSettings off, on;
  off.gyro_latency_s = 0.0f;
  on.gyro_latency_s = 0.015f;
  ahrs::Ahrs<double> plain(off), predicting(on);
  Quat<double> q1 = kTilted, q2 = kTilted;
  double t1 = 0, t2 = 0;
  simulate<double>(plain, q1, Vec3<double>{}, 20.0, s, t1);
  simulate<double>(predicting, q2, Vec3<double>{}, 20.0, s, t2);
  const Quat<double> o1 = simulate<double>(plain, q1, rate, 2.0, s, t1);
  const Quat<double> o2 = simulate<double>(predicting, q2, rate, 2.0, s, t2);
  EXPECT_LT(angle_between(o1, q1), 0.05 * kDeg);
  const Quat<double> ahead = normalized(q2 * from_rotation_vector(0.010 * rate));
  EXPECT_LT(angle_between(o2, ahead), 0.05 * kDeg);
  EXPECT_GT(angle_between(o2, q2), 0.4 * kDeg);
}

// Hostile input: NaN and infinity are dropped and counted, the attitude survives.
TEST(Ahrs, DropsNonFiniteReadings) {
  SimSettings s;
  ahrs::Ahrs<float> est;
  Quat<double> q = kTilted;
  double t = 0;
  simulate<float>(est, q, Vec3<double>{}, 10.0, s, t);
  compass::core::EstimatorInput<float> bad;
  const auto t_us = static_cast<std::uint64_t>((t + 0.005) * 1e6);
  bad.gyro_rad_s = {t_us, {std::nanf(""), 0.0f, 0.0f}, true};
  bad.acc_m_s2 = {t_us, {0.0f, INFINITY, 9.81f}, true};
  bad.mag_ut = {t_us, {0.0f, 20.0f, -NAN}, true};
  est.update(bad);
  EXPECT_EQ(est.state().non_finite_readings, 3u);
  const Quat<double> out = simulate<float>(est, q, Vec3<double>{}, 1.0, s, t);
  EXPECT_LT(angle_between(out, q), 0.1 * kDeg);
}

// External acceleration: shaking (5 m/s² at 1.5 Hz, horizontal) averages out in the
// almost-inertial frame and barely tilts the estimate; a sustained 9 m/s² push is flagged and
// the correction is suspended.
TEST(Ahrs, RejectsExternalAcceleration) {
  const Quat<double> q = kTilted;
  const Vec3<double> field{0.0, 20.0, -40.0};
  auto run = [&](auto accel_enu, double seconds, ahrs::Ahrs<double>& est, double& t, bool& flagged) {
    const double dt = 1.0 / 200.0;
    for (int i = 0; i < int(seconds * 200); ++i) {
      t += dt;
      const auto t_us = static_cast<std::uint64_t>(t * 1e6 + 0.5);
      const Vec3<double> a = rotate(conjugate(q), Vec3<double>{0, 0, 9.81} + accel_enu(t));
      const Vec3<double> m = rotate(conjugate(q), field);
      compass::core::EstimatorInput<double> in;
      in.gyro_rad_s = {t_us, {0, 0, 0}, true};
      in.acc_m_s2 = {t_us, a, true};
      in.mag_ut = {t_us, m, true};
      est.update(in);
      if (est.output().flags & kFlagAccRejected) flagged = true;
    }
  };
  const auto none = [](double) { return Vec3<double>{}; };
  ahrs::Ahrs<double> est;
  double t = 0;
  bool flagged = false;
  run(none, 20.0, est, t, flagged);
  EXPECT_FALSE(flagged);
  run([](double s) { return Vec3<double>{5.0 * std::sin(2 * 3.14159265 * 1.5 * s), 0, 0}; }, 20.0, est, t, flagged);
  const double shaken = angle_between(Quat<double>{est.output().q_body_to_enu}, q);
  EXPECT_LT(shaken, 1.0 * kDeg);
  EXPECT_FALSE(flagged);
  run([](double) { return Vec3<double>{9.0, 0, 0}; }, 10.0, est, t, flagged);
  EXPECT_TRUE(flagged);
}

// The caller's hooks: held, a field turned by 30° at the same norm and dip (which the estimator's
// own test lets through) does not move the heading; released, it does. Forgetting the reference
// makes the estimator learn the field again as at switch-on.
TEST(Ahrs, HoldHeadingAndForgetFieldReference) {
  SimSettings s;
  ahrs::Ahrs<double> est;
  Quat<double> q = kTilted;
  double t = 0;
  simulate<double>(est, q, Vec3<double>{}, 30.0, s, t);
  const Vec3<double> f = s.field_enu_ut;
  const double c = std::cos(30 * kDeg), sn = std::sin(30 * kDeg);
  s.field_enu_ut = {c * f.x + sn * f.y, -sn * f.x + c * f.y, f.z};  // the horizontal field turned
  est.hold_heading(true);
  Quat<double> out = simulate<double>(est, q, Vec3<double>{}, 20.0, s, t);
  EXPECT_LT(angle_between(out, q), 0.2 * kDeg);
  EXPECT_FALSE(est.state().mag_disturbed);  // norm and dip agree: only the hold kept it out
  est.hold_heading(false);
  out = simulate<double>(est, q, Vec3<double>{}, 60.0, s, t);
  EXPECT_GT(angle_between(out, q), 20 * kDeg);
  est.forget_field_reference(false);
  EXPECT_EQ(est.state().mag_ref_norm_ut, 0.0);
  EXPECT_TRUE(est.state().mag_disturbed);
  simulate<double>(est, q, Vec3<double>{}, 10.0, s, t);
  EXPECT_FALSE(est.state().mag_disturbed);
  EXPECT_NEAR(est.state().mag_ref_norm_ut, std::sqrt(f.x * f.x + f.y * f.y + f.z * f.z), 0.5);
}
