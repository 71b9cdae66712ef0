// Mean of a 3-vector over a window that grows with every sample up to a bounded length, after
// which it becomes a first-order average of that length: the rest hold's averages of the
// accelerometer and the field. Increments are summed with compensation, so the float build keeps
// averaging long after 1/n has fallen below one ulp of the mean.
#pragma once

#include "core/estimator.hpp"

namespace compass::core::ahrs {

template <typename T>
class GrowingMean {
 public:
  void restart() {
    n_ = T(0);
    lo_ = Vec3<T>{};
  }
  // One sample; n_max is the longest window in samples (at least 1).
  void add(const Vec3<T>& x, T n_max) {
    n_ = n_ + T(1);
    if (n_ > n_max) n_ = n_max > T(1) ? n_max : T(1);
    const T k = T(1) / n_;
    step(mean_.x, lo_.x, k * (x.x - mean_.x));
    step(mean_.y, lo_.y, k * (x.y - mean_.y));
    step(mean_.z, lo_.z, k * (x.z - mean_.z));
  }
  const Vec3<T>& mean() const { return mean_; }
  T count() const { return n_; }  // samples in the window (0: empty)

 private:
  static void step(T& y, T& lo, T dy) {
    const T inc = dy + lo;
    const T sum = y + inc;
    lo = inc - (sum - y);
    y = sum;
  }
  Vec3<T> mean_{}, lo_{};
  T n_{0};
};

}  // namespace compass::core::ahrs
