// The AHRS estimator at rest, on noisy sensors: the rest hold (gyroscope not integrated, attitude
// from the growing accelerometer/field average) against the estimator without it, and the cases
// where holding would be wrong: slow rotation, the start of a motion, a magnet, vibration.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "core/ahrs/ahrs.hpp"
#include "sim_motion.hpp"

using namespace compass::core;
using namespace compass::core::math;
using compass::test::angle_between;

namespace {

constexpr double kPi = 3.14159265358979323846;
using compass::test::kDeg;

// Sensor noise near the QMI8658C / QMC5883L figures at 200 Hz (IMU) and 50 Hz (field).
struct Noise {
  double gyro_rad_s = 0.2 * kDeg;  // per sample (15 mdps/sqrt(Hz) over ~100 Hz)
  double acc_m_s2 = 0.02;
  double mag_ut = 0.2;  // the simulator's QMC5883L figure at OSR 512
  double gyro_scale = 1.0;  // gyro reads the true rate times this (a scale-factor error)
};

// The truth moves at body rate rate(t) (rad/s); field(t) is the ENU field the magnetometer sees.
struct Sim {
  Quat<double> q = normalized(Quat<double>{0.95, 0.05, -0.08, 0.28});
  double t = 0;
  Vec3<double> field{0.0, 20.0, -40.0};
  Vec3<double> gyro_bias{0.3 * kDeg, -0.2 * kDeg, 0.1 * kDeg};
  Noise noise;
  std::mt19937 rng{7};

  template <typename T, typename Est, typename Rate, typename Each>
  void run(Est& est, double seconds, Rate rate, Each each) {
    std::normal_distribution<double> n01(0.0, 1.0);
    auto noisy = [&](const Vec3<double>& v, double s) {
      const double a = n01(rng), b = n01(rng), c = n01(rng);
      return Vec3<double>{v.x + s * a, v.y + s * b, v.z + s * c};
    };
    const double dt = 1.0 / 200.0;
    const long steps = long(seconds * 200.0 + 0.5);
    for (long i = 0; i < steps; ++i) {
      const Vec3<double> w = rate(t);
      t += dt;
      q = normalized(q * from_rotation_vector(dt * w));
      const auto t_us = static_cast<std::uint64_t>(t * 1e6 + 0.5);
      EstimatorInput<T> in;
      const Vec3<double> g = noisy(noise.gyro_scale * w + gyro_bias, noise.gyro_rad_s);
      const Vec3<double> a = noisy(rotate(conjugate(q), Vec3<double>{0, 0, 9.81}), noise.acc_m_s2);
      in.gyro_rad_s = {t_us, {T(g.x), T(g.y), T(g.z)}, true};
      in.acc_m_s2 = {t_us, {T(a.x), T(a.y), T(a.z)}, true};
      if (i % 4 == 0) {
        const Vec3<double> m = noisy(rotate(conjugate(q), field), noise.mag_ut);
        in.mag_ut = {t_us, {T(m.x), T(m.y), T(m.z)}, true};
      }
      est.update(in);
      const auto o = est.output().q_body_to_enu;
      each(Quat<double>{double(o.w), double(o.x), double(o.y), double(o.z)});
    }
  }
  template <typename T, typename Est>
  void still(Est& est, double seconds) {
    run<T>(est, seconds, [](double) { return Vec3<double>{}; }, [](const Quat<double>&) {});
  }
};

// Heading, roll, pitch (degrees) of a body->ENU quaternion (heading of +y clockwise from north).
struct Hpr {
  double h, r, p;
};
Hpr hpr(const Quat<double>& q) {
  const Vec3<double> y = rotate(q, Vec3<double>{0, 1, 0});
  const Vec3<double> x = rotate(q, Vec3<double>{1, 0, 0});
  return {std::atan2(y.x, y.y) / kDeg, std::asin(std::clamp(-x.z, -1.0, 1.0)) / kDeg,
          std::asin(std::clamp(y.z, -1.0, 1.0)) / kDeg};
}

// Largest minus smallest of heading/roll/pitch sampled once a second over `seconds` (the thesis's
// stability test).
template <typename T, typename Est>
Hpr jitter_range(Sim& sim, Est& est, double seconds) {
  Hpr lo{1e9, 1e9, 1e9}, hi{-1e9, -1e9, -1e9};
  long n = 0;
  sim.run<T>(est, seconds, [](double) { return Vec3<double>{}; }, [&](const Quat<double>& q) {
    if (n++ % 200 != 0) return;
    const Hpr a = hpr(q);
    lo = {std::min(lo.h, a.h), std::min(lo.r, a.r), std::min(lo.p, a.p)};
    hi = {std::max(hi.h, a.h), std::max(hi.r, a.r), std::max(hi.p, a.p)};
  });
  return {hi.h - lo.h, hi.r - lo.r, hi.p - lo.p};
}

ahrs::AhrsSettings without_hold() {
  ahrs::AhrsSettings s;
  s.rest_hold = false;
  return s;
}

}  // namespace

// The thesis's 60 s test after a warm-up: holding cuts the jitter of every angle several-fold.
TEST(AhrsRest, HoldCutsTheJitter) {
  Sim a, b;
  ahrs::Ahrs<double> held, plain(without_hold());
  a.still<double>(held, 180.0);
  b.still<double>(plain, 180.0);
  EXPECT_TRUE(held.state().rest_hold);
  EXPECT_TRUE(held.output().flags & kFlagAtRest);
  EXPECT_FALSE(plain.state().rest_hold);
  const Hpr rh = jitter_range<double>(a, held, 60.0);
  const Hpr rp = jitter_range<double>(b, plain, 60.0);
  std::printf("jitter range held h %.4f r %.4f p %.4f; plain h %.4f r %.4f p %.4f deg\n", rh.h, rh.r, rh.p, rp.h,
              rp.r, rp.p);
  EXPECT_LT(rh.h, 0.03);  // 0.2 uT on a 20 uT horizontal field at 50 Hz
  EXPECT_LT(rh.r, 0.01);
  EXPECT_LT(rh.p, 0.01);
  EXPECT_LT(rh.h, 0.4 * rp.h);
  EXPECT_LT(rh.r, 0.4 * rp.r);
  EXPECT_LT(rh.p, 0.4 * rp.p);
  EXPECT_LT(angle_between(Quat<double>{held.output().q_body_to_enu}, a.q), 0.05 * kDeg);
}

// A ship turning at 0.5 and 1 deg/s (below the rest detector's 2 deg/s): not held, not learned as
// bias, tracked within 0.3 deg. 0.1 deg/s (below the slow-rotation threshold too): the field's
// departure from its average ends each hold, so the lag stays bounded (and below the estimator's
// without the hold, which learns the turn as bias and lags by tau_mag x rate).
TEST(AhrsRest, SlowRotationIsTracked) {
  for (const double rate_deg_s : {0.1, 0.5, 1.0}) {
    Sim sim, ref;
    ahrs::Ahrs<double> est, plain(without_hold());
    sim.still<double>(est, 60.0);
    ref.still<double>(plain, 60.0);
    double worst_plain = 0;
    ref.run<double>(plain, 60.0, [&](double) { return (rate_deg_s * kDeg) * rotate(conjugate(ref.q), Vec3<double>{0, 0, 1}); },
                    [&](const Quat<double>& q) { if (ref.t > 70.0) worst_plain = std::max(worst_plain, angle_between(q, ref.q)); });
    ASSERT_TRUE(est.state().rest_hold);
    const Vec3<double> bias_before = est.state().gyro_bias_rad_s;
    // About the world vertical, expressed in the body frame.
    double worst = 0;
    long held = 0, n = 0;
    sim.run<double>(est, 60.0, [&](double) { return (rate_deg_s * kDeg) * rotate(conjugate(sim.q), Vec3<double>{0, 0, 1}); },
                    [&](const Quat<double>& q) {
                      if (sim.t > 70.0) worst = std::max(worst, angle_between(q, sim.q));
                      held += est.state().rest_hold;
                      ++n;
                    });
    std::printf("%.1f deg/s: worst error %.3f deg (without the hold %.3f), held %.0f %% of the time\n", rate_deg_s,
                worst / kDeg, worst_plain / kDeg, 100.0 * double(held) / double(n));
    EXPECT_LT(worst, (rate_deg_s < 0.2 ? 1.0 : 0.3) * kDeg) << rate_deg_s;
    EXPECT_LT(worst, worst_plain + 0.05 * kDeg) << rate_deg_s;
    if (rate_deg_s >= 0.5) {
      EXPECT_LT(double(held) / double(n), 0.05) << rate_deg_s;
      EXPECT_FALSE(est.state().at_rest) << "a steady turn is not rest once the bias is known";
      const Vec3<double> db = est.state().gyro_bias_rad_s - bias_before;
      EXPECT_LT(norm(db), 0.05 * kDeg) << "the turn must not be learned as bias";
    }
  }
}

// The first instants of a motion are not lost: the rotation seen while still held is applied when
// the hold ends, so a smooth 30 deg move right after a long rest is tracked as without the hold.
TEST(AhrsRest, MotionAfterRestIsTrackedAtOnce) {
  Sim a, b;
  ahrs::Ahrs<double> held, plain(without_hold());
  a.still<double>(held, 60.0);
  b.still<double>(plain, 60.0);
  ASSERT_TRUE(held.state().rest_hold);
  // 30 deg in 3 s about a tilted body axis, sine-shaped rate (starts from zero: the hardest start).
  const Vec3<double> axis{0.3, -0.5, 0.8};
  const Vec3<double> u = (1.0 / norm(axis)) * axis;
  const double t0 = a.t;
  auto rate = [&](double t) {
    const double s = (t - t0) / 3.0;
    return (s < 0 || s > 1) ? Vec3<double>{} : (30.0 * kDeg * 0.5 * kPi / 3.0 * std::sin(kPi * s)) * u;
  };
  double worst_held = 0, worst_plain = 0, left_at = -1;
  a.run<double>(held, 4.0, rate, [&](const Quat<double>& q) {
    worst_held = std::max(worst_held, angle_between(q, a.q));
    if (left_at < 0 && !held.state().rest_hold) left_at = a.t - t0;
  });
  b.run<double>(plain, 4.0, rate, [&](const Quat<double>& q) { worst_plain = std::max(worst_plain, angle_between(q, b.q)); });
  std::printf("move after rest: worst error held %.3f plain %.3f deg, hold left after %.3f s\n", worst_held / kDeg,
              worst_plain / kDeg, left_at);
  EXPECT_GE(left_at, 0.0);
  EXPECT_LT(left_at, 0.25);
  EXPECT_LT(worst_held, 0.1 * kDeg);
  EXPECT_LT(worst_held, worst_plain + 0.03 * kDeg);
}

// A magnet arriving during a hold: rejected by norm/dip as before, and the heading, no longer
// integrating the gyro, does not move at all while it lasts.
TEST(AhrsRest, MagnetDuringRestIsRejectedAndTheHeadingStays) {
  Sim sim;
  ahrs::Ahrs<double> est;
  sim.still<double>(est, 60.0);
  ASSERT_TRUE(est.state().rest_hold);
  const Hpr before = hpr(Quat<double>{est.output().q_body_to_enu});
  sim.field = {15.0, 25.0, -55.0};  // turns the horizontal field by 31 deg and changes the norm
  sim.still<double>(est, 30.0);
  EXPECT_TRUE(est.state().mag_disturbed);
  EXPECT_TRUE(est.output().flags & kFlagMagDisturbance);
  EXPECT_TRUE(est.state().rest_hold);
  const Hpr during = hpr(Quat<double>{est.output().q_body_to_enu});
  EXPECT_LT(std::fabs(during.h - before.h), 0.05);
  sim.field = {0.0, 20.0, -40.0};
  sim.still<double>(est, 5.0);
  EXPECT_FALSE(est.state().mag_disturbed);
  EXPECT_LT(angle_between(Quat<double>{est.output().q_body_to_enu}, sim.q), 0.05 * kDeg);
}

// Vibration at rest (a 15 Hz, 1 deg/s oscillation: 0.01 deg of real motion): the attitude stays on
// the truth, held or not.
TEST(AhrsRest, VibrationAtRest) {
  Sim sim;
  ahrs::Ahrs<double> est;
  sim.still<double>(est, 60.0);
  double worst = 0;
  sim.run<double>(est, 30.0,
                  [](double t) { return (1.0 * kDeg * std::sin(2 * kPi * 15.0 * t)) * Vec3<double>{0.6, 0.0, 0.8}; },
                  [&](const Quat<double>& q) { worst = std::max(worst, angle_between(q, sim.q)); });
  EXPECT_LT(worst, 0.05 * kDeg);
}

// A 90 deg turn with a 3 % gyro scale error leaves ~2.7 deg of heading error. Rest is declared
// ~3.5 s after an abrupt stop (the detector's 0.5 s low-pass decays below the thresholds, then
// 1.5 s of stillness); from then on the estimate and the field's average are combined by their
// variances (the field's systematic floor, 0.75 deg, does not average out): with a scale-error
// model that matches the gyro, about half the error goes at once, where the tau_mag correction
// alone leaves most of it.
TEST(AhrsRest, ConvergesQuicklyAfterAMove) {
  Sim a, b;
  a.noise.gyro_scale = b.noise.gyro_scale = 1.03;
  ahrs::AhrsSettings matched;
  matched.gyro_scale_error = 0.03f;
  ahrs::AhrsSettings matched_plain = matched;
  matched_plain.rest_hold = false;
  ahrs::Ahrs<double> held(matched), plain(matched_plain);
  a.still<double>(held, 60.0);
  b.still<double>(plain, 60.0);
  const double t0 = a.t;
  auto turn = [&](double t) {
    const double s = (t - t0) / 3.0;
    return (s < 0 || s > 1) ? Vec3<double>{} : (90.0 * kDeg / 3.0) * Vec3<double>{0.0, 0.0, 1.0};
  };
  a.run<double>(held, 8.0, turn, [](const Quat<double>&) {});
  b.run<double>(plain, 8.0, turn, [](const Quat<double>&) {});
  const double e_held = angle_between(Quat<double>{held.output().q_body_to_enu}, a.q) / kDeg;
  const double e_plain = angle_between(Quat<double>{plain.output().q_body_to_enu}, b.q) / kDeg;
  std::printf("5 s after a 90 deg turn with 3 %% scale error: held %.3f plain %.3f deg\n", e_held, e_plain);
  EXPECT_TRUE(held.state().at_rest);
  EXPECT_LT(e_held, 0.6 * e_plain);
  EXPECT_GT(e_plain, 1.0);
}

// The MCU's float build holds like the double one.
TEST(AhrsRest, FloatMatchesDoubleWhileHeld) {
  Sim a, b;
  ahrs::Ahrs<double> d;
  ahrs::Ahrs<float> f;
  a.still<double>(d, 120.0);
  b.still<float>(f, 120.0);
  EXPECT_TRUE(f.state().rest_hold);
  const auto qf = f.output().q_body_to_enu;
  EXPECT_LT(angle_between(Quat<double>{d.output().q_body_to_enu}, Quat<double>{qf.w, qf.x, qf.y, qf.z}), 0.03 * kDeg);
}
