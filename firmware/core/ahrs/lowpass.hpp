// Second-order Butterworth low-pass filter (damping 1/sqrt(2)) for N channels, specified by a time
// constant: cutoff fc = sqrt(2) / (2 pi tau). Discretised exactly (zero-order hold) and written in
// increment form (y += c1 (u - y) + c2 v), so the float build keeps full precision even when the
// cutoff is far below the sample rate (where direct-form biquads lose their coefficients to
// rounding). Until tau has elapsed it outputs the running mean of its input, then starts from that
// mean at rest: no start-up transient from an arbitrary initial state.
#pragma once

#include <cmath>
#include <cstddef>

#include "core/math/elementary.hpp"

namespace compass::core::ahrs {

// The part that does not depend on the channel count: coefficients and the running-mean start.
// One copy of configure() and of the step loop serves every LowPass<T, N> (the MCU image holds
// filters of 2, 3 and 9 channels).
template <typename T>
class LowPassCore {
 public:
  // Coefficients for time constant tau_s at sample period dt_s; keeps the filter state, so it
  // may be called again when the measured sample period changes. tau_s <= 0 disables filtering.
  void configure(T tau_s, T dt_s) {
    tau_s_ = tau_s;
    dt_s_ = dt_s;
    if (!(tau_s > T(0)) || !(dt_s > T(0))) {
      filtering_ = false;
      return;
    }
    filtering_ = true;
    // Continuous system on x = (y, v = y'/w): y' = w v, v' = -w (y - u) - 2 zeta w v, with
    // w = sqrt(2) / tau and zeta = 1/sqrt(2): the poles sigma +- i beta are sigma = -1/tau,
    // beta = 1/tau. Computed in T (float on the MCU: no double library), each coefficient
    // without cancellation so that float keeps its relative precision when dt << tau.
    const T x = dt_s / tau_s;  // beta dt = -sigma dt
    const T e = math::exp(-x);
    const T em1 = math::expm1(-x);  // e - 1
    const T s = math::sin(x);
    const T h = math::sin(x / T(2));
    const T one_minus_c = T(2) * h * h;  // 1 - cos(beta dt)
    // exp(A dt) = e^(sigma dt) [cos(beta dt) I + sin(beta dt)/beta (A - sigma I)],
    // A = [[0, w], [-w, -2 zeta w]]; sin(beta dt)/beta * w = sqrt(2) s.
    const T phi01 = e * T(1.41421356237309504880) * s;
    // 1 - phi00 = 1 - e c + e sigma sb = -(e - 1) + e (1 - c) - e s.
    const T one_minus_phi00 = -em1 + e * one_minus_c - e * s;
    // phi11 - 1 = e (c - s) - 1 = (e - 1) - e (1 - c) - e s.
    const T phi11_minus_1 = em1 - e * one_minus_c - e * s;
    k_yu_ = one_minus_phi00;  // y += k_yu (u - y) + k_yv v
    k_yv_ = phi01;
    k_vu_ = phi01;  // -phi10 = phi01;  v += k_vu (u - y) + (phi11 - 1) v
    k_vv_ = phi11_minus_1;
    k_v_keep_ = T(1) + phi11_minus_1;  // phi11 (rounded: only where the last bits do not matter)
  }

  bool averaging() const { return !averaged_; }
  // Whether increments below one ulp of the output are accumulated (on by default). Off where
  // the output's last bits do not matter: 4 fewer operations per channel and sample.
  void set_compensated(bool on) { uncompensated_ = !on; }

 protected:
  void reset_n(T* y, T* v, T* sum, T* lo, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) y[i] = v[i] = sum[i] = lo[i] = T(0);
    count_ = 0;
    elapsed_s_ = T(0);
    averaged_ = false;
  }

  void step_n(const T* u, T* y, T* v, T* sum, T* lo, std::size_t n) {
    if (!filtering_) {
      for (std::size_t i = 0; i < n; ++i) y[i] = u[i];
      return;
    }
    if (!averaged_) {
      ++count_;
      elapsed_s_ += dt_s_;
      // One division per sample, not one per channel (a division is ~10 multiplications on
      // an FPU-less core).
      const T inv_count = math::reciprocal(T(count_));
      for (std::size_t i = 0; i < n; ++i) {
        sum[i] += u[i];
        y[i] = sum[i] * inv_count;
      }
      if (elapsed_s_ >= tau_s_) {
        averaged_ = true;
        for (std::size_t i = 0; i < n; ++i) v[i] = lo[i] = T(0);
      }
      return;
    }
    if (uncompensated_) {
      // Without the compensated sum: 8 operations per channel instead of 13 (v scaled by phi11
      // directly, not incremented by (phi11 - 1) v).
      for (std::size_t i = 0; i < n; ++i) {
        const T err = u[i] - y[i];
        y[i] += k_yu_ * err + k_yv_ * v[i];
        v[i] = k_vu_ * err + k_v_keep_ * v[i];
      }
      return;
    }
    for (std::size_t i = 0; i < n; ++i) {
      const T err = (u[i] - y[i]) - lo[i];
      const T dy = k_yu_ * err + k_yv_ * v[i];
      v[i] += k_vu_ * err + k_vv_ * v[i];
      // Compensated sum: increments far below one ulp of y accumulate in lo instead of being
      // rounded away (else the float filter stalls short of its input).
      const T inc = dy + lo[i];
      const T total = y[i] + inc;
      lo[i] = inc - (total - y[i]);
      y[i] = total;
    }
  }

  void restart_average_n(const T* y, T* sum, std::size_t n, T samples) {
    count_ = samples > T(1) ? static_cast<unsigned long>(samples) : 1ul;
    elapsed_s_ = T(count_) * dt_s_;
    averaged_ = false;
    for (std::size_t i = 0; i < n; ++i) sum[i] = y[i] * T(count_);
  }

 private:
  T k_yu_{}, k_yv_{}, k_vu_{}, k_vv_{}, k_v_keep_{};
  T tau_s_{0}, dt_s_{0}, elapsed_s_{0};
  unsigned long count_{0};
  // Both false when constructed (averaging, passing through), so that a zeroed object is a valid
  // one: the estimators that hold several filters construct with one memset.
  bool averaged_{false};
  bool filtering_{false};
  bool uncompensated_{false};  // false when zeroed too: compensated by default
};

template <typename T, std::size_t N>
class LowPass : public LowPassCore<T> {
 public:
  void reset() { this->reset_n(y_, v_, sum_, lo_, N); }

  // One input sample; returns the filtered output (also available as value()).
  const T* step(const T* u) {
    this->step_n(u, y_, v_, sum_, lo_, N);
    return y_;
  }

  // Restarts the running mean from y, counted as `samples` samples averaged.
  void restart_average(const T (&y)[N], T samples) {
    for (std::size_t i = 0; i < N; ++i) y_[i] = y[i];
    this->restart_average_n(y_, sum_, N, samples);
  }

  const T* value() const { return y_; }

 private:
  T y_[N]{}, v_[N]{}, sum_[N]{}, lo_[N]{};
};

}  // namespace compass::core::ahrs
