// The BROAD error metric on hand-computed cases, and the trial loader on a tiny file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "broad_trial.hpp"
#include "core/math/vec_quat.hpp"

using namespace compass::eval;
using compass::core::Quat;
using namespace compass::core::math;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
void to_array(const Quat<double>& q, double* a) {
  a[0] = q.w;
  a[1] = q.x;
  a[2] = q.y;
  a[3] = q.z;
}
}  // namespace

TEST(BroadMetric, HeadingOnlyAndInclinationOnly) {
  const Quat<double> gt = normalized(Quat<double>{0.8, 0.1, -0.4, 0.3});
  double g[4], e[4];
  to_array(gt, g);
  to_array(about_z(10 * kDeg) * gt, e);
  AttitudeError r = attitude_error(e, g);
  EXPECT_NEAR(r.total_rad, 10 * kDeg, 1e-12);
  EXPECT_NEAR(r.heading_rad, 10 * kDeg, 1e-12);
  EXPECT_NEAR(r.inclination_rad, 0.0, 1e-7);
  to_array(from_axis_angle(compass::core::Vec3<double>{1, 0, 0}, -5 * kDeg) * gt, e);
  r = attitude_error(e, g);
  EXPECT_NEAR(r.total_rad, 5 * kDeg, 1e-12);
  EXPECT_NEAR(r.heading_rad, 0.0, 1e-12);
  EXPECT_NEAR(r.inclination_rad, 5 * kDeg, 1e-9);
}

TEST(BroadMetric, CombinedErrorMatchesHandComputation) {
  // q_err = Rz(30°) Rx(20°): w = cos15 cos10, z = sin15 cos10.
  const Quat<double> gt{};
  double g[4], e[4];
  to_array(gt, g);
  to_array(about_z(30 * kDeg) * from_axis_angle(compass::core::Vec3<double>{1, 0, 0}, 20 * kDeg), e);
  const AttitudeError r = attitude_error(e, g);
  EXPECT_NEAR(r.heading_rad, 30 * kDeg, 1e-12);
  EXPECT_NEAR(r.inclination_rad, 20 * kDeg, 1e-12);
  EXPECT_NEAR(r.total_rad, 2 * std::acos(std::cos(15 * kDeg) * std::cos(10 * kDeg)), 1e-12);
  // The sign of a quaternion does not matter.
  for (double& v : e) v = -v;
  EXPECT_NEAR(attitude_error(e, g).total_rad, r.total_rad, 1e-12);
}

TEST(BroadMetric, RmseSkipsRestAndOccludedSamples) {
  ScoreAccumulator acc;
  BroadSample s{};
  s.q_gt[0] = 1.0;
  s.movement = true;
  double e[4];
  to_array(about_z(3 * kDeg), e);
  acc.add(e, s, 3.5 * kDeg);  // within its stated 1-sigma
  to_array(about_z(-4 * kDeg), e);
  acc.add(e, s, 3.5 * kDeg);  // beyond it
  BroadSample rest = s;
  rest.movement = false;
  to_array(about_z(50 * kDeg), e);
  acc.add(e, rest, 90 * kDeg);
  BroadSample occluded = s;
  occluded.q_gt[1] = std::nan("");
  acc.add(e, occluded, 90 * kDeg);
  const TrialScore r = acc.finish();
  EXPECT_EQ(r.samples, 2u);
  EXPECT_NEAR(r.heading_rmse_deg, std::sqrt((9.0 + 16.0) / 2.0), 1e-9);
  EXPECT_NEAR(r.total_rmse_deg, std::sqrt((9.0 + 16.0) / 2.0), 1e-9);
  EXPECT_NEAR(r.inclination_rmse_deg, 0.0, 1e-5);
  EXPECT_DOUBLE_EQ(r.heading_within_1sigma, 0.5);  // the same two samples
}

TEST(BroadLoader, ParsesCountsBadRowsAndNamesTheTrial) {
  const std::string path = ::testing::TempDir() + "/07_tiny_trial.csv";
  {
    std::ofstream f(path);
    f << "t,gx,gy,gz,ax,ay,az,mx,my,mz,qw,qx,qy,qz,movement\n"
      << "0.0,0,0,0,0,0,9.81,0,20,-40,1,0,0,0,0\n"
      << "0.0035,0.1,0,0,0,0,9.81,0,20,-40,nan,nan,nan,nan,1\n"
      << "garbage,row\n"
      << "0.007,0.1,0,0,0,0,9.81,0,20,-40,1,0,0,0,1\n";
  }
  BroadTrial trial;
  std::string error;
  ASSERT_TRUE(load_broad_trial(path, trial, error)) << error;
  EXPECT_EQ(trial.name, "07_tiny_trial");
  EXPECT_EQ(trial.samples.size(), 3u);
  EXPECT_EQ(trial.bad_rows, 1u);
  EXPECT_TRUE(std::isnan(trial.samples[1].q_gt[0]));
  EXPECT_TRUE(trial.samples[2].movement);
  EXPECT_EQ(trial_name_from_path("/a/b/21_undisturbed_fast_combined.csv.gz"), "21_undisturbed_fast_combined");
  EXPECT_FALSE(load_broad_trial(::testing::TempDir() + "/does_not_exist.csv", trial, error));
  EXPECT_NE(error.find("cannot open"), std::string::npos);
  std::remove(path.c_str());
}
