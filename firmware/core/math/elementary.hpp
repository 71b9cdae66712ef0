// sin, cos, exp and expm1 for the estimators. Double forwards to <cmath>. Float is computed
// here: newlib's sinf/cosf carry the Payne-Hanek reduction for arguments up to 1e38 (a 792-byte
// table of 2/pi and ~3.5 KB of code) and expf/expm1f another ~1.5 KB, all linked into the 48 KB
// STM32F103 image for angles that never leave a few turns. Accuracy (tests/core): sin, cos
// within 1.5e-7 absolute for |x| <= 1e5 and within 2 ulp for |x| <= pi/4 (near the zeros of
// larger multiples of pi/2 the relative error grows: the reduction carries pi/2 to 2^-44);
// exp, expm1 within 2 ulp. Beyond |x| = 1e5 sin/cos are only kept bounded and roughly in phase
// (not angles this code produces).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <initializer_list>

namespace compass::core::math {

// Finite (neither NaN nor infinite). Float from its bits: std::isfinite is two library
// comparisons on an FPU-less core, the exponent test one integer AND.
inline bool is_finite(double x) { return std::isfinite(x); }
inline bool is_finite(float x) {
  std::uint32_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  return (bits & 0x7f800000u) != 0x7f800000u;
}

// Magnitude tests and clamps of the per-sample path. On an FPU-less core a float comparison is
// a library call (~30 instructions); against a limit >= 0 the bits of |x| read as an integer
// order as |x| does, so one integer comparison gives the same answer (NaN, above infinity's
// bits, is kept out as the float comparison does). A negative limit takes the comparison.
// Double: the comparisons. The limit is never NaN.
inline bool abs_above(double x, double limit) { return std::fabs(x) > limit; }
inline bool abs_below(double x, double limit) { return std::fabs(x) < limit; }
inline bool positive(double x) { return x > 0.0; }
inline double clamp_abs(double x, double limit) { return x > limit ? limit : (x < -limit ? -limit : x); }
namespace detail {
inline std::uint32_t bits_of(float x) {
  std::uint32_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}
constexpr std::uint32_t kSignBit = 0x80000000u, kInfBits = 0x7f800000u;
}  // namespace detail
inline bool abs_above(float x, float limit) {
  const std::uint32_t l = detail::bits_of(limit);
  if (l & detail::kSignBit) return std::fabs(x) > limit;
  const std::uint32_t a = detail::bits_of(x) & ~detail::kSignBit;
  return a > l && a <= detail::kInfBits;
}
inline bool abs_below(float x, float limit) {
  const std::uint32_t l = detail::bits_of(limit);
  if (l & detail::kSignBit) return std::fabs(x) < limit;
  return (detail::bits_of(x) & ~detail::kSignBit) < l;
}
inline bool positive(float x) {
  const std::uint32_t b = detail::bits_of(x);  // sign clear, not +0, not NaN
  return b != 0 && b <= detail::kInfBits;
}
inline float clamp_abs(float x, float limit) {
  if (!abs_above(x, limit)) return x;  // within, or NaN
  return std::signbit(x) ? -limit : limit;
}

inline double sqrt(double x) { return std::sqrt(x); }
inline double sin(double x) { return std::sin(x); }
inline double cos(double x) { return std::cos(x); }
inline double exp(double x) { return std::exp(x); }
inline double expm1(double x) { return std::expm1(x); }
inline double atan2(double y, double x) { return std::atan2(y, x); }

namespace detail {

// sin(r) and cos(r) for |r| <= pi/4: Taylor series to r^9 and r^10 (truncation < 3e-9, below
// half an ulp of float).
inline float sin_kernel(float r) {
  const float r2 = r * r;
  return r + r * r2 * (-1.0f / 6 + r2 * (1.0f / 120 + r2 * (-1.0f / 5040 + r2 * (1.0f / 362880))));
}
inline float cos_kernel(float r) {
  const float r2 = r * r;
  return 1.0f + r2 * (-0.5f + r2 * (1.0f / 24 + r2 * (-1.0f / 720 + r2 * (1.0f / 40320 + r2 * (-1.0f / 3628800)))));
}

// x = k pi/2 + r with |r| <= pi/4 (about). pi/2 in three parts: the first two have 8
// significant bits, so k h1 and k h2 are exact for |k| < 2^16, and x - k h1 is exact (Sterbenz);
// together the parts carry pi/2 to 2^-44.
inline float reduce_half_pi(float x, int& k) {
  if (!(std::fabs(x) <= 1e5f)) {
    // Beyond the exact reduction (and beyond any angle of this code): keep the phase within the
    // turn approximately; k stays in int range. From 2^23 turns on, the float has no phase left.
    const float turns = x * 0.159154943f;
    x = std::fabs(turns) < 8388608.0f ? (turns - float(int(turns))) * 6.28318531f : 0.0f;
  }
  const float kf = x * 0.636619772f;  // 2/pi
  k = int(kf + (kf >= 0.0f ? 0.5f : -0.5f));
  const float kk = float(k);
  return ((x - kk * 1.5703125f) - kk * 4.825592041015625e-4f) - kk * 1.2675908465e-6f;
}

// e^r - 1 for |r| <= 0.5: nested Taylor series to r^10 (truncation < 3e-10 relative), no
// cancellation for small r.
inline float expm1_kernel(float r) {
  return r * (1.0f + r / 2 * (1.0f + r / 3 * (1.0f + r / 4 * (1.0f + r / 5 * (1.0f + r / 6 *
         (1.0f + r / 7 * (1.0f + r / 8 * (1.0f + r / 9 * (1.0f + r / 10)))))))));
}

// 2^k as a float for -126 <= k <= 127 (built from its bits: no ldexpf/scalbnf).
inline float pow2(int k) {
  const std::uint32_t bits = std::uint32_t(k + 127) << 23;
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

// e^x = 2^k (1 + expm1(r)), x = k ln2 + r, |r| <= ln2/2; returns 1 + expm1(r) and k.
inline float exp_reduced(float x, int& k) {
  const float kf = x * 1.44269504f;  // 1/ln2
  k = int(kf + (kf >= 0.0f ? 0.5f : -0.5f));
  const float kk = float(k);
  // ln2 in two parts, the first with 16 significant bits (k ln2_hi exact for |k| < 256).
  const float r = (x - kk * 0.693145751953125f) - kk * 1.42860682e-6f;
  return 1.0f + expm1_kernel(r);
}

// Square root of a float, correctly rounded (the same bits as IEEE sqrt), in integer
// arithmetic: newlib's sqrtf finds the root one bit per iteration (~300 instructions on the
// Cortex-M3), this takes ~60 with the core's hardware integer division. x = M 2^E with E even
// and M in [2^23, 2^25); the 16-bit root of M 2^7 by two Newton steps, one more step to 24
// bits, then the rounding decided exactly on (2S +- 1)^2 against 4 M 2^23 in 64 bits.
// Zero, subnormals, negatives, infinity and NaN go to std::sqrt (none is a per-sample value).
inline float sqrt_integer(float x) {
  std::uint32_t b;
  std::memcpy(&b, &x, sizeof b);
  const std::uint32_t exp_field = b >> 23;  // sign included: negatives fail the range test
  if (exp_field == 0 || exp_field >= 0xff) return std::sqrt(x);
  int e = int(exp_field) - 127;
  std::uint32_t m = (b & 0x7fffffu) | 0x800000u;
  if (e & 1) {
    m <<= 1;
    --e;
  }
  const std::uint32_t y = m << 7;  // M 2^7 in [2^30, 2^32): sqrt in [2^15, 2^16)
  std::uint32_t s = (y >> 15) / 3u + 22762u;  // chord of sqrt on [1, 4) raised by 0.028: within 3 %
  s = (s + y / s) >> 1;
  s = (s + y / s) >> 1;  // within 1e-7: floor(sqrt(y)) or one off
  if (s > 0xffffu) s = 0xffffu;  // s * s in 32 bits
  while (s * s > y) --s;
  std::uint32_t rem = y - s * s;
  while (rem >= 2u * s + 1u) {
    rem -= 2u * s + 1u;
    ++s;
  }
  // sqrt(y 2^16) = 2^8 sqrt(s^2 + rem) ~ 2^8 s + 2^7 rem / s (rem <= 2s: second-order term < 0.01).
  std::uint32_t root = (s << 8) + (rem << 7) / s;
  const std::uint64_t r4 = std::uint64_t(y) << 18;  // 4 M 2^23
  while (std::uint64_t(2u * root + 1u) * (2u * root + 1u) <= r4) ++root;
  while (std::uint64_t(2u * root - 1u) * (2u * root - 1u) > r4) --root;
  // root in [2^23, 2^24] carries the leading bit into the exponent field (2^24: the next binade).
  const std::uint32_t bits = (std::uint32_t(e / 2 + 126) << 23) + root;
  float r;
  std::memcpy(&r, &bits, sizeof r);
  return r;
}

// 1 / x for a float, correctly rounded (the same bits as the division), in integer arithmetic:
// 2^48 / M for the mantissa M in [2^23, 2^24) by four steps of the core's 32-bit hardware
// division (31, 8, 8 and 1 bits), then rounding to nearest from the last bit and the remainder
// (~40 instructions; libgcc's float division ~120). A tie cannot occur (M would be a power of
// two, whose reciprocal is exact). Zero, subnormals, infinity, NaN and |x| >= 2^126 (a
// subnormal result) go to the division.
inline float reciprocal_integer(float x) {
  std::uint32_t b;
  std::memcpy(&b, &x, sizeof b);
  const std::uint32_t sign = b & 0x80000000u;
  const std::uint32_t exp_field = (b >> 23) & 0xffu;
  if (exp_field == 0 || exp_field >= 253) return 1.0f / x;
  const int e = int(exp_field) - 127;
  const std::uint32_t m = (b & 0x7fffffu) | 0x800000u;
  std::uint32_t bits;
  if (m == 0x800000u) {
    bits = sign | (std::uint32_t(127 - e) << 23);  // a power of two
  } else {
    std::uint32_t q = (1u << 31) / m, r = (1u << 31) - q * m;
    for (int shift : {8, 8, 1}) {
      const std::uint32_t n = r << shift, d = n / m;
      q = (q << shift) | d;
      r = n - d * m;
    }
    // q = floor(2^48 / M) in (2^24, 2^25): 24 bits of the result and one guard bit.
    std::uint32_t mant = q >> 1;
    if ((q & 1u) && (r != 0 || (mant & 1u))) ++mant;
    bits = sign | ((std::uint32_t(125 - e) << 23) + mant);  // mant's leading bit adds 1 to the exponent
  }
  float out;
  std::memcpy(&out, &bits, sizeof out);
  return out;
}

}  // namespace detail

// 1 / x: without an FPU in integer arithmetic (above), with one the division.
inline double reciprocal(double x) { return 1.0 / x; }
inline float reciprocal(float x) {
#if defined(__arm__) && !defined(__ARM_FP)
  return detail::reciprocal_integer(x);
#else
  return 1.0f / x;
#endif
}

// Without an FPU, the integer square root above; with one, the instruction.
inline float sqrt(float x) {
#if defined(__arm__) && !defined(__ARM_FP)
  return detail::sqrt_integer(x);
#else
  return std::sqrt(x);
#endif
}

inline float sin(float x) {
  if (std::fabs(x) <= 0.785398163f) return detail::sin_kernel(x);  // the common case: no reduction
  if (!std::isfinite(x)) return x - x;  // NaN
  int k = 0;
  const float r = detail::reduce_half_pi(x, k);
  switch (k & 3) {
    case 0: return detail::sin_kernel(r);
    case 1: return detail::cos_kernel(r);
    case 2: return -detail::sin_kernel(r);
    default: return -detail::cos_kernel(r);
  }
}

inline float cos(float x) {
  if (std::fabs(x) <= 0.785398163f) return detail::cos_kernel(x);
  if (!std::isfinite(x)) return x - x;
  int k = 0;
  const float r = detail::reduce_half_pi(x, k);
  switch (k & 3) {
    case 0: return detail::cos_kernel(r);
    case 1: return -detail::sin_kernel(r);
    case 2: return -detail::cos_kernel(r);
    default: return detail::sin_kernel(r);
  }
}

inline float exp(float x) {
  if (std::isnan(x)) return x;
  if (x > 88.72f) return HUGE_VALF;  // beyond FLT_MAX = e^88.7228
  if (x < -87.3f) return 0.0f;  // below the smallest normal float
  if (x > -0.5f && x < 0.5f) return 1.0f + detail::expm1_kernel(x);
  int k = 0;
  const float m = detail::exp_reduced(x, k);
  // Scale in two steps so that 2^k never leaves the normal range at the ends.
  return k > 0 ? (m * 2.0f) * detail::pow2(k - 1) : (m * 0.5f) * detail::pow2(k + 1);
}

inline float expm1(float x) {
  if (std::isnan(x)) return x;
  if (x > -0.5f && x < 0.5f) return detail::expm1_kernel(x);
  if (x < -20.0f) return -1.0f;  // e^x below half an ulp of 1
  return math::exp(x) - 1.0f;    // |x| >= 0.5: e^x - 1 has no harmful cancellation
}

// atan2 in float with one division (newlib's atan2f divides three times and links atanf):
// the ratio r = min/max in [0, 1]; above tan(pi/12), atan(r) = pi/6 + atan(u) with
// u = (r sqrt3 - 1) / (r + sqrt3) taken from the two components directly (still one division);
// atan(u) for |u| <= tan(pi/12) as its series to u^13 (truncation < 2e-10). Error within
// 3e-7 rad, 1.25 ulp near pi (tests/core).
inline float atan2(float y, float x) {
  // NaN and infinity from the bits (a float comparison is a library call on the MCU).
  std::uint32_t bx, by;
  std::memcpy(&bx, &x, sizeof bx);
  std::memcpy(&by, &y, sizeof by);
  if ((bx & 0x7fffffffu) > 0x7f800000u || (by & 0x7fffffffu) > 0x7f800000u) return x + y;
  const float ax = std::fabs(x), ay = std::fabs(y);
  const bool steep = ay > ax;  // |angle| beyond pi/4 from the x axis: use the complement
  const float n = steep ? ax : ay, d = steep ? ay : ax;
  float a;
  if (d == 0.0f) {
    a = 0.0f;
  } else if (!is_finite(d)) {
    a = is_finite(n) ? 0.0f : 0.785398163f;
  } else {
    float u, base = 0.0f;
    if (n <= 0.267949192f * d) {
      u = n / d;
    } else {
      u = (n * 1.73205081f - d) / (n + d * 1.73205081f);
      base = 0.523598776f;  // pi/6
    }
    const float u2 = u * u;
    a = base + u * (1.0f + u2 * (-1.0f / 3 + u2 * (1.0f / 5 + u2 * (-1.0f / 7 + u2 * (1.0f / 9 +
            u2 * (-1.0f / 11 + u2 * (1.0f / 13)))))));
  }
  // pi/2 and pi each as a float plus its rounding error (the result near pi keeps its last bit).
  if (steep) a = (1.57079637f - a) - 4.37113883e-8f;
  if (std::signbit(x)) a = (3.14159274f - a) - 8.74227766e-8f;
  return std::signbit(y) ? -a : a;
}

}  // namespace compass::core::math
