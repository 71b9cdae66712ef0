// The device applies the protocol 1.1 terms in its own loop: on an ideal unit at rest, a
// SET_CALIBRATION with a tilted accelerometer misalignment, or an accelerometer bias tempco taken
// far from the reference temperature, tilts the device's attitude by what the model says, and the
// same tempco at the reference temperature does not (so the IMU temperature really reaches it).
#include <gtest/gtest.h>

#include <cmath>

#include "device_rig.hpp"

using namespace compass;

namespace {

constexpr double kDeg = 180.0 / sim::kPi;

struct Tilt {
  double inclination_deg{1e9};  // angle between the device's and the true "up" in the body frame
  double imu_temperature_c{NAN};
};

// Boots an ideal unit, sends the model (if any), runs `seconds` at rest and compares the last
// ATTITUDE with the truth.
Tilt run_with(const protocol::CalibrationModel* model, double seconds = 8.0) {
  test::DeviceRig d;
  d.boot();
  if (model) d.send(protocol::SetCalibration{*model});
  d.run_for(seconds);
  Tilt t;
  const protocol::Message* att = nullptr;
  const auto ms = d.take();
  for (const auto& m : ms) {
    if (m.type() == protocol::MessageType::kAttitude) att = &m;
    if (m.type() == protocol::MessageType::kRawImu) t.imu_temperature_c = m.payload.raw_imu.temp_counts / 256.0;
  }
  if (!att) return t;
  const auto& qc = att->payload.attitude.q_counts;
  const sim::Q4 q_est = sim::normalized({qc[0] / 16384.0, qc[1] / 16384.0, qc[2] / 16384.0, qc[3] / 16384.0});
  const sim::Q4 q_true = d.rig.hw.world().at(seconds).q_body_to_enu;
  const sim::V3 up_est = sim::rotate_inverse(q_est, {0, 0, 1}), up_true = sim::rotate_inverse(q_true, {0, 0, 1});
  t.inclination_deg = std::acos(std::fmin(1.0, sim::dot(up_est, up_true))) * kDeg;
  return t;
}

protocol::CalibrationModel identity_model() {
  protocol::CalibrationModel c{};
  c.calibration_id = 7;
  return c;
}

// The IMU temperature the device reads on this unit (from its RAW_IMU frames).
double unit_temperature_c() {
  const Tilt t = run_with(nullptr, 1.0);
  EXPECT_TRUE(std::isfinite(t.imu_temperature_c));
  return t.imu_temperature_c;
}

}  // namespace

TEST(DeviceAppliesModel, IdentityModelLeavesTheTiltAlone) {
  const protocol::CalibrationModel c = identity_model();
  const Tilt t = run_with(&c);
  std::printf("identity model: inclination error %.3f deg at IMU %.2f C\n", t.inclination_deg, t.imu_temperature_c);
  EXPECT_LT(t.inclination_deg, 0.3);
}

TEST(DeviceAppliesModel, AccelerometerMisalignmentTiltsTheAttitude) {
  protocol::CalibrationModel c = identity_model();
  const double a = 4.0 / kDeg;  // a 4° rotation about the body y axis, within the 0.1 validation limit
  c.acc_misalignment[0] = float(std::cos(a));
  c.acc_misalignment[2] = float(std::sin(a));
  c.acc_misalignment[6] = float(-std::sin(a));
  c.acc_misalignment[8] = float(std::cos(a));
  const Tilt t = run_with(&c);
  std::printf("4 deg accelerometer misalignment: inclination error %.3f deg\n", t.inclination_deg);
  EXPECT_NEAR(t.inclination_deg, 4.0, 0.3);
}

TEST(DeviceAppliesModel, AccelerometerTempcoActsAtTheImuTemperature) {
  const double t_imu = unit_temperature_c();
  protocol::CalibrationModel c = identity_model();
  c.acc_bias_tempco_m_s2_per_c[0] = 0.04f;  // m/s²/°C
  // 20 °C from the reference: the model subtracts a 0.8 m/s² bias on x the unit does not have.
  c.reference_temperature_c = float(t_imu - 20.0);
  const Tilt off = run_with(&c);
  const double want = std::atan2(0.8, 9.80665) * kDeg;  // 4.66°
  std::printf("acc tempco 0.04 m/s2/C, 20 C off the reference: inclination error %.3f deg (model %.3f)\n",
              off.inclination_deg, want);
  EXPECT_NEAR(off.inclination_deg, want, 0.3);
  c.reference_temperature_c = float(t_imu);  // at the reference: nothing to subtract
  const Tilt at_ref = run_with(&c);
  EXPECT_LT(at_ref.inclination_deg, 0.3);
}

// The device's own gyro-bias run at a temperature off the model's reference stores the bias at the
// reference: mean at rest − tempco · (T − reference). The ideal unit's gyroscope has no bias.
TEST(DeviceAppliesModel, GyroBiasRunRefersTheBiasToTheReferenceTemperature) {
  const double t_imu = unit_temperature_c();
  protocol::CalibrationModel c = identity_model();
  c.gyro_bias_tempco_rad_s_per_c[2] = 0.005f;  // rad/s/°C
  c.reference_temperature_c = float(t_imu - 10.0);
  test::DeviceRig d;
  d.boot();
  d.send(protocol::SetCalibration{c});
  d.run_for(0.5);
  d.send(protocol::StartCalibration{protocol::CalibrationKind::kGyroBias, 2});
  d.run_for(3.0);
  const protocol::CalibrationModel* got = nullptr;
  const auto ms = d.take();
  for (const auto& m : ms)
    if (m.type() == protocol::MessageType::kCalibration) got = &m.payload.calibration.model;
  ASSERT_NE(got, nullptr);
  EXPECT_NE(got->calibration_id, c.calibration_id);  // a new model from the run
  EXPECT_NEAR(got->gyro_bias_rad_s[2], -0.05, 0.002);
  EXPECT_NEAR(got->gyro_bias_rad_s[0], 0.0, 0.002);
  EXPECT_EQ(got->gyro_bias_tempco_rad_s_per_c[2], 0.005f);  // the rest of the model is kept
}
