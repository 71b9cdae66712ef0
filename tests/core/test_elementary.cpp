// The float sqrt/sin/cos/exp/expm1 of core/math/elementary.hpp (used by the estimators on the MCU in
// place of newlib's) against the double library, over the ranges the estimators use and beyond.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>

#include "core/math/elementary.hpp"

namespace math = compass::core::math;

namespace {

// Error of `got` in units in the last place of the correctly rounded float of `want`.
double ulps(float got, double want) {
  const float w = float(want);
  const double ulp = double(std::nextafter(std::fabs(w), std::numeric_limits<float>::infinity())) - double(std::fabs(w));
  return std::fabs(double(got) - want) / ulp;
}

float from_bits(std::uint32_t b) {
  float f;
  std::memcpy(&f, &b, sizeof f);
  return f;
}

// The integer square root (the MCU's) gives IEEE's bits: every mantissa in an even and an odd
// binade (the two paths), the binades' ends, and the special values.
TEST(Elementary, IntegerSqrtIsCorrectlyRounded) {
  for (std::uint32_t exp_field : {127u, 128u}) {
    for (std::uint32_t m = 0; m < (1u << 23); ++m) {
      const float x = from_bits((exp_field << 23) | m);
      ASSERT_EQ(math::detail::sqrt_integer(x), std::sqrt(x)) << x;
    }
  }
  for (std::uint32_t exp_field = 1; exp_field < 255; ++exp_field) {
    for (std::uint32_t m : {0u, 1u, 0x400000u, 0x7ffffeu, 0x7fffffu}) {
      const float x = from_bits((exp_field << 23) | m);
      ASSERT_EQ(math::detail::sqrt_integer(x), std::sqrt(x)) << x;
    }
  }
  EXPECT_EQ(math::detail::sqrt_integer(0.0f), 0.0f);
  EXPECT_TRUE(std::signbit(math::detail::sqrt_integer(-0.0f)));
  EXPECT_EQ(math::detail::sqrt_integer(1e-40f), std::sqrt(1e-40f));  // subnormal
  EXPECT_TRUE(std::isnan(math::detail::sqrt_integer(-1.0f)));
  EXPECT_TRUE(std::isnan(math::detail::sqrt_integer(std::numeric_limits<float>::quiet_NaN())));
  EXPECT_EQ(math::detail::sqrt_integer(std::numeric_limits<float>::infinity()), std::numeric_limits<float>::infinity());
}

// The integer reciprocal (the MCU's) gives the division's bits: every mantissa in one binade,
// both signs and the binades' ends over the exponent range, and the special values.
TEST(Elementary, IntegerReciprocalIsCorrectlyRounded) {
  for (std::uint32_t m = 0; m < (1u << 23); ++m) {
    const float x = from_bits((127u << 23) | m);
    ASSERT_EQ(math::detail::reciprocal_integer(x), 1.0f / x) << x;
    ASSERT_EQ(math::detail::reciprocal_integer(-x), 1.0f / -x) << x;
  }
  for (std::uint32_t exp_field = 1; exp_field < 255; ++exp_field) {
    for (std::uint32_t m : {0u, 1u, 0x2aaaabu, 0x400000u, 0x7ffffeu, 0x7fffffu}) {
      const float x = from_bits((exp_field << 23) | m);
      ASSERT_EQ(math::detail::reciprocal_integer(x), 1.0f / x) << x;
    }
  }
  EXPECT_EQ(math::detail::reciprocal_integer(0.0f), std::numeric_limits<float>::infinity());
  EXPECT_EQ(math::detail::reciprocal_integer(-0.0f), -std::numeric_limits<float>::infinity());
  EXPECT_EQ(math::detail::reciprocal_integer(1e-40f), 1.0f / 1e-40f);
  EXPECT_EQ(math::detail::reciprocal_integer(std::numeric_limits<float>::infinity()), 0.0f);
  EXPECT_TRUE(std::isnan(math::detail::reciprocal_integer(std::numeric_limits<float>::quiet_NaN())));
}

// The float magnitude tests and clamp from the bits answer as the float comparisons do.
TEST(Elementary, MagnitudeTestsFromBitsMatchTheComparisons) {
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  const float values[] = {0.0f, -0.0f, 1e-40f, -1e-40f, 1e-3f, -1e-3f, 0.5f, -0.5f, 0.49999997f, 0.50000006f,
                          2.0f, -2.0f, 3e38f, -3e38f, inf, -inf, nan, -nan};
  const float limits[] = {0.0f, -0.0f, 1e-40f, 0.5f, 2.0f, 3e38f, inf, -0.5f, -inf};
  for (float x : values) {
    EXPECT_EQ(math::positive(x), x > 0.0f) << x;
    for (float l : limits) {
      EXPECT_EQ(math::abs_above(x, l), std::fabs(x) > l) << x << " " << l;
      EXPECT_EQ(math::abs_below(x, l), std::fabs(x) < l) << x << " " << l;
      if (l >= 0.0f) {
        const float want = x > l ? l : (x < -l ? -l : x);
        const float got = math::clamp_abs(x, l);
        if (std::isnan(want)) {
          EXPECT_TRUE(std::isnan(got)) << x << " " << l;
        } else {
          EXPECT_EQ(got, want) << x << " " << l;
          EXPECT_EQ(std::signbit(got), std::signbit(want)) << x << " " << l;
        }
      }
    }
  }
}

TEST(Elementary, SinCosWithinTwoUlpOnTheKernelRange) {
  for (int i = -200000; i <= 200000; ++i) {
    const float x = float(i) * (0.785398f / 200000.0f);
    ASSERT_LE(ulps(math::sin(x), std::sin(double(x))), 2.0) << x;
    ASSERT_LE(ulps(math::cos(x), std::cos(double(x))), 2.0) << x;
  }
  EXPECT_EQ(math::sin(1e-30f), 1e-30f);
  EXPECT_EQ(math::sin(-0.0f), -0.0f);
}

TEST(Elementary, SinCosAbsoluteErrorOverManyTurns) {
  double worst = 0.0;
  for (int i = 0; i <= 400000; ++i) {
    const float x = -1e5f + float(i) * 0.5f + float(i % 7) * 0.1f;
    if (std::fabs(x) > 1e5f) continue;
    worst = std::fmax(worst, std::fabs(double(math::sin(x)) - std::sin(double(x))));
    worst = std::fmax(worst, std::fabs(double(math::cos(x)) - std::cos(double(x))));
  }
  EXPECT_LT(worst, 1.5e-7);
  // Each quadrant, away from the zeros: relative accuracy.
  for (int i = -40000; i <= 40000; ++i) {
    const float x = float(i) * 0.0005f;  // |x| <= 20 rad
    const double s = std::sin(double(x)), c = std::cos(double(x));
    if (std::fabs(s) > 0.01) {
      ASSERT_LE(ulps(math::sin(x), s), 3.0) << x;
    }
    if (std::fabs(c) > 0.01) {
      ASSERT_LE(ulps(math::cos(x), c), 3.0) << x;
    }
  }
}

TEST(Elementary, ExpAndExpm1WithinTwoUlp) {
  for (int i = 0; i <= 400000; ++i) {
    const float x = -87.0f + float(i) * (175.0f / 400000.0f);
    ASSERT_LE(ulps(math::exp(x), std::exp(double(x))), 2.0) << x;
    ASSERT_LE(ulps(math::expm1(x), std::expm1(double(x))), 2.0) << x;
  }
  for (int i = 1; i <= 100000; ++i) {  // tiny arguments: dt/tau of the filters
    const float x = -float(i) * 1e-7f;
    ASSERT_LE(ulps(math::expm1(x), std::expm1(double(x))), 2.0) << x;
  }
}

TEST(Elementary, EdgeCases) {
  EXPECT_TRUE(std::isnan(math::sin(std::numeric_limits<float>::quiet_NaN())));
  EXPECT_TRUE(std::isnan(math::cos(std::numeric_limits<float>::infinity())));
  EXPECT_TRUE(std::isnan(math::exp(std::numeric_limits<float>::quiet_NaN())));
  EXPECT_TRUE(std::isinf(math::exp(100.0f)));
  EXPECT_EQ(math::exp(-100.0f), 0.0f);
  EXPECT_EQ(math::expm1(-100.0f), -1.0f);
  EXPECT_EQ(math::exp(0.0f), 1.0f);
  for (const float big : {1e6f, -3e7f, 1e20f, -3.4e38f}) {  // no overflow of the quadrant count
    EXPECT_LE(std::fabs(math::sin(big)), 1.0f) << big;
    EXPECT_LE(std::fabs(math::cos(big)), 1.0f) << big;
  }
  EXPECT_GT(math::exp(88.7f), 3.0e38f);
  // The double overloads are the library's.
  EXPECT_EQ(math::sin(0.5), std::sin(0.5));
  EXPECT_EQ(math::expm1(1e-3), std::expm1(1e-3));
}

// Every direction (and the quadrant boundaries) against the double atan2 of the same inputs.
TEST(Elementary, Atan2WithinThreeTenthsOfAMicroradian) {
  double worst = 0.0;
  for (int i = 0; i <= 200000; ++i) {
    const double a = -3.2 + 6.4 * i / 200000.0;
    for (const double r : {1e-3, 1.0, 47.0}) {
      const float y = float(r * std::sin(a)), x = float(r * std::cos(a));
      const double err = std::fabs(double(math::atan2(y, x)) - std::atan2(double(y), double(x)));
      worst = std::fmax(worst, err);
      ASSERT_LE(err, 3e-7) << y << ", " << x;  // 1.25 ulp of a float near pi
    }
  }
  std::printf("atan2 float: worst error %.3g rad\n", worst);
  for (const float y : {0.0f, -0.0f, 1.0f, -1.0f}) {
    for (const float x : {0.0f, -0.0f, 2.0f, -2.0f}) {
      EXPECT_NEAR(math::atan2(y, x), std::atan2(y, x), 2e-7) << y << ", " << x;
      EXPECT_EQ(std::signbit(math::atan2(y, x)), std::signbit(std::atan2(y, x))) << y << ", " << x;
    }
  }
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_NEAR(math::atan2(inf, inf), std::atan2(inf, inf), 2e-7);
  EXPECT_NEAR(math::atan2(-1.0f, -inf), std::atan2(-1.0f, -inf), 2e-7);
  EXPECT_NEAR(math::atan2(inf, -3.0f), std::atan2(inf, -3.0f), 2e-7);
  EXPECT_TRUE(std::isnan(math::atan2(std::numeric_limits<float>::quiet_NaN(), 1.0f)));
  EXPECT_TRUE(std::isnan(math::atan2(1.0f, std::numeric_limits<float>::quiet_NaN())));
}

}  // namespace
