// The gyroscope-bias Kalman filter: state b (rad/s, body frame), covariance P (3x3). Measurements
// are y = H b with noise W = diag(w): at rest H = I (the low-passed gyro), in motion H = R (the
// inclination correction seen in the earth frame). Disagreements and the bias are clipped, so
// one bad stretch cannot throw the bias far.
#pragma once

#include <cmath>

#include "core/estimator.hpp"
#include "core/math/elementary.hpp"

namespace compass::core::ahrs {

template <typename T>
class BiasKalman {
 public:
  void reset(T p0) {
    b_ = Vec3<T>{};
    for (int i = 0; i < 9; ++i) p_[i] = (i % 4 == 0) ? p0 : T(0);
  }

  // The bias may wander: grow the covariance by v per update, up to the prior p0.
  void predict(T v, T p0) {
    if (p_[0] < p0) {
      p_[0] += v;
      p_[4] += v;
      p_[8] += v;
    }
  }

  // e = y - H b (disagreement), h row-major 3x3, w the measurement variances.
  // W is diagonal, so the three rows are applied one after the other: in exact arithmetic the
  // same estimate as the joint update, with a scalar S per row instead of a 3x3 S and its
  // inverse (about 150 multiply-adds instead of 300, and P stays symmetric by construction).
  // h == nullptr is H = I (the rest measurement): the same update without the products by 0 and 1.
  void update(T e[3], const T* h, const T w[3], T clip) {
    for (int i = 0; i < 3; ++i) e[i] = clamp(e[i], clip);
    const Vec3<T> b0 = b_;
    for (int i = 0; i < 3; ++i) {
      T ph[3], s, ei;  // P h_i, h_i P h_i + w_i, the row's disagreement with the bias as the rows before moved it
      if (h) {
        const T* hi = h + 3 * i;
        ph[0] = p_[0] * hi[0] + p_[1] * hi[1] + p_[2] * hi[2];
        ph[1] = p_[3] * hi[0] + p_[4] * hi[1] + p_[5] * hi[2];
        ph[2] = p_[6] * hi[0] + p_[7] * hi[1] + p_[8] * hi[2];
        s = hi[0] * ph[0] + hi[1] * ph[1] + hi[2] * ph[2] + w[i];
        // The first row sees the bias unmoved.
        ei = i == 0 ? e[0] : e[i] - (hi[0] * (b_.x - b0.x) + hi[1] * (b_.y - b0.y) + hi[2] * (b_.z - b0.z));
      } else {
        ph[0] = p_[i];
        ph[1] = p_[3 + i];
        ph[2] = p_[6 + i];
        s = p_[4 * i] + w[i];
        const T db[3] = {b_.x - b0.x, b_.y - b0.y, b_.z - b0.z};
        ei = e[i] - db[i];
      }
      if (!math::positive(s)) continue;
      const T inv_s = math::reciprocal(s);
      const T k[3] = {ph[0] * inv_s, ph[1] * inv_s, ph[2] * inv_s};  // K = P h_i / s
      b_.x += k[0] * ei;
      b_.y += k[1] * ei;
      b_.z += k[2] * ei;
      // P -= K (P h_i)^T, symmetric.
      for (int r = 0; r < 3; ++r)
        for (int c = r; c < 3; ++c) p_[3 * c + r] = p_[3 * r + c] -= k[r] * ph[c];
    }
    b_ = Vec3<T>{clamp(b_.x, clip), clamp(b_.y, clip), clamp(b_.z, clip)};
  }

  const Vec3<T>& bias() const { return b_; }
  // sqrt of the largest diagonal element of P.
  T sigma() const {
    T pmax = p_[0];
    if (p_[4] > pmax) pmax = p_[4];
    if (p_[8] > pmax) pmax = p_[8];
    return math::sqrt(pmax > T(0) ? pmax : T(0));
  }

 private:
  static T clamp(T v, T limit) { return math::clamp_abs(v, limit); }

  Vec3<T> b_{};
  T p_[9]{};
};

}  // namespace compass::core::ahrs
