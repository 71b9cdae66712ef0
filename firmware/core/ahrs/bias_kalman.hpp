// The gyroscope-bias Kalman filter: state b (rad/s, body frame), covariance P (3x3). Measurements
// are y = H b with noise W = diag(w): at rest H = I (the low-passed gyro), in motion H = R (the
// inclination correction seen in the earth frame). Disagreements and the bias are clipped, so
// one bad stretch cannot throw the bias far.
#pragma once

#include <cmath>

#include "core/estimator.hpp"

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
  // P is symmetric, so S = H P H^T + W, its inverse and the new P are too (6 elements each,
  // mirrored), and H P = (P H^T)^T is not computed again: ~200 multiply-adds instead of ~300.
  void update(T e[3], const T h[9], const T w[3], T clip) {
    for (int i = 0; i < 3; ++i) e[i] = clamp(e[i], clip);
    // K = P H^T S^-1; b += K e; P -= K (P H^T)^T.
    T pht[9];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        pht[3 * i + j] = p_[3 * i + 0] * h[3 * j + 0] + p_[3 * i + 1] * h[3 * j + 1] + p_[3 * i + 2] * h[3 * j + 2];
    T s[9];
    for (int i = 0; i < 3; ++i)
      for (int j = i; j < 3; ++j)
        s[3 * i + j] = s[3 * j + i] = h[3 * i + 0] * pht[0 + j] + h[3 * i + 1] * pht[3 + j] +
                                      h[3 * i + 2] * pht[6 + j] + (i == j ? w[i] : T(0));
    T si[9];
    if (!invert_symmetric3(s, si)) return;
    T k[9];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        k[3 * i + j] = pht[3 * i + 0] * si[0 + j] + pht[3 * i + 1] * si[3 + j] + pht[3 * i + 2] * si[6 + j];
    b_.x += k[0] * e[0] + k[1] * e[1] + k[2] * e[2];
    b_.y += k[3] * e[0] + k[4] * e[1] + k[5] * e[2];
    b_.z += k[6] * e[0] + k[7] * e[1] + k[8] * e[2];
    for (int i = 0; i < 3; ++i)
      for (int j = i; j < 3; ++j) {
        p_[3 * i + j] -= k[3 * i + 0] * pht[3 * j + 0] + k[3 * i + 1] * pht[3 * j + 1] + k[3 * i + 2] * pht[3 * j + 2];
        p_[3 * j + i] = p_[3 * i + j];
      }
    b_ = Vec3<T>{clamp(b_.x, clip), clamp(b_.y, clip), clamp(b_.z, clip)};
  }

  const Vec3<T>& bias() const { return b_; }
  // sqrt of the largest diagonal element of P.
  T sigma() const {
    T pmax = p_[0];
    if (p_[4] > pmax) pmax = p_[4];
    if (p_[8] > pmax) pmax = p_[8];
    return std::sqrt(pmax > T(0) ? pmax : T(0));
  }

 private:
  static T clamp(T v, T limit) { return v > limit ? limit : (v < -limit ? -limit : v); }

  // Inverse of a symmetric 3x3 matrix (cofactors: 6 distinct of 9).
  static bool invert_symmetric3(const T* m, T* out) {
    const T c00 = m[4] * m[8] - m[5] * m[7];
    const T c01 = m[5] * m[6] - m[3] * m[8];
    const T c02 = m[3] * m[7] - m[4] * m[6];
    const T det = m[0] * c00 + m[1] * c01 + m[2] * c02;
    if (!(std::fabs(det) > T(0))) return false;
    const T id = T(1) / det;
    const T c11 = m[0] * m[8] - m[2] * m[6];
    const T c12 = m[2] * m[3] - m[0] * m[5];
    const T c22 = m[0] * m[4] - m[1] * m[3];
    out[0] = c00 * id;
    out[1] = out[3] = c01 * id;
    out[2] = out[6] = c02 * id;
    out[4] = c11 * id;
    out[5] = out[7] = c12 * id;
    out[8] = c22 * id;
    return true;
  }

  Vec3<T> b_{};
  T p_[9]{};
};

}  // namespace compass::core::ahrs
