// Cross-check (angle, warning only after hold_s, cleared at once) and the mounting rotation
// (a compass mounted exactly as its attitude says leaves the vehicle level and facing north).
#include <gtest/gtest.h>

#include <cmath>

#include "bridge/sample_mapper.hpp"
#include "service/cross_check.hpp"
#include "service/mounting.hpp"

using namespace compass::service;

namespace {
// Rz(−heading) Rx(pitch) Ry(roll), the attitude convention.
void attitude(double heading_deg, double pitch_deg, double roll_deg, double q[4]) {
  const double d = M_PI / 180.0;
  const double z[4] = {std::cos(-heading_deg * d / 2), 0, 0, std::sin(-heading_deg * d / 2)};
  const double x[4] = {std::cos(pitch_deg * d / 2), std::sin(pitch_deg * d / 2), 0, 0};
  const double y[4] = {std::cos(roll_deg * d / 2), 0, std::sin(roll_deg * d / 2), 0};
  auto mul = [](const double a[4], const double b[4], double o[4]) {
    o[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
    o[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
    o[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
    o[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
  };
  double t[4];
  mul(z, x, t);
  mul(t, y, q);
}
}  // namespace

TEST(CrossCheck, AngleAndHeldWarning) {
  CrossCheckConfig cfg;
  cfg.threshold_deg = 5.0;
  cfg.hold_s = 1.0;
  CrossCheck cc(cfg);
  double host[4], dev[4];
  attitude(10, 0, 0, host);
  attitude(13, 0, 0, dev);
  cc.on_device(0, dev);
  EXPECT_TRUE(std::isnan(cc.state().divergence_deg)) << "no host attitude yet";
  cc.on_host(0, host);
  cc.on_device(1000, dev);
  EXPECT_NEAR(cc.state().divergence_deg, 3.0, 1e-9);
  EXPECT_FALSE(cc.state().warning);
  attitude(30, 0, 0, dev);  // 20° off
  for (std::uint64_t t = 10'000; t < 900'000; t += 10'000) {
    cc.on_host(t, host);
    cc.on_device(t, dev);
    EXPECT_FALSE(cc.state().warning) << "raised before hold_s at t=" << t;
  }
  for (std::uint64_t t = 900'000; t <= 1'100'000; t += 10'000) {
    cc.on_host(t, host);
    cc.on_device(t, dev);
  }
  EXPECT_TRUE(cc.state().warning);
  EXPECT_NEAR(cc.state().divergence_deg, 20.0, 1e-9);
  attitude(11, 0, 0, dev);
  cc.on_host(1'200'000, host);
  cc.on_device(1'200'000, dev);
  EXPECT_FALSE(cc.state().warning) << "cleared as soon as it is back under";
  EXPECT_EQ(cc.state().warnings_raised, 1u);
  // Too far apart in device time: not compared.
  const auto n = cc.state().comparisons;
  cc.on_device(2'000'000, dev);
  EXPECT_EQ(cc.state().comparisons, n);
}

// Each side says which declination is turned into its quaternion: a host at true north and a
// device at magnetic north that point the same way do not diverge; a real difference still shows.
// (Tolerances of 1e-4°: acos near 1 leaves a few µdeg of rounding.)
TEST(CrossCheck, ComparesInOneFrameWhateverDeclinationEachSideCarries) {
  CrossCheck cc;
  double host_true[4], dev_magnetic[4], dev_true[4];
  attitude(60 + 20, 5, -3, host_true);  // magnetic heading 60°, declination +20°
  attitude(60, 5, -3, dev_magnetic);
  cc.on_host(0, host_true, 20.0);
  cc.on_device(0, dev_magnetic, 0.0);
  EXPECT_NEAR(cc.state().divergence_deg, 0.0, 1e-4);
  attitude(80, 5, -3, dev_true);
  cc.on_device(10, dev_true, 20.0);
  EXPECT_NEAR(cc.state().divergence_deg, 0.0, 1e-4);
  attitude(60 + 7, 5, -3, dev_magnetic);  // the device 7° off
  cc.on_device(20, dev_magnetic, 0.0);
  EXPECT_NEAR(cc.state().divergence_deg, 7.0, 1e-4);
  cc.on_device(30, dev_magnetic, 20.0);  // said to be true north: then it is 13° off the other way
  EXPECT_NEAR(cc.state().divergence_deg, 13.0, 1e-4);
}

TEST(Mounting, CompassMountedAsItsAttitudeSaysGivesALevelVehicleFacingNorth) {
  for (const auto& [yaw, pitch, roll] : {std::tuple{90.0, 0.0, 0.0}, {0.0, 20.0, 0.0}, {0.0, 0.0, -30.0}, {45.0, 10.0, 5.0}}) {
    Mounting m;
    m.yaw_deg = yaw;
    m.pitch_deg = pitch;
    m.roll_deg = roll;
    MountingRotation r(m);
    double q[4];
    attitude(yaw, pitch, roll, q);
    r.rotate_attitude(q);
    const auto e = compass::bridge::euler_from_quaternion(q);
    EXPECT_NEAR(std::fmod(e.heading_deg + 180.0, 360.0) - 180.0, 0.0, 1e-6) << yaw << " " << pitch << " " << roll;
    EXPECT_NEAR(e.pitch_deg, 0.0, 1e-6);
    EXPECT_NEAR(e.roll_deg, 0.0, 1e-6);
  }
  // A compass turned 90° clockwise on the vehicle: its +y (forward) points to the vehicle's right,
  // so a vector along compass +y is along vehicle +x.
  Mounting m;
  m.yaw_deg = 90;
  MountingRotation r(m);
  double v[3] = {0, 1, 0};
  r.rotate_vector(v);
  EXPECT_NEAR(v[0], 1.0, 1e-12);
  EXPECT_NEAR(v[1], 0.0, 1e-12);
}
