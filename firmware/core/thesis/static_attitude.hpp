// The thesis's static attitude: roll and pitch from the accelerometer, heading from the
// tilt-compensated field, in one consistent Z-X-Y order (q = Rz(yaw) Rx(pitch) Ry(roll), body ->
// ENU). Roll uses atan2, so the full ±180° range works (the thesis's atan stopped at ±90°). The
// thesis's printed tilt compensation mixes terms of the Z-Y-X order into this; here the levelled
// field is exactly Rx(pitch) Ry(roll) m.
#pragma once

#include <cmath>

#include "core/estimator.hpp"
#include "core/math/vec_quat.hpp"

namespace compass::core::thesis {

template <typename T>
struct EulerZxy {
  T heading_rad{};  // clockwise from north of body +y, [0, 2pi)
  T pitch_rad{};    // about body x, nose (+y) up positive, [-pi/2, pi/2]
  T roll_rad{};     // about body y, right side (+x) down positive, (-pi, pi]
};

// Returns false (and leaves `out` alone) when acc or mag carry no direction.
template <typename T>
bool static_attitude(const Vec3<T>& acc, const Vec3<T>& mag, EulerZxy<T>& out) {
  constexpr T kPi = T(3.14159265358979323846);
  if (acc.x == T(0) && acc.y == T(0) && acc.z == T(0)) return false;
  // acc = g (-sin(roll) cos(pitch), sin(pitch), cos(roll) cos(pitch)) when still.
  const T roll = math::atan2(-acc.x, acc.z);
  const T pitch = math::atan2(acc.y, std::sqrt(acc.x * acc.x + acc.z * acc.z));
  const T cr = math::cos(roll), sr = math::sin(roll), cp = math::cos(pitch), sp = math::sin(pitch);
  // Levelled field = Rx(pitch) Ry(roll) mag.
  const T mhx = cr * mag.x + sr * mag.z;
  const T mhy = cp * mag.y + sp * (sr * mag.x - cr * mag.z);
  if (mhx == T(0) && mhy == T(0)) return false;
  // The levelled field's azimuth (clockwise from the levelled +y) is minus the heading.
  T heading = -math::atan2(mhx, mhy);
  if (heading < T(0)) heading += 2 * kPi;
  if (heading >= 2 * kPi) heading -= 2 * kPi;
  out = EulerZxy<T>{heading, pitch, roll};
  return true;
}

template <typename T>
Quat<T> to_quaternion(const EulerZxy<T>& e) {
  const Quat<T> qz = math::about_z(-e.heading_rad);
  const Quat<T> qx{math::cos(e.pitch_rad / 2), math::sin(e.pitch_rad / 2), T(0), T(0)};
  const Quat<T> qy{math::cos(e.roll_rad / 2), T(0), math::sin(e.roll_rad / 2), T(0)};
  return math::normalized(math::operator*(math::operator*(qz, qx), qy));
}

}  // namespace compass::core::thesis
