// Cross-check of host fusion against the device's own estimate: the rotation angle between the two
// attitudes at (nearly) the same device time, and a warning that is raised only when the angle has
// stayed over the threshold for `hold_s` (one bad sample during a fast turn is not a divergence)
// and cleared as soon as it is back under. Each attitude comes with the declination turned into it
// (0: magnetic ENU); the device's is brought into the host's frame before the two are compared, so
// a site's declination is never mistaken for a divergence.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "bridge/sample_mapper.hpp"
#include "service/config.hpp"

namespace compass::service {

struct CrossCheckState {
  double divergence_deg = std::numeric_limits<double>::quiet_NaN();  // NaN until both sides spoke
  bool warning = false;
  std::uint64_t comparisons = 0;
  std::uint64_t warnings_raised = 0;
};

class CrossCheck {
 public:
  explicit CrossCheck(CrossCheckConfig config = {}) : config_(config) {}

  void on_host(std::uint64_t device_time_us, const double q_wxyz[4], double north_declination_deg = 0.0) {
    for (int i = 0; i < 4; ++i) host_q_[i] = q_wxyz[i];
    host_north_deg_ = north_declination_deg;
    host_time_us_ = device_time_us;
    have_host_ = true;
  }

  // Compares with the newest host attitude if it is within `max_skew_us` of this one.
  void on_device(std::uint64_t device_time_us, const double q_wxyz[4], double north_declination_deg = 0.0) {
    if (!have_host_) return;
    const auto skew = device_time_us > host_time_us_ ? device_time_us - host_time_us_ : host_time_us_ - device_time_us;
    if (skew > kMaxSkewUs) return;
    double q[4];
    bridge::rotate_to_true_north(q_wxyz, host_north_deg_ - north_declination_deg, q);
    double dot = 0.0;
    for (int i = 0; i < 4; ++i) dot += host_q_[i] * q[i];
    dot = std::min(1.0, std::fabs(dot));
    state_.divergence_deg = 2.0 * std::acos(dot) * 180.0 / M_PI;
    ++state_.comparisons;
    if (state_.divergence_deg > config_.threshold_deg) {
      if (!over_) {
        over_ = true;
        over_since_us_ = device_time_us;
      }
      const double held_s = static_cast<double>(device_time_us - over_since_us_) * 1e-6;
      if (!state_.warning && held_s >= config_.hold_s) {
        state_.warning = true;
        ++state_.warnings_raised;
      }
    } else {
      over_ = false;
      state_.warning = false;
    }
  }

  void reset() {
    have_host_ = false;
    over_ = false;
    state_.warning = false;
    state_.divergence_deg = std::numeric_limits<double>::quiet_NaN();
  }
  const CrossCheckState& state() const { return state_; }

 private:
  static constexpr std::uint64_t kMaxSkewUs = 50'000;
  CrossCheckConfig config_;
  CrossCheckState state_;
  double host_q_[4] = {1, 0, 0, 0};
  double host_north_deg_ = 0.0;  // the declination turned into host_q_
  std::uint64_t host_time_us_ = 0;
  bool have_host_ = false;
  bool over_ = false;
  std::uint64_t over_since_us_ = 0;
};

}  // namespace compass::service
