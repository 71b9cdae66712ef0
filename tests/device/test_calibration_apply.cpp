// The device's float calibration (core/device/calibration_apply.hpp) against the host's double one
// (fusion::apply_*), for a model with every 1.1 term switched on, carried host -> wire -> device by
// calibration_wire and the protocol codec as it is in operation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "bridge/fusion/calibration_model.hpp"
#include "bridge/fusion/calibration_wire.hpp"
#include "core/device/calibration_apply.hpp"
#include "protocol/codec.hpp"

namespace {

using namespace compass;

fusion::CalibrationModel full_model() {
  fusion::CalibrationModel c;
  c.id = 0x00C0FFEE;
  c.mag_hard_iron_ut = {12.5, -7.25, 30.0};
  c.mag_soft_iron = {{{1.02, 0.01, -0.003}, {0.01, 0.98, 0.002}, {-0.003, 0.002, 1.005}}};
  const double a = 0.03;  // rad about z, a board-level mag/IMU misalignment
  c.mag_to_imu = {{{std::cos(a), -std::sin(a), 0}, {std::sin(a), std::cos(a), 0}, {0, 0, 1}}};
  c.gyro_bias_rad_s = {0.012, -0.007, 0.003};
  c.acc_bias_m_s2 = {0.05, -0.12, 0.2};
  c.acc_scale = {1.004, 0.993, 1.011};
  c.acc_misalignment = {{{1.0, -0.0121, 0.0034}, {0.0085, 1.0, -0.0242}, {-0.0109, 0.0127, 1.0}}};
  c.gyro_matrix = {{{1.031, 0.0112, -0.0225}, {-0.0118, 0.987, 0.0133}, {0.0221, -0.0114, 1.009}}};
  c.acc_bias_tempco_m_s2_per_c = {0.0012, -0.0028, 0.0041};
  c.gyro_bias_tempco_rad_s_per_c = {-1.5e-4, 2.5e-4, 4e-5};
  c.reference_temperature_c = 23.5;
  c.fit_residual_ut = 0.4;
  c.coverage = 0.9;
  return c;
}

float rel_tol(double magnitude) { return float(1e-5 * (1.0 + std::abs(magnitude))); }

TEST(CalibrationApply, WireRoundTripKeepsEveryNewField) {
  const fusion::CalibrationModel c = full_model();
  ASSERT_TRUE(fusion::sanity_problems(c).empty());
  const protocol::CalibrationModel w = fusion::to_protocol(c);
  // Through the codec as a SET_CALIBRATION frame, as compassd sends it.
  protocol::Encoder enc;
  std::uint8_t wire[protocol::kMaxWireSize];
  const std::size_t n = enc.encode(protocol::SetCalibration{w}, 0, wire, sizeof wire);
  ASSERT_EQ(n, 212u + protocol::kWireOverhead);
  protocol::Decoder dec;
  protocol::CalibrationModel got{};
  int frames = 0;
  dec.feed(wire, n, [&](const protocol::Message& m) {
    ASSERT_NE(m.get<protocol::SetCalibration>(), nullptr);
    got = m.get<protocol::SetCalibration>()->model;
    ++frames;
  });
  ASSERT_EQ(frames, 1);
  const fusion::CalibrationModel back = fusion::from_protocol(got);
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(back.acc_misalignment[r][k], c.acc_misalignment[r][k], 1e-7) << r << k;
      EXPECT_NEAR(back.gyro_matrix[r][k], c.gyro_matrix[r][k], 1e-7) << r << k;
      EXPECT_NEAR(back.mag_to_imu[r][k], c.mag_to_imu[r][k], 1e-6) << r << k;
    }
    EXPECT_NEAR(back.acc_bias_tempco_m_s2_per_c[r], c.acc_bias_tempco_m_s2_per_c[r], 1e-9);
    EXPECT_NEAR(back.gyro_bias_tempco_rad_s_per_c[r], c.gyro_bias_tempco_rad_s_per_c[r], 1e-10);
    EXPECT_NEAR(back.acc_scale[r], c.acc_scale[r], 1e-7);
  }
  EXPECT_EQ(back.reference_temperature_c, 23.5);
  EXPECT_EQ(back.id, c.id);
  EXPECT_TRUE(fusion::sanity_problems(back).empty());
}

TEST(CalibrationApply, DeviceEqualsHostWithinFloatPrecision) {
  const fusion::CalibrationModel c = full_model();
  const protocol::CalibrationModel w = fusion::to_protocol(c);
  const fusion::CalibrationModel cw = fusion::from_protocol(w);  // the host's copy of what the device has
  const fusion::Vec3d accs[] = {{0.3, -0.2, 9.81}, {-9.7, 0.4, 1.1}, {2.0, 6.5, -7.0}};
  const fusion::Vec3d gyros[] = {{0.01, -0.02, 0.5}, {-3.0, 1.5, 0.2}, {0.0, 0.0, 0.0}};
  const fusion::Vec3d mags[] = {{20.0, 5.0, -40.0}, {-35.0, 12.0, 18.0}, {0.0, -50.0, 3.0}};
  int checked = 0;
  double worst_acc = 0, worst_gyro = 0, worst_mag = 0;
  for (double t : {-10.0, 23.5, 48.25, double(NAN)}) {
    for (int s = 0; s < 3; ++s) {
      const float af[3] = {float(accs[s][0]), float(accs[s][1]), float(accs[s][2])};
      const float gf[3] = {float(gyros[s][0]), float(gyros[s][1]), float(gyros[s][2])};
      const float mf[3] = {float(mags[s][0]), float(mags[s][1]), float(mags[s][2])};
      float ad[3], gd[3], md[3];
      core::device::apply_acc_calibration(w, af, float(t), ad);
      core::device::apply_gyro_calibration(w, gf, float(t), gd);
      core::device::apply_mag_calibration(w, mf, md);
      const fusion::Vec3d ah = fusion::apply_acc(cw, accs[s], t);
      const fusion::Vec3d gh = fusion::apply_gyro(cw, gyros[s], t);
      const fusion::Vec3d mh = fusion::apply_mag(cw, mags[s]);
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(ad[i], ah[i], rel_tol(ah[i])) << "acc t=" << t << " s=" << s << " i=" << i;
        EXPECT_NEAR(gd[i], gh[i], rel_tol(gh[i])) << "gyro t=" << t << " s=" << s << " i=" << i;
        EXPECT_NEAR(md[i], mh[i], 1e-5f * 60) << "mag s=" << s << " i=" << i;
        worst_acc = std::fmax(worst_acc, std::abs(ad[i] - ah[i]));
        worst_gyro = std::fmax(worst_gyro, std::abs(gd[i] - gh[i]));
        worst_mag = std::fmax(worst_mag, std::abs(md[i] - mh[i]));
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 36);
  std::printf("device (float) - host (double): max |d| acc %.2e m/s^2, gyro %.2e rad/s, mag %.2e uT\n", worst_acc,
              worst_gyro, worst_mag);
}

// compassd's sample mapper runs the device's formula in double (RawMag.field_calibrated_ut): it
// equals host fusion's model of the same wire model to double precision, not only float's.
TEST(CalibrationApply, DoubleInstantiationEqualsHostFusion) {
  const protocol::CalibrationModel w = fusion::to_protocol(full_model());
  const fusion::CalibrationModel cw = fusion::from_protocol(w);
  const fusion::Vec3d samples[] = {{20.0, 5.0, -40.0}, {-35.0, 12.0, 18.0}, {0.3, -0.2, 9.81}};
  for (const auto& v : samples) {
    const double in[3] = {v[0], v[1], v[2]};
    double mag[3], acc[3], gyro[3];
    core::device::apply_mag_calibration(w, in, mag);
    core::device::apply_acc_calibration(w, in, 31.0, acc);
    core::device::apply_gyro_calibration(w, in, 31.0, gyro);
    const fusion::Vec3d mh = fusion::apply_mag(cw, v);
    const fusion::Vec3d ah = fusion::apply_acc(cw, v, 31.0);
    const fusion::Vec3d gh = fusion::apply_gyro(cw, v, 31.0);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(mag[i], mh[i], 1e-9) << "mag i=" << i;
      EXPECT_NEAR(acc[i], ah[i], 1e-9) << "acc i=" << i;
      EXPECT_NEAR(gyro[i], gh[i], 1e-9) << "gyro i=" << i;
    }
  }
}

// The terms really act: the same sample at two temperatures, and a model without the 1.1 terms,
// differ by what the tempco and the matrices say (guards against an apply that ignores them).
TEST(CalibrationApply, TempcoAndMatricesChangeTheResult) {
  const protocol::CalibrationModel w = fusion::to_protocol(full_model());
  const float g[3] = {0.1f, 0.2f, 0.3f};
  float at_ref[3], hot[3], unknown[3];
  core::device::apply_gyro_calibration(w, g, 23.5f, at_ref);
  core::device::apply_gyro_calibration(w, g, 33.5f, hot);
  core::device::apply_gyro_calibration(w, g, NAN, unknown);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(unknown[i], at_ref[i]);  // unknown T = at the reference
  // 10 °C hotter: the bias moved by 10·tempco, mapped through M_g.
  for (int r = 0; r < 3; ++r) {
    float want = 0;
    for (int k = 0; k < 3; ++k) want -= w.gyro_matrix[3 * r + k] * 10.f * w.gyro_bias_tempco_rad_s_per_c[k];
    EXPECT_NEAR(hot[r] - at_ref[r], want, 1e-6f);
  }
  protocol::CalibrationModel diagonal = w;
  const protocol::CalibrationModel defaults{};
  for (int i = 0; i < 9; ++i) diagonal.acc_misalignment[i] = defaults.acc_misalignment[i];
  const float a[3] = {0.f, 0.f, 9.81f};
  float full[3], diag[3];
  core::device::apply_acc_calibration(w, a, 23.5f, full);
  core::device::apply_acc_calibration(diagonal, a, 23.5f, diag);
  EXPECT_NEAR(full[0] - diag[0], w.acc_misalignment[1] * diag[1] + w.acc_misalignment[2] * diag[2], 1e-5f);
  EXPECT_GT(std::abs(full[1] - diag[1]), 0.2f);                            // −0.0242 · 9.8
}

}  // namespace
