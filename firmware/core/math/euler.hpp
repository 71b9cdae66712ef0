// Roll, pitch and heading from a body -> ENU quaternion (w, x, y, z) in the project's convention
// (body x right, y forward, z up; R = Rz(-heading) Rx(pitch) Ry(roll)), and headings wrapped to
// [0, 360). One place for the device's attitude samples and host fusion alike. Header only, C++17.
#pragma once

#include <cmath>

namespace compass::core::math {

struct EulerDeg {
  double roll_deg;       // about body +y, positive = right side down
  double pitch_deg;      // about body +x, positive = nose up
  double heading_deg;    // clockwise from north to the horizontal projection of +y, [0, 360)
  bool heading_defined;  // false within 1e-6 of |pitch| = 90° (heading then 0)
};

inline double wrap_360(double deg) {
  double d = std::fmod(deg, 360.0);
  if (d < 0) d += 360.0;
  if (d >= 360.0) d -= 360.0;  // fmod of -tiny
  return d;
}

inline EulerDeg euler_from_quaternion(const double q_wxyz[4]) {
  constexpr double kRadToDeg = 57.29577951308232;
  const double w = q_wxyz[0], x = q_wxyz[1], y = q_wxyz[2], z = q_wxyz[3];
  // Rotation matrix body -> ENU, rows = world axes (E, N, U), columns = body axes (x, y, z);
  // only the elements used below.
  const double r01 = 2 * (x * y - w * z);
  const double r11 = 1 - 2 * (x * x + z * z);
  const double r21 = 2 * (y * z + w * x);
  const double r20 = 2 * (x * z - w * y);
  const double r22 = 1 - 2 * (x * x + y * y);
  EulerDeg e{};
  e.pitch_deg = std::asin(std::fmax(-1.0, std::fmin(1.0, r21))) * kRadToDeg;
  e.roll_deg = std::atan2(-r20, r22) * kRadToDeg;
  // Heading of the horizontal projection of body +y (E over N), clockwise from north.
  const double horiz = std::hypot(r01, r11);
  e.heading_defined = horiz > 1e-6;
  e.heading_deg = e.heading_defined ? wrap_360(std::atan2(r01, r11) * kRadToDeg) : 0.0;
  return e;
}

}  // namespace compass::core::math
