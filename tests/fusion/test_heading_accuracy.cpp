// Stated heading accuracy: the calibration's share (none, stored with and without a residual,
// min/max, in-run), the terms that follow what the filter observes (innovation, field consistency,
// turn rate), and through HostFusion: wide before convergence, narrow after, growing while the
// field is not used.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "bridge/fusion/heading_accuracy.hpp"
#include "bridge/fusion/host_fusion.hpp"

using namespace compass::fusion;

namespace {

constexpr double kDeg = M_PI / 180.0;
const Eigen::Vector3d kFieldEnuUt(0.0, 22.0, -41.0);  // north and down, ~47 µT, dip ~62°

Vec3d a3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// The field as a level compass turned to `heading_deg` (clockwise) sees it, and its attitude.
Eigen::Matrix3d level(double heading_deg) {
  return Eigen::AngleAxisd(-heading_deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

const double kIdentity[4] = {1, 0, 0, 0};

// Feeds `seconds` of a level turn at `rate_deg_s` from `heading_deg` (200 Hz IMU; the field at
// 100 Hz unless `with_mag` is false).
void feed_turn(HostFusion& f, double& heading_deg, double rate_deg_s, double seconds, std::uint64_t& t_us,
               bool with_mag = true) {
  const int n = int(seconds * 200);
  for (int i = 0; i < n; ++i) {
    t_us += 5000;
    heading_deg += rate_deg_s * 0.005;
    const Eigen::Matrix3d r = level(heading_deg);
    const Eigen::Vector3d acc = r.transpose() * Eigen::Vector3d(0, 0, 9.80665);
    if (with_mag && i % 2 == 0) f.feed_mag(t_us, a3(r.transpose() * kFieldEnuUt));
    f.feed_imu(t_us, a3(acc), {0, 0, -rate_deg_s * kDeg});  // clockwise = about -z
  }
}

HostFusionSettings calibrated() {
  HostFusionSettings s;
  s.calibration.id = 1;  // identity parameters, but calibrated (residual unknown)
  s.location.source = DeclinationSource::kNone;
  return s;
}

}  // namespace

TEST(CalibrationHeadingSigma, FollowsTheCalibrationsQuality) {
  const HeadingAccuracySettings s;
  const double h = 20.0, floor = 0.75;
  HeadingCalibrationQuality none;
  EXPECT_DOUBLE_EQ(calibration_heading_sigma_deg(s, floor, true, none, h), s.uncalibrated_sigma_deg);
  EXPECT_DOUBLE_EQ(calibration_heading_sigma_deg(s, floor, false, none, h), 0.0);  // no field: no share

  HeadingCalibrationQuality stored;
  stored.stored = true;
  stored.fit_residual_ut = 3.0;
  const double three = calibration_heading_sigma_deg(s, floor, true, stored, h);
  EXPECT_NEAR(three, std::atan2(0.3 * 3.0, h) / kDeg, 1e-9);
  stored.minmax = true;  // a min/max fit counts its residual double
  EXPECT_NEAR(calibration_heading_sigma_deg(s, floor, true, stored, h), std::atan2(0.3 * 6.0, h) / kDeg, 1e-9);
  stored.minmax = false;
  stored.fit_residual_ut = 0.1;  // a tiny residual still claims the estimator's floor
  EXPECT_DOUBLE_EQ(calibration_heading_sigma_deg(s, floor, true, stored, h), floor);
  stored.fit_residual_ut = 0;  // unknown: taken at the residual a fit may pass
  EXPECT_NEAR(calibration_heading_sigma_deg(s, floor, true, stored, h),
              std::max(floor, std::atan2(0.3 * s.stored_residual_unknown_ut, h) / kDeg), 1e-9);

  HeadingCalibrationQuality in_run;
  in_run.in_run_converged = true;
  in_run.in_run_sigma_rad = 0.2;
  const double alone = calibration_heading_sigma_deg(s, floor, true, in_run, h);
  EXPECT_NEAR(alone, 0.3 * 3.0 * 0.2 / kDeg, 1e-9);  // no soft iron under it: three times
  in_run.stored = true;
  EXPECT_NEAR(calibration_heading_sigma_deg(s, floor, true, in_run, h), alone / 3.0, 1e-9);
}

TEST(CalibrationHeadingSigma, TellsAMinMaxFit) {
  CalibrationModel c;
  EXPECT_FALSE(is_minmax_calibration(c));  // identity
  c.mag_soft_iron[0][0] = 1.1;
  EXPECT_TRUE(is_minmax_calibration(c));
  c.mag_soft_iron[0][1] = c.mag_soft_iron[1][0] = 0.02;
  EXPECT_FALSE(is_minmax_calibration(c));  // an ellipsoid
}

TEST(HeadingAccuracy, TermsAreOffByDefault) {
  HeadingAccuracy a;
  EXPECT_FALSE(a.uses_field());
  EXPECT_FALSE(a.uses_rate());
  HeadingCalibrationQuality cal;
  cal.stored = true;
  const HeadingAccuracyParts p = a.state(2.0, 0.75, true, cal, 20.0);
  EXPECT_EQ(p.innovation_deg, 0.0);
  EXPECT_EQ(p.rate_deg, 0.0);
  EXPECT_EQ(p.field_deg, 0.0);
  // The estimator's floor is replaced by the calibration's share.
  EXPECT_NEAR(p.random_deg, std::sqrt(4.0 - 0.75 * 0.75), 1e-12);
  EXPECT_NEAR(p.total_deg, std::hypot(p.random_deg, p.calibration_deg), 1e-12);
}

TEST(HeadingAccuracy, InnovationTermFollowsAPersistentDisagreement) {
  HeadingAccuracySettings s;
  s.innovation_weight = 1.0;
  s.innovation_tau_s = 2.0;
  HeadingAccuracy a(s);
  ASSERT_TRUE(a.uses_field());
  HeadingCalibrationQuality cal;
  cal.stored = true;
  const Vec3d north = a3(kFieldEnuUt);
  for (int i = 0; i < 1000; ++i) a.on_mag(0.01, north, kIdentity, 0, 0, true);
  EXPECT_NEAR(a.state(1.0, 0.75, true, cal, 22.0).innovation_deg, 0.0, 1e-9);  // agrees: nothing added

  // The field says the compass points 10° further west than the estimate (its north 10° east).
  const Eigen::Vector3d east10 = Eigen::AngleAxisd(-10.0 * kDeg, Eigen::Vector3d::UnitZ()) * kFieldEnuUt;
  for (int i = 0; i < 50; ++i) a.on_mag(0.01, a3(east10), kIdentity, 0, 0, true);  // 0.5 s < tau
  const double early = a.state(1.0, 0.75, true, cal, 22.0).innovation_deg;
  EXPECT_GT(early, 1.0);
  EXPECT_LT(early, 5.0);  // low-passed: one glance is not a persistent disagreement
  for (int i = 0; i < 2000; ++i) a.on_mag(0.01, a3(east10), kIdentity, 0, 0, true);
  const HeadingAccuracyParts p = a.state(1.0, 0.75, true, cal, 22.0);
  EXPECT_NEAR(p.innovation_deg, 10.0, 0.1);
  EXPECT_GT(p.total_deg, 10.0);
  // Rejected samples (a disturbance, a hold) do not move it.
  for (int i = 0; i < 2000; ++i) a.on_mag(0.01, north, kIdentity, 0, 0, false);
  EXPECT_NEAR(a.state(1.0, 0.75, true, cal, 22.0).innovation_deg, 10.0, 0.1);
  a.reset();
  EXPECT_EQ(a.state(1.0, 0.75, true, cal, 22.0).innovation_deg, 0.0);
}

TEST(HeadingAccuracy, FieldConsistencyAndRateTerms) {
  HeadingAccuracySettings s;
  s.field_weight = 1.0;
  s.field_tau_s = 1.0;
  s.rate_weight_s = 0.01;
  s.rate_tau_s = 1.0;
  HeadingAccuracy a(s);
  HeadingCalibrationQuality cal;
  cal.stored = true;
  const double n = kFieldEnuUt.norm(), dip = std::atan2(41.0, 22.0);
  for (int i = 0; i < 500; ++i) a.on_mag(0.01, a3(kFieldEnuUt), kIdentity, n, dip, true);
  EXPECT_NEAR(a.state(1.0, 0.75, true, cal, 22.0).field_misfit_ut, 0.0, 1e-9);
  // 2 µT more than expected along the field: a misfit of 2 µT, a heading share of atan(2 / H).
  const Eigen::Vector3d stronger = kFieldEnuUt * ((n + 2.0) / n);
  for (int i = 0; i < 1000; ++i) a.on_mag(0.01, a3(stronger), kIdentity, n, dip, true);
  HeadingAccuracyParts p = a.state(1.0, 0.75, true, cal, 22.0);
  EXPECT_NEAR(p.field_misfit_ut, 2.0, 0.01);
  EXPECT_NEAR(p.field_deg, std::atan2(2.0, 22.0) / kDeg, 0.05);

  EXPECT_EQ(p.rate_deg, 0.0);
  for (int i = 0; i < 1000; ++i) a.on_gyro(0.005, {0, 0, 2.0});  // 5 s at 2 rad/s
  p = a.state(1.0, 0.75, true, cal, 22.0);
  EXPECT_NEAR(p.rate_rad_s, 2.0, 0.02);
  EXPECT_NEAR(p.rate_deg, 0.01 * 2.0 / kDeg, 0.02);
  for (int i = 0; i < 2000; ++i) a.on_gyro(0.005, {0, 0, 0});  // stopped: the term decays
  EXPECT_LT(a.state(1.0, 0.75, true, cal, 22.0).rate_deg, 0.01);
}

TEST(HostFusionHeadingAccuracy, WideBeforeTheFieldNarrowAfter) {
  HostFusion f(calibrated());
  std::uint64_t t = 0;
  double heading = 30.0;
  feed_turn(f, heading, 0.0, 1.0, t, /*with_mag=*/false);
  EXPECT_GT(f.attitude().heading_accuracy_deg, 20.0);  // no field yet: the heading is unknown
  feed_turn(f, heading, 0.0, 30.0, t);
  const HostAttitude a = f.attitude();
  EXPECT_LT(a.heading_accuracy_deg, 3.0);
  EXPECT_GE(a.heading_accuracy_deg, 0.75);  // never below the field's systematic floor
  const HeadingAccuracyParts p = f.heading_accuracy_parts();
  EXPECT_NEAR(p.total_deg, a.heading_accuracy_deg, 1e-9);  // no declination here
  EXPECT_GT(p.calibration_deg, 0.0);
}

TEST(HostFusionHeadingAccuracy, GrowsWhileTheFieldIsNotUsed) {
  HostFusion f(calibrated());
  std::uint64_t t = 0;
  double heading = 0.0;
  feed_turn(f, heading, 10.0, 40.0, t);
  const double with_field = f.attitude().heading_accuracy_deg;
  feed_turn(f, heading, 10.0, 120.0, t, /*with_mag=*/false);
  const double without = f.attitude().heading_accuracy_deg;
  EXPECT_GT(without, with_field + 0.3);  // the gyro's bias and drift uncertainty integrate
  feed_turn(f, heading, 10.0, 40.0, t);  // the field back: narrow again
  EXPECT_LT(f.attitude().heading_accuracy_deg, without);
}

TEST(HostFusionHeadingAccuracy, UncalibratedClaimsWideUntilTheInRunEstimateConverges) {
  HostFusionSettings s = calibrated();
  s.calibration = CalibrationModel{};  // never calibrated
  HostFusion f(s);
  std::uint64_t t = 0;
  double heading = 0.0;
  feed_turn(f, heading, 0.0, 20.0, t);  // still: nothing to learn the iron from
  ASSERT_NE(f.in_run_calibration().state, InRunCalibrationState::kConverged);
  EXPECT_GE(f.attitude().heading_accuracy_deg, HeadingAccuracySettings{}.uncalibrated_sigma_deg);
}

TEST(HostFusionHeadingAccuracy, TheInnovationTermReactsThroughTheFusion) {
  HostFusionSettings s = calibrated();
  s.accuracy.innovation_weight = 1.0;
  HostFusion f(s);
  HostFusion plain(calibrated());
  std::uint64_t t = 0, t2 = 0;
  double heading = 0.0, heading2 = 0.0;
  feed_turn(f, heading, 10.0, 40.0, t);
  feed_turn(plain, heading2, 10.0, 40.0, t2);
  // Consistent data: the estimate agrees with the field, little is added.
  EXPECT_LT(f.heading_accuracy_parts().innovation_deg, 0.5);
  EXPECT_NEAR(f.attitude().heading_accuracy_deg, plain.attitude().heading_accuracy_deg, 0.5);
}
