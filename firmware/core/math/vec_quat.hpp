// Small portable vector and quaternion helpers on the estimator's Vec3/Quat (scalar first).
// Convention: q rotates body-frame vectors into the world frame, v_world = q ⊗ v_body ⊗ q*.
#pragma once

#include <cmath>
#include <limits>

#include "core/estimator.hpp"
#include "core/math/elementary.hpp"

namespace compass::core::math {

template <typename T>
constexpr Vec3<T> operator+(const Vec3<T>& a, const Vec3<T>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <typename T>
constexpr Vec3<T> operator-(const Vec3<T>& a, const Vec3<T>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <typename T>
constexpr Vec3<T> operator*(T s, const Vec3<T>& a) {
  return {s * a.x, s * a.y, s * a.z};
}
template <typename T>
constexpr T dot(const Vec3<T>& a, const Vec3<T>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <typename T>
constexpr Vec3<T> cross(const Vec3<T>& a, const Vec3<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <typename T>
T norm(const Vec3<T>& a) {
  return math::sqrt(dot(a, a));
}
template <typename T>
constexpr T square(T v) {
  return v * v;
}

// Hamilton product a ⊗ b.
template <typename T>
constexpr Quat<T> operator*(const Quat<T>& a, const Quat<T>& b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
          a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
template <typename T>
constexpr Quat<T> conjugate(const Quat<T>& q) {
  return {q.w, -q.x, -q.y, -q.z};
}
template <typename T>
Quat<T> normalized(const Quat<T>& q) {
  const T n = math::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  if (!(n > T(0))) return Quat<T>{};
  const T inv = T(1) / n;
  return {q.w * inv, q.x * inv, q.y * inv, q.z * inv};
}
// v' = q ⊗ v ⊗ q* without building the matrix (q must be unit).
template <typename T>
constexpr Vec3<T> rotate(const Quat<T>& q, const Vec3<T>& v) {
  const Vec3<T> u{q.x, q.y, q.z};
  const Vec3<T> t = T(2) * cross(u, v);
  return v + q.w * t + cross(u, t);
}
// Rotation by `angle_rad` about the unit `axis` (right hand).
template <typename T>
Quat<T> from_axis_angle(const Vec3<T>& axis, T angle_rad) {
  const T s = math::sin(angle_rad / 2);
  return {math::cos(angle_rad / 2), s * axis.x, s * axis.y, s * axis.z};
}
// Rotation by the rotation vector `rv` (axis · angle, rad); exact for any angle.
template <typename T>
Quat<T> from_rotation_vector(const Vec3<T>& rv) {
  const T angle = norm(rv);
  if (angle < T(1e-12)) return normalized(Quat<T>{T(1), rv.x / 2, rv.y / 2, rv.z / 2});
  const T s = math::sin(angle / 2) / angle;
  return {math::cos(angle / 2), s * rv.x, s * rv.y, s * rv.z};
}
// The same for the small rotation of one gyroscope sample (|rv| < 0.2 rad): cos(a/2) and
// sin(a/2)/a as series in (a/2)^2, truncated below double's rounding. No square root, division
// or trigonometry, each a long library routine on an FPU-less core; larger angles go the exact way.
template <typename T>
Quat<T> from_small_rotation_vector(const Vec3<T>& rv) {
  const T a2 = dot(rv, rv);
  if (!abs_below(a2, T(0.04))) return from_rotation_vector(rv);
  const T x = T(0.25) * a2;  // (a/2)^2 <= 0.01
  if constexpr (std::numeric_limits<T>::digits <= 24) {
    // Float: the terms in x^3 are below 1.4e-9, under half an ulp of 1 (3e-8).
    const T c = T(1) + x * (T(-1) / T(2) + x * (T(1) / T(24)));
    const T s = T(0.5) * (T(1) + x * (T(-1) / T(6) + x * (T(1) / T(120))));
    return {c, s * rv.x, s * rv.y, s * rv.z};
  } else {
    // The next terms are below 1e-17.
    const T c = T(1) + x * (T(-1) / T(2) + x * (T(1) / T(24) + x * (T(-1) / T(720) +
                x * (T(1) / T(40320) + x * (T(-1) / T(3628800))))));
    const T s = T(0.5) * (T(1) + x * (T(-1) / T(6) + x * (T(1) / T(120) + x * (T(-1) / T(5040) +
                x * (T(1) / T(362880))))));
    return {c, s * rv.x, s * rv.y, s * rv.z};
  }
}
// q / |q| for a q that is unit up to rounding (a product of unit quaternions, a blend of two
// close ones): one Newton step of 1/sqrt from 1, (3 - |q|^2) / 2, which is exact to rounding
// while ||q|^2 - 1| < sqrt(epsilon) (error 3/8 (|q|^2 - 1)^2), instead of a square root and a
// division. Anything farther from unit is normalised exactly.
template <typename T>
Quat<T> renormalized(const Quat<T>& q) {
  const T n2 = q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z;
  const T e = n2 - T(1);
  // |e| < 2^-(digits/2), about sqrt(epsilon): error below 3/8 ulp.
  constexpr T limit = T(1) / T(1ull << (std::numeric_limits<T>::digits / 2));
  if (!abs_below(e, limit)) return normalized(q);
  const T inv = T(1) - T(0.5) * e;
  return {q.w * inv, q.x * inv, q.y * inv, q.z * inv};
}
// Row-major rotation matrix of a unit q (v' = R v): built once, it rotates many vectors by q
// at 9 multiplications each instead of the 18 of rotate().
template <typename T>
void to_matrix(const Quat<T>& q, T (&r)[9]) {
  // The factor 2 taken into one operand of each product (3 additions instead of 9
  // multiplications by 2; doubling is exact, so the bits are those of 2 (a b)).
  const T x2 = q.x + q.x, y2 = q.y + q.y, z2 = q.z + q.z;
  const T xx = q.x * x2, yy = q.y * y2, zz = q.z * z2;
  const T xy = q.x * y2, xz = q.x * z2, yz = q.y * z2;
  const T wx = q.w * x2, wy = q.w * y2, wz = q.w * z2;
  r[0] = T(1) - (yy + zz);
  r[1] = xy - wz;
  r[2] = xz + wy;
  r[3] = xy + wz;
  r[4] = T(1) - (xx + zz);
  r[5] = yz - wx;
  r[6] = xz - wy;
  r[7] = yz + wx;
  r[8] = T(1) - (xx + yy);
}
template <typename T>
constexpr Vec3<T> mul(const T (&r)[9], const Vec3<T>& v) {
  return {r[0] * v.x + r[1] * v.y + r[2] * v.z, r[3] * v.x + r[4] * v.y + r[5] * v.z,
          r[6] * v.x + r[7] * v.y + r[8] * v.z};
}
template <typename T>
Quat<T> about_z(T angle_rad) {
  return {math::cos(angle_rad / 2), T(0), T(0), math::sin(angle_rad / 2)};
}

// Angle wrapped into [-pi, pi).
template <typename T>
T wrap_pi(T angle_rad) {
  constexpr T kPi = T(3.14159265358979323846);
  while (angle_rad >= kPi) angle_rad -= 2 * kPi;
  while (angle_rad < -kPi) angle_rad += 2 * kPi;
  return angle_rad;
}

// Heading of the body's +y axis, clockwise from north (ENU +y), in [0, 2pi).
template <typename T>
T heading_rad(const Quat<T>& q_body_to_enu) {
  constexpr T kPi = T(3.14159265358979323846);
  const Vec3<T> forward = rotate(q_body_to_enu, Vec3<T>{T(0), T(1), T(0)});
  T h = atan2(forward.x, forward.y);
  if (h < T(0)) h += 2 * kPi;
  if (h >= 2 * kPi) h -= 2 * kPi;  // -tiny + 2 pi rounds to 2 pi
  return h;
}

}  // namespace compass::core::math
