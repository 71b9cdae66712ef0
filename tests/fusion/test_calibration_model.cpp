// The calibration's application order and its sanity checks on the matrix and temperature terms.
#include <gtest/gtest.h>

#include <cmath>

#include "bridge/fusion/calibration_model.hpp"

namespace compass::fusion {
namespace {

CalibrationModel example() {
  CalibrationModel c;
  c.acc_bias_m_s2 = {0.1, -0.2, 0.3};
  c.acc_scale = {1.01, 0.99, 1.02};
  c.acc_misalignment = {{{1, 0.004, -0.003}, {0.002, 1, 0.001}, {-0.005, 0.006, 1}}};
  c.acc_bias_tempco_m_s2_per_c = {0.002, -0.001, 0.003};
  c.gyro_bias_rad_s = {0.01, 0.02, -0.03};
  c.gyro_matrix = {{{1.02, 0.01, 0}, {-0.01, 0.98, 0.005}, {0.003, 0, 1.01}}};
  c.gyro_bias_tempco_rad_s_per_c = {0.0005, 0, -0.0002};
  c.reference_temperature_c = 20;
  return c;
}

TEST(CalibrationModel, AccelerometerBiasTempcoScaleThenMisalignment) {
  const CalibrationModel c = example();
  const Vec3d raw{1.0, -2.0, 9.5};
  const double t = 35;  // 15 °C above the reference
  Vec3d s{};
  for (int i = 0; i < 3; ++i)
    s[i] = c.acc_scale[i] * (raw[i] - c.acc_bias_m_s2[i] - c.acc_bias_tempco_m_s2_per_c[i] * 15.0);
  const Vec3d out = apply_acc(c, raw, t);
  for (int r = 0; r < 3; ++r) {
    const double want = c.acc_misalignment[r][0] * s[0] + c.acc_misalignment[r][1] * s[1] + c.acc_misalignment[r][2] * s[2];
    EXPECT_NEAR(out[r], want, 1e-12) << r;
  }
}

TEST(CalibrationModel, UnknownTemperatureMeansTheReferenceTemperature) {
  const CalibrationModel c = example();
  const Vec3d raw{0.3, 0.2, -9.7};
  const Vec3d at_ref = apply_acc(c, raw, c.reference_temperature_c);
  const Vec3d unknown = apply_acc(c, raw);
  const Vec3d hot = apply_acc(c, raw, 60);
  for (int i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(at_ref[i], unknown[i]);
    EXPECT_GT(std::abs(hot[i] - at_ref[i]), 1e-3);
  }
  const Vec3d g_ref = apply_gyro(c, {0.1, 0.2, 0.3}, 20);
  const Vec3d g_unknown = apply_gyro(c, {0.1, 0.2, 0.3});
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(g_ref[i], g_unknown[i]);
}

TEST(CalibrationModel, GyroscopeBiasTempcoThenMatrix) {
  const CalibrationModel c = example();
  const Vec3d raw{0.5, -0.25, 1.0};
  Vec3d d{};
  for (int i = 0; i < 3; ++i) d[i] = raw[i] - c.gyro_bias_rad_s[i] - c.gyro_bias_tempco_rad_s_per_c[i] * 10.0;
  const Vec3d out = apply_gyro(c, raw, 30);
  for (int r = 0; r < 3; ++r)
    EXPECT_NEAR(out[r], c.gyro_matrix[r][0] * d[0] + c.gyro_matrix[r][1] * d[1] + c.gyro_matrix[r][2] * d[2], 1e-12);
}

TEST(CalibrationModel, ExampleIsSaneAndEachBadTermIsNamed) {
  EXPECT_TRUE(sanity_problems(example()).empty());
  auto first_problem = [](const CalibrationModel& c) {
    const auto p = sanity_problems(c);
    return p.empty() ? std::string() : p.front();
  };
  CalibrationModel c = example();
  c.gyro_matrix[0][0] = -1;  // a mirrored axis
  EXPECT_NE(first_problem(c).find("gyroscope scale/misalignment"), std::string::npos);
  c = example();
  c.acc_misalignment[1][2] = 0.3;
  EXPECT_NE(first_problem(c).find("accelerometer misalignment"), std::string::npos);
  c = example();
  c.acc_bias_tempco_m_s2_per_c[2] = 0.5;
  EXPECT_NE(first_problem(c).find("accelerometer bias tempco"), std::string::npos);
  c = example();
  c.gyro_bias_tempco_rad_s_per_c[0] = NAN;
  EXPECT_NE(first_problem(c).find("non-finite"), std::string::npos);
  c = example();
  c.reference_temperature_c = 400;
  EXPECT_NE(first_problem(c).find("reference temperature"), std::string::npos);
}

}  // namespace
}  // namespace compass::fusion
