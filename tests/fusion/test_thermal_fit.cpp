// Temperature calibration: the bias tempcos from soaked rests at several temperatures.
#include "bridge/fusion/thermal_fit.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <string>
#include <vector>

using compass::fusion::CalibrationModel;
using compass::fusion::ThermalFitResult;
using compass::fusion::ThermalFitSettings;
using compass::fusion::ThermalRest;
using compass::fusion::ThermalSample;
using compass::fusion::Vec3d;

namespace {

constexpr double kG = 9.80665;
constexpr double kMg = kG / 1000;
constexpr double kDps = 3.14159265358979323846 / 180;

// A unit with known errors: raw = A f + b + k (T - 25) (+ q (T - 25)^2), gyro = bg + kg (T - 25).
struct Unit {
  Eigen::Matrix3d a;
  Eigen::Vector3d b{0.15, -0.21, 0.09};                      // m/s²
  Eigen::Vector3d k{0.17 * kMg, -0.12 * kMg, 0.19 * kMg};    // m/s²/°C
  Eigen::Vector3d q{0, 0, 0};                                // m/s²/°C²
  Eigen::Vector3d bg{0.25 * kDps, -0.4 * kDps, 0.1 * kDps};  // rad/s
  Eigen::Vector3d kg{0.04 * kDps, -0.03 * kDps, 0.045 * kDps};
  Unit() { a << 1.004, 0.006, -0.004, -0.003, 0.996, 0.005, 0.007, -0.002, 1.006; }
  Vec3d acc(const Eigen::Vector3d& f, double t) const {
    const double d = t - 25;
    const Eigen::Vector3d r = a * f + b + k * d + q * d * d;
    return {r.x(), r.y(), r.z()};
  }
  Vec3d gyro(double t) const {
    const Eigen::Vector3d r = bg + kg * (t - 25);
    return {r.x(), r.y(), r.z()};
  }
};

// Noise-free rests: level and upside down at each temperature.
std::vector<ThermalRest> exact_rests(const Unit& u, const std::vector<double>& temps) {
  std::vector<ThermalRest> out;
  for (double t : temps) {
    for (double sign : {1.0, -1.0}) {
      ThermalRest r;
      r.acc_mean_m_s2 = u.acc({0, 0, sign * kG}, t);
      r.gyro_mean_rad_s = u.gyro(t);
      r.temperature_c = t;
      r.samples = 10000;
      r.duration_s = 50;
      r.known_specific_force_m_s2 = {0, 0, sign * kG};
      r.known = true;
      out.push_back(r);
    }
  }
  return out;
}

// A chamber run as samples at 200 Hz: at each temperature 60 s level, a 4 s flip, 60 s upside
// down, a 4 s flip back, then a 60 s ramp to the next temperature (still, level).
std::vector<ThermalSample> chamber_stream(const Unit& u, const std::vector<double>& temps, double acc_noise,
                                          double gyro_noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> na(0, acc_noise), ng(0, gyro_noise);
  std::vector<ThermalSample> out;
  const double dt = 0.005;
  double time = 0;
  auto add = [&](double seconds, double t0, double t1, double roll0, double roll1) {
    const int n = int(seconds / dt);
    for (int i = 0; i < n; ++i, time += dt) {
      const double f = 0.5 - 0.5 * std::cos(3.14159265358979323846 * double(i) / n);
      const double roll = roll0 + f * (roll1 - roll0);
      const double rate = (roll1 - roll0) * 0.5 * 3.14159265358979323846 *
                          std::sin(3.14159265358979323846 * double(i) / n) / seconds;
      const double t = t0 + f * (t1 - t0);
      ThermalSample s;
      s.time_us = std::uint64_t(time * 1e6);
      const Eigen::Vector3d force(0, kG * std::sin(roll), kG * std::cos(roll));
      s.acc_m_s2 = u.acc(force, t);
      s.gyro_rad_s = u.gyro(t);
      s.gyro_rad_s[0] += rate;
      for (int k = 0; k < 3; ++k) {
        s.acc_m_s2[k] += na(rng);
        s.gyro_rad_s[k] += ng(rng);
      }
      s.temperature_c = std::round(t * 256) / 256;  // the QMI8658C's 1/256 °C resolution
      out.push_back(s);
    }
  };
  const double pi = 3.14159265358979323846;
  for (std::size_t j = 0; j < temps.size(); ++j) {
    add(60, temps[j], temps[j], 0, 0);
    add(4, temps[j], temps[j], 0, pi);
    add(60, temps[j], temps[j], pi, pi);
    add(4, temps[j], temps[j], pi, 0);
    if (j + 1 < temps.size()) add(60, temps[j], temps[j + 1], 0, 0);
  }
  return out;
}

const std::vector<double> kWide{-30, -20, -10, 0, 10, 20, 30, 40, 50};

bool has_reason(const ThermalFitResult& r, const std::string& what) {
  for (const auto& s : r.reasons)
    if (s.find(what) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST(ThermalFit, RecoversTempcosExactlyWithoutNoise) {
  const Unit u;
  ThermalFitSettings s;
  s.reference_temperature_c = 25;
  const ThermalFitResult r = compass::fusion::fit_thermal(exact_rests(u, kWide), s);
  ASSERT_TRUE(r.pass) << (r.reasons.empty() ? "" : r.reasons[0]);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(r.acc[a].tempco_per_c, u.k(a), 1e-12) << a;
    EXPECT_NEAR(r.gyro[a].tempco_per_c, u.kg(a), 1e-12) << a;
    EXPECT_LT(r.acc[a].residual_rms, 1e-12);
    EXPECT_FALSE(r.acc[a].quadratic_warranted);
  }
  EXPECT_EQ(r.quality.rests, 18u);
  EXPECT_EQ(r.quality.orientation_groups, 2u);
  EXPECT_EQ(r.quality.temperature_levels, 9u);
  EXPECT_DOUBLE_EQ(r.quality.span_c, 80);
  // The level group's intercept is the bias plus that orientation's A·g share.
  ASSERT_EQ(r.group_acc_offset_m_s2.size(), 2u);
  const Vec3d level = u.acc({0, 0, kG}, 25);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(r.group_acc_offset_m_s2[0][a], level[a] - (a == 2 ? kG : 0), 1e-12);
}

TEST(ThermalFit, SegmentsAChamberRunAndBoundsTheErrorWithNoise) {
  const Unit u;
  // The QMI8658C's noise at ~224 Hz: 150 µg/√Hz and 15 mdps/√Hz over a 112 Hz band.
  const auto stream = chamber_stream(u, kWide, 150e-6 * kG * std::sqrt(112.0), 0.015 * kDps * std::sqrt(112.0), 7);
  auto rests = compass::fusion::find_thermal_rests(stream);
  ASSERT_EQ(rests.size(), 18u);  // level and upside down at 9 temperatures; flips and ramps cut out
  for (const auto& r : rests) {
    EXPECT_LT(r.temperature_range_c, 0.31);
    EXPECT_GE(r.duration_s, 20);
  }
  compass::fusion::assign_face_gravity(rests);
  for (const auto& r : rests) EXPECT_TRUE(r.known);
  ThermalFitSettings s;
  s.reference_temperature_c = 25;
  const ThermalFitResult r = compass::fusion::fit_thermal(rests, s);
  ASSERT_TRUE(r.pass) << (r.reasons.empty() ? "" : r.reasons[0]);
  for (int a = 0; a < 3; ++a) {
    // Per-rest means carry ~0.02 mg and ~0.002 °/s of noise: the slopes are good to ~1 %.
    EXPECT_NEAR(r.acc[a].tempco_per_c, u.k(a), 0.004 * kMg) << a;
    EXPECT_NEAR(r.gyro[a].tempco_per_c, u.kg(a), 0.0005 * kDps) << a;
    EXPECT_GT(r.acc[a].tempco_se_per_c, 0);
    EXPECT_LT(std::abs(r.acc[a].tempco_per_c - u.k(a)), 5 * r.acc[a].tempco_se_per_c + 1e-9) << a;
    EXPECT_FALSE(r.acc[a].quadratic_warranted) << a;
    EXPECT_FALSE(r.gyro[a].quadratic_warranted) << a;
  }
}

TEST(ThermalFit, FailsWhenTheSpanIsTooSmall) {
  const Unit u;
  const ThermalFitResult r = compass::fusion::fit_thermal(exact_rests(u, {20, 25, 30}));
  EXPECT_FALSE(r.pass);
  EXPECT_TRUE(has_reason(r, "span 10.0 C < 15.0 C"));
}

TEST(ThermalFit, FailsWithTooFewRestsOrLevels) {
  const Unit u;
  auto rests = exact_rests(u, {-20, 40});
  rests.resize(3);
  const ThermalFitResult r = compass::fusion::fit_thermal(rests);
  EXPECT_FALSE(r.pass);
  EXPECT_TRUE(has_reason(r, "too few rests"));
  EXPECT_TRUE(has_reason(r, "too few temperature levels"));
  // One temperature per orientation: the slope cannot be told from the orientation's offset.
  auto split = exact_rests(u, {-20, 40});
  split = {split[0], split[3]};  // level at -20, upside down at 40
  const ThermalFitResult r2 = compass::fusion::fit_thermal(split);
  EXPECT_FALSE(r2.pass);
  EXPECT_TRUE(has_reason(r2, "slope undetermined"));
}

TEST(ThermalFit, UnknownOrientationsAreIgnoredAndCounted) {
  const Unit u;
  auto rests = exact_rests(u, kWide);
  rests[3].known = false;
  const ThermalFitResult r = compass::fusion::fit_thermal(rests);
  EXPECT_TRUE(r.pass);
  EXPECT_EQ(r.quality.rests, 17u);
  EXPECT_EQ(r.quality.rests_ignored, 1u);
  EXPECT_FALSE(r.warnings.empty());
}

TEST(ThermalFit, FlagsAQuadraticTermOnlyWhenTheDataHasOne) {
  Unit u;
  u.q = {0.004 * kMg, 0, 0};  // 0.004 mg/°C²: 6.4 mg of curvature over 80 °C
  auto rests = exact_rests(u, kWide);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 0.02 * kMg);
  for (auto& r : rests)
    for (int a = 0; a < 3; ++a) r.acc_mean_m_s2[a] += n(rng);
  const ThermalFitResult r = compass::fusion::fit_thermal(rests);
  EXPECT_TRUE(r.acc[0].quadratic_warranted);
  EXPECT_NEAR(r.acc[0].quadratic_per_c2, 0.004 * kMg, 0.0005 * kMg);
  EXPECT_FALSE(r.acc[1].quadratic_warranted);
  EXPECT_FALSE(r.acc[2].quadratic_warranted);
  // The linear model leaves the curvature as residual: the quality check says so.
  EXPECT_FALSE(r.pass);
  EXPECT_TRUE(has_reason(r, "accelerometer residual"));
}

TEST(ThermalFit, FittedModelRemovesTheDriftThroughApplyAcc) {
  const Unit u;
  // The rest of the calibration as a six-face fit at 25 °C would give it: bias, scale, matrix.
  CalibrationModel m;
  m.id = 0x1234;
  const Eigen::Matrix3d ainv = u.a.inverse();
  for (int r = 0; r < 3; ++r) {
    m.acc_bias_m_s2[r] = u.b(r);
    m.gyro_bias_rad_s[r] = u.bg(r);
    for (int c = 0; c < 3; ++c) m.acc_misalignment[r][c] = ainv(r, c);
  }
  m.mag_hard_iron_ut = {3, -4, 5};
  const auto stream = chamber_stream(u, kWide, 0.0016 * kG, 0.0025, 11);
  auto rests = compass::fusion::find_thermal_rests(stream);
  compass::fusion::assign_face_gravity(rests);
  ThermalFitSettings s;
  s.reference_temperature_c = 25;
  const ThermalFitResult fit = compass::fusion::fit_thermal(rests, s);
  ASSERT_TRUE(fit.pass);
  const CalibrationModel t = compass::fusion::with_thermal_fit(m, fit);
  EXPECT_NE(t.id, m.id);
  EXPECT_EQ(t.mag_hard_iron_ut, m.mag_hard_iron_ut);  // other fields kept
  EXPECT_EQ(t.acc_bias_m_s2, m.acc_bias_m_s2);
  EXPECT_DOUBLE_EQ(t.reference_temperature_c, 25);
  const Eigen::Vector3d level(0, 0, kG), tilted(3.0, -4.0, std::sqrt(kG * kG - 25));
  for (double temp = -20; temp <= 40; temp += 5) {
    for (const Eigen::Vector3d& f : {level, tilted}) {
      const Vec3d raw = u.acc(f, temp);
      const Vec3d before = compass::fusion::apply_acc(m, raw, temp);
      const Vec3d after = compass::fusion::apply_acc(t, raw, temp);
      double err_before = 0, err_after = 0;
      for (int a = 0; a < 3; ++a) {
        err_before = std::max(err_before, std::abs(before[a] - f(a)));
        err_after = std::max(err_after, std::abs(after[a] - f(a)));
      }
      // 0.02 mg left over -20..40 °C (was up to 9 mg at the ends).
      EXPECT_LT(err_after, 0.02 * kMg) << temp;
      if (std::abs(temp - 25) >= 15) {
        EXPECT_GT(err_before, 1.5 * kMg) << temp;
      }
    }
    const Vec3d g = compass::fusion::apply_gyro(t, u.gyro(temp), temp);
    for (int a = 0; a < 3; ++a) EXPECT_LT(std::abs(g[a]), 0.002 * kDps) << temp;
  }
}

TEST(ThermalFit, EmptyAndBrokenInputFailsClearly) {
  EXPECT_TRUE(compass::fusion::find_thermal_rests({}).empty());
  const ThermalFitResult empty = compass::fusion::fit_thermal({});
  EXPECT_FALSE(empty.pass);
  EXPECT_TRUE(has_reason(empty, "no rest with a known orientation"));
  // A stream without temperature readings has no soaked rests at all.
  const Unit u;
  auto stream = chamber_stream(u, {-20, 40}, 0, 0, 1);
  for (auto& s : stream) s.temperature_c = NAN;
  EXPECT_TRUE(compass::fusion::find_thermal_rests(stream).empty());
  // Non-finite rests are counted and left out, not fitted.
  auto rests = exact_rests(u, kWide);
  rests[0].acc_mean_m_s2[1] = NAN;
  const ThermalFitResult r = compass::fusion::fit_thermal(rests);
  EXPECT_TRUE(r.pass);
  EXPECT_EQ(r.quality.rests_ignored, 1u);
  EXPECT_TRUE(std::isfinite(r.acc[1].tempco_per_c));
}
