// Measures a sensor's sample period from its timestamps, so filters built on it are right at any
// rate (BROAD 285.7 Hz, the device's IMU 224.2 Hz, its magnetometer 100 Hz or 10 Hz) without
// being told. `changed()` reports when the smoothed period has moved by more than 1 % since the
// coefficients were last computed, so they are recomputed rarely.
// Arithmetic in T only (float on the FPU-less MCU, where every double operation is a library
// call): gaps are clamped in integer microseconds before the conversion.
#pragma once

#include <cstdint>

#include "core/math/elementary.hpp"

namespace compass::core::ahrs {

template <typename T>
class SamplePeriod {
 public:
  // Gaps longer than this are outages, not the sample period.
  static constexpr std::uint32_t kMaxPeriodUs = 500000;

  void reset() { *this = SamplePeriod{}; }

  // Feed the time of a new sample; returns the time since the previous one (s), clamped to
  // [0, 0.5 s], or the current period estimate for the first sample.
  T step(std::uint64_t time_us) {
    T dt = smoothed_s_;
    if (have_last_) {
      const std::uint64_t gap_us = time_us > last_us_ ? time_us - last_us_ : 0;
      const std::uint32_t clamped_us = gap_us < kMaxPeriodUs ? std::uint32_t(gap_us) : kMaxPeriodUs;
      dt = T(clamped_us) * T(1e-6);
      if (clamped_us > 0 && clamped_us < kMaxPeriodUs) {
        if (!have_period_) {
          smoothed_s_ = dt;
          have_period_ = true;
        } else {
          smoothed_s_ += T(0.01) * (dt - smoothed_s_);
        }
      }
    }
    last_us_ = time_us;
    have_last_ = true;
    return dt;
  }

  bool known() const { return have_period_; }
  T period_s() const { return smoothed_s_; }
  // True once when the period has drifted > 1 % from the one the caller last used (or is new).
  bool changed() {
    if (!have_period_) return false;
    // Magnitude tests (the periods are >= 0): integer comparisons on the MCU, not library calls.
    if (math::abs_below(smoothed_s_, used_hi_s_) && math::abs_above(smoothed_s_, used_lo_s_)) return false;
    used_s_ = smoothed_s_;
    // The band is computed here, not per sample (two multiplications saved each call).
    used_hi_s_ = used_s_ * T(1.01);
    used_lo_s_ = used_s_ * T(0.99);
    return true;
  }

 private:
  std::uint64_t last_us_{0};
  T smoothed_s_{T(0.01)};
  T used_s_{T(0)};
  T used_lo_s_{T(0)}, used_hi_s_{T(0)};  // empty band: the first period is new
  bool have_last_{false};
  bool have_period_{false};
};

}  // namespace compass::core::ahrs
