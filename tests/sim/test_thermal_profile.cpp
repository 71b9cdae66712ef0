// The `thermal` chamber profile (temperature calibration run), apart from the test's `tempsweep`.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/motion_profile.hpp"

using namespace compass::sim;

TEST(ThermalProfile, NameRoundTrips) {
  ProfileId id{};
  ASSERT_TRUE(parse_profile("thermal", id));
  EXPECT_EQ(id, ProfileId::kThermal);
  EXPECT_STREQ(profile_name(id), "thermal");
}

TEST(ThermalProfile, HoldsLevelAndUpsideDownAtEachStep) {
  const MotionProfile p(ProfileId::kThermal, 1);
  const double step_s = 90 + 4 + 90 + 4 + 60;
  EXPECT_DOUBLE_EQ(p.cycle_s(), 9 * step_s);
  for (int j = 0; j < 9; ++j) {
    const double t0 = step_s * j, temp = -30.0 + 10.0 * j;
    const MotionState level = p.at(t0 + 45), flipped = p.at(t0 + 94 + 45);
    EXPECT_TRUE(level.holding);
    EXPECT_TRUE(flipped.holding);
    EXPECT_DOUBLE_EQ(level.temperature_c, temp);
    EXPECT_DOUBLE_EQ(flipped.temperature_c, temp);
    // Body z up, then down.
    EXPECT_NEAR(rotate(level.q_body_to_enu, {0, 0, 1}).z, 1.0, 1e-12);
    EXPECT_NEAR(rotate(flipped.q_body_to_enu, {0, 0, 1}).z, -1.0, 1e-12);
    // The flip turns, the ramp does not; the temperature moves only in the ramp.
    EXPECT_GT(norm(p.at(t0 + 92).gyro_rad_s), 0.1);
    EXPECT_DOUBLE_EQ(p.at(t0 + 92).temperature_c, temp);
    if (j < 8) {
      const MotionState ramp = p.at(t0 + 188 + 30);
      EXPECT_DOUBLE_EQ(norm(ramp.gyro_rad_s), 0.0);
      EXPECT_NEAR(ramp.temperature_c, temp + 5.0, 1e-9);
      EXPECT_NEAR(rotate(ramp.q_body_to_enu, {0, 0, 1}).z, 1.0, 1e-12);
    }
  }
}
