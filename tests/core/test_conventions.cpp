// Quaternion and frame conventions: scalar first, body -> ENU, heading clockwise from north of +y.
#include <gtest/gtest.h>

#include <cmath>

#include "core/math/vec_quat.hpp"
#include "core/thesis/static_attitude.hpp"

using namespace compass::core;
using namespace compass::core::math;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

void expect_vec(const Vec3<double>& a, const Vec3<double>& b, double tol = 1e-12) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}
}  // namespace

TEST(Conventions, HamiltonProductIsScalarFirst) {
  const Quat<double> i{0, 1, 0, 0}, j{0, 0, 1, 0}, k{0, 0, 0, 1};
  const Quat<double> ij = i * j;  // i j = k
  EXPECT_DOUBLE_EQ(ij.w, k.w);
  EXPECT_DOUBLE_EQ(ij.z, 1.0);
  const Quat<double> ji = j * i;  // j i = -k
  EXPECT_DOUBLE_EQ(ji.z, -1.0);
}

TEST(Conventions, RotationAboutZTurnsXTowardsY) {
  // +90° about the world vertical (counter-clockwise seen from above): east -> north.
  const Quat<double> q = about_z(kPi / 2);
  expect_vec(rotate(q, Vec3<double>{1, 0, 0}), Vec3<double>{0, 1, 0});
  expect_vec(rotate(q, Vec3<double>{0, 1, 0}), Vec3<double>{-1, 0, 0});
}

TEST(Conventions, HeadingIsClockwiseFromNorthOfBodyY) {
  EXPECT_NEAR(heading_rad(Quat<double>{}), 0.0, 1e-12);
  // Turning counter-clockwise by 30° points +y to 330° (west of north).
  EXPECT_NEAR(heading_rad(about_z(30 * kDeg)), 330 * kDeg, 1e-12);
  EXPECT_NEAR(heading_rad(about_z(-90 * kDeg)), 90 * kDeg, 1e-12);
}

TEST(Conventions, RotateMatchesSandwichProduct) {
  const Quat<double> q = normalized(Quat<double>{0.3, -0.5, 0.7, 0.2});
  const Vec3<double> v{0.4, -1.2, 2.5};
  const Quat<double> s = q * Quat<double>{0, v.x, v.y, v.z} * conjugate(q);
  expect_vec(rotate(q, v), Vec3<double>{s.x, s.y, s.z});
  EXPECT_NEAR(s.w, 0.0, 1e-12);
}

TEST(Conventions, RotationVectorComposesBodyRates) {
  // Integrating a body rate about +z for 1 s in small steps equals one exact rotation.
  Quat<double> q{};
  for (int i = 0; i < 1000; ++i) q = normalized(q * from_rotation_vector(Vec3<double>{0, 0, 0.5e-3}));
  const Quat<double> e = about_z(0.5);
  EXPECT_NEAR(q.w, e.w, 1e-12);
  EXPECT_NEAR(q.z, e.z, 1e-12);
  // Body rates compose on the right: pitch up then rotate about the (tilted) body z.
  const Quat<double> pitched = from_axis_angle(Vec3<double>{1, 0, 0}, kPi / 2);
  const Quat<double> then_yaw = pitched * from_rotation_vector(Vec3<double>{0, 0, kPi / 2});
  // Body x after: pitch maps body z to world -y; yaw about body z maps body x to body y -> world z.
  expect_vec(rotate(then_yaw, Vec3<double>{1, 0, 0}), Vec3<double>{0, 0, 1});
}

// The per-sample shortcuts give the exact forms' results: the small-rotation series, the
// Newton renormalisation near unit, and the matrix of a quaternion.
TEST(Conventions, ShortcutsMatchTheExactForms) {
  for (int i = 0; i < 2000; ++i) {
    const double s = 0.3 * (i % 7 - 3) + 1e-3 * i;
    const Vec3<double> rv{1e-4 * i * std::sin(s), 2e-4 * i * std::cos(3 * s), -1e-4 * i};  // up to ~0.5 rad
    const Quat<double> a = from_small_rotation_vector(rv), b = from_rotation_vector(rv);
    EXPECT_NEAR(a.w, b.w, 1e-15);
    EXPECT_NEAR(a.x, b.x, 1e-15);
    EXPECT_NEAR(a.y, b.y, 1e-15);
    EXPECT_NEAR(a.z, b.z, 1e-15);
    const Quat<float> af = from_small_rotation_vector(Vec3<float>{float(rv.x), float(rv.y), float(rv.z)});
    EXPECT_NEAR(af.w, b.w, 2e-7);
    EXPECT_NEAR(af.x, b.x, 2e-7);
    // A product of unit quaternions, slightly off unit: the Newton step normalises it like the
    // division does; far from unit the exact path is taken.
    const Quat<double> q = normalized(Quat<double>{1.0, rv.x, -rv.y, 0.5}) * b;
    for (const double scale : {1.0 + 1e-9, 1.0 - 3e-9, 1.5}) {
      const Quat<double> off{q.w * scale, q.x * scale, q.y * scale, q.z * scale};
      const Quat<double> r = renormalized(off), n = normalized(off);
      EXPECT_NEAR(r.w, n.w, 1e-15);
      EXPECT_NEAR(r.z, n.z, 1e-15);
    }
    double m[9];
    to_matrix(q, m);
    const Vec3<double> v{0.3, -1.2, 2.0}, p = mul(m, v), o = rotate(q, v);
    EXPECT_NEAR(p.x, o.x, 1e-14);
    EXPECT_NEAR(p.y, o.y, 1e-14);
    EXPECT_NEAR(p.z, o.z, 1e-14);
  }
}

TEST(Conventions, WrapPi) {
  EXPECT_NEAR(wrap_pi(3 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(wrap_pi(-3 * kPi / 2), kPi / 2, 1e-12);
  EXPECT_NEAR(wrap_pi(0.25), 0.25, 1e-15);
}

// The static solution and the quaternion convention agree: the quaternion it builds maps the
// measured gravity onto +z and the measured field into the north-up plane.
TEST(StaticAttitude, ReproducesGravityAndNorth) {
  const Vec3<double> field_enu{0, 20, -40};  // north and down, µT
  for (double heading : {0.0, 45.0, 170.0, 271.0}) {
    for (double pitch : {-60.0, 0.0, 30.0}) {
      for (double roll : {-150.0, -20.0, 0.0, 95.0, 179.0}) {
        const thesis::EulerZxy<double> truth{heading * kDeg, pitch * kDeg, roll * kDeg};
        const Quat<double> q = thesis::to_quaternion(truth);
        const Vec3<double> acc = rotate(conjugate(q), Vec3<double>{0, 0, 9.81});
        const Vec3<double> mag = rotate(conjugate(q), field_enu);
        thesis::EulerZxy<double> e;
        ASSERT_TRUE(thesis::static_attitude(acc, mag, e));
        EXPECT_NEAR(e.heading_rad, truth.heading_rad, 1e-9) << heading << " " << pitch << " " << roll;
        EXPECT_NEAR(e.pitch_rad, truth.pitch_rad, 1e-9);
        EXPECT_NEAR(wrap_pi(e.roll_rad - truth.roll_rad), 0.0, 1e-9);
        EXPECT_NEAR(heading_rad(q), heading * kDeg, 1e-9);
      }
    }
  }
}

TEST(StaticAttitude, FlatFacingEastSeesNorthOnItsLeft) {
  // Flat, +y pointing east: north is body -x.
  thesis::EulerZxy<double> e;
  ASSERT_TRUE(thesis::static_attitude(Vec3<double>{0, 0, 9.81}, Vec3<double>{-20, 0, -40}, e));
  EXPECT_NEAR(e.heading_rad, kPi / 2, 1e-12);
  EXPECT_FALSE(thesis::static_attitude(Vec3<double>{0, 0, 0}, Vec3<double>{1, 0, 0}, e));
}
