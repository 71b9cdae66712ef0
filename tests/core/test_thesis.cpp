#include <gtest/gtest.h>

#include <cmath>

#include "core/thesis/thesis_estimator.hpp"
#include "sim_motion.hpp"

using namespace compass::core;
using namespace compass::core::math;
using namespace compass::test;  // the motion generator, kDeg and kTilted

TEST(ThesisStatic, RecoversAStillAttitude) {
  thesis::ThesisSettings<double> settings;
  settings.mode = thesis::ThesisMode::kStatic;
  thesis::ThesisEstimator<double> est(settings);
  Quat<double> q = kTilted;
  double t = 0;
  const Quat<double> out = simulate<double>(est, q, Vec3<double>{}, 2.0, SimSettings{}, t);
  EXPECT_LT(angle_between(out, q), 1e-6);
  EXPECT_EQ(est.id(), EstimatorId::kThesis);
}

TEST(ThesisGyro, IntegratesFromTheStaticSolution) {
  thesis::ThesisEstimator<double> est;
  Quat<double> q = kTilted;
  double t = 0;
  simulate<double>(est, q, Vec3<double>{}, 1.0, SimSettings{}, t);
  EXPECT_TRUE(est.integrating());
  // 90° about a tilted axis in 3 s at 1 kHz: first-order integration stays within 0.1°.
  SimSettings fast;
  fast.imu_rate_hz = 1000.0;
  const Quat<double> out = simulate<double>(est, q, Vec3<double>{0.2, -0.3, 0.45}, 3.0, fast, t);
  EXPECT_LT(angle_between(out, q), 0.2 * kDeg);
}

TEST(MinMaxCalibration, OffsetAndScaleFromSpans) {
  const auto c = thesis::MinMaxCalibration<double>::from_min_max({-10, -30, 0}, {30, 10, 20});
  EXPECT_DOUBLE_EQ(c.offset_ut.x, 10.0);
  EXPECT_DOUBLE_EQ(c.offset_ut.y, -10.0);
  EXPECT_DOUBLE_EQ(c.scale.x, 1.0);
  EXPECT_DOUBLE_EQ(c.scale.z, 2.0);
  const Vec3<double> h = c.apply({30, -10, 20});
  EXPECT_DOUBLE_EQ(h.x, 20.0);
  EXPECT_DOUBLE_EQ(h.y, 0.0);
  EXPECT_DOUBLE_EQ(h.z, 20.0);
}

TEST(ThesisGyro, DropsNonFiniteReadings) {
  thesis::ThesisEstimator<double> est;
  Quat<double> q = kTilted;
  double t = 0;
  simulate<double>(est, q, Vec3<double>{}, 1.0, SimSettings{}, t);
  compass::core::EstimatorInput<double> bad;
  bad.gyro_rad_s = {2000000, {std::nan(""), 0.0, 0.0}, true};
  est.update(bad);
  EXPECT_EQ(est.non_finite_readings(), 1u);
  const auto o = est.output().q_body_to_enu;
  EXPECT_TRUE(std::isfinite(o.w) && std::isfinite(o.x));
}
