// A tiny noise-free motion generator for estimator unit tests: constant body rate from an
// initial attitude, ideal gyro/acc/mag readings, each sensor at its own rate.
#pragma once

#include <cstdint>

#include "core/estimator.hpp"
#include "core/math/vec_quat.hpp"

namespace compass::test {

using compass::core::Quat;
using compass::core::Vec3;

inline constexpr double kDeg = 3.14159265358979323846 / 180.0;  // rad per degree

// A start attitude off every axis, so no test passes by a coincidence of level or north.
inline const Quat<double> kTilted = compass::core::math::normalized(Quat<double>{0.9, 0.2, -0.3, 0.25});

struct SimSettings {
  double imu_rate_hz = 200.0;
  double mag_rate_hz = 50.0;  // the magnetometer may be slower than the IMU
  Vec3<double> gyro_bias_rad_s{};
  Vec3<double> field_enu_ut{0.0, 20.0, -40.0};
  double field_scale = 1.0;  // multiplies the field (a disturbance)
  int mag_delay_samples = 0;  // the field describes the attitude this many IMU samples ago (< 16)
};

template <typename T, typename Estimator>
Quat<double> simulate(Estimator& est, Quat<double>& q_true, const Vec3<double>& body_rate_rad_s, double seconds,
                      const SimSettings& s, double& t_s) {
  using namespace compass::core::math;
  const double dt = 1.0 / s.imu_rate_hz;
  const auto steps = static_cast<long>(seconds * s.imu_rate_hz + 0.5);
  double next_mag = t_s;
  Quat<double> past[16];
  for (auto& p : past) p = q_true;
  for (long i = 0; i < steps; ++i) {
    t_s += dt;
    for (int k = 15; k > 0; --k) past[k] = past[k - 1];
    q_true = normalized(q_true * from_rotation_vector(dt * body_rate_rad_s));
    past[0] = q_true;
    const auto t_us = static_cast<std::uint64_t>(t_s * 1e6 + 0.5);
    compass::core::EstimatorInput<T> in;
    const Vec3<double> g = body_rate_rad_s + s.gyro_bias_rad_s;
    const Vec3<double> a = rotate(conjugate(q_true), Vec3<double>{0, 0, 9.81});
    in.gyro_rad_s = {t_us, {T(g.x), T(g.y), T(g.z)}, true};
    in.acc_m_s2 = {t_us, {T(a.x), T(a.y), T(a.z)}, true};
    if (t_s + 1e-9 >= next_mag) {
      next_mag += 1.0 / s.mag_rate_hz;
      const Vec3<double> m = rotate(conjugate(past[s.mag_delay_samples]), s.field_scale * s.field_enu_ut);
      in.mag_ut = {t_us, {T(m.x), T(m.y), T(m.z)}, true};
    }
    est.update(in);
  }
  const auto q = est.output().q_body_to_enu;
  return Quat<double>{double(q.w), double(q.x), double(q.y), double(q.z)};
}

// Angle of the rotation between two attitudes, rad.
inline double angle_between(const Quat<double>& a, const Quat<double>& b) {
  using namespace compass::core::math;
  const Quat<double> e = a * conjugate(b);
  const double w = e.w < 0 ? -e.w : e.w;
  return 2.0 * std::acos(w > 1.0 ? 1.0 : w);
}

}  // namespace compass::test
