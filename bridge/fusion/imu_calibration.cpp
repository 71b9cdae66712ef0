#include "bridge/fusion/imu_calibration.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace compass::fusion {
namespace {

struct Stats {
  double sum[3]{}, sum2[3]{};
  std::size_t n{0};
  void add(const Vec3d& v) {
    for (int i = 0; i < 3; ++i) {
      sum[i] += v[i];
      sum2[i] += v[i] * v[i];
    }
    ++n;
  }
  double mean(int i) const { return n ? sum[i] / double(n) : 0; }
  double stddev(int i) const {
    if (n < 2) return 0;
    const double m = mean(i);
    return std::sqrt(std::max(0.0, sum2[i] / double(n) - m * m));
  }
};

}  // namespace

double normal_gravity(double latitude_deg, double height_m) {
  const double s2 = std::pow(std::sin(latitude_deg * M_PI / 180.0), 2);
  const double g0 = 9.7803253359 * (1 + 0.00193185265241 * s2) / std::sqrt(1 - 0.00669437999013 * s2);
  return g0 - 3.086e-6 * height_m;
}

std::vector<RestPeriod> find_rest_periods(const std::vector<ImuSample>& x, const RestSettings& s) {
  std::vector<RestPeriod> out;
  if (x.size() < 2) return out;
  // Window length in samples from the median sample interval.
  std::vector<double> dts;
  for (std::size_t i = 1; i < x.size() && i < 2000; ++i) {
    if (x[i].time_us > x[i - 1].time_us) dts.push_back(double(x[i].time_us - x[i - 1].time_us) * 1e-6);
  }
  if (dts.empty()) return out;
  std::nth_element(dts.begin(), dts.begin() + long(dts.size() / 2), dts.end());
  const double dt = dts[dts.size() / 2];
  const std::size_t w = std::max<std::size_t>(4, std::size_t(s.window_s / dt));

  auto window_at_rest = [&](std::size_t b) {
    Stats g, a;
    for (std::size_t i = b; i < b + w; ++i) {
      g.add(x[i].gyro_rad_s);
      a.add(x[i].acc_m_s2);
    }
    for (int i = 0; i < 3; ++i) {
      if (g.stddev(i) > s.max_gyro_std_rad_s || a.stddev(i) > s.max_acc_std_m_s2) return false;
    }
    const double rate = std::sqrt(g.mean(0) * g.mean(0) + g.mean(1) * g.mean(1) + g.mean(2) * g.mean(2));
    if (rate > s.max_gyro_mean_rad_s) return false;
    const double norm = std::sqrt(a.mean(0) * a.mean(0) + a.mean(1) * a.mean(1) + a.mean(2) * a.mean(2));
    return std::abs(norm - s.gravity_m_s2) <= s.gravity_tolerance * s.gravity_m_s2;
  };

  std::size_t b = 0;
  while (b + w <= x.size()) {
    if (!window_at_rest(b)) {
      b += w / 2;
      continue;
    }
    std::size_t e = b + w;
    while (e + w <= x.size() && window_at_rest(e)) e += w;
    RestPeriod r{};
    r.begin = b;
    r.end = e;
    Stats g, a;
    for (std::size_t i = b; i < e; ++i) {
      g.add(x[i].gyro_rad_s);
      a.add(x[i].acc_m_s2);
    }
    for (int i = 0; i < 3; ++i) {
      r.mean_gyro_rad_s[i] = g.mean(i);
      r.mean_acc_m_s2[i] = a.mean(i);
    }
    r.duration_s = double(x[e - 1].time_us - x[b].time_us) * 1e-6 + dt;
    out.push_back(r);
    b = e;
  }
  return out;
}

GyroBiasResult fit_gyro_bias(const std::vector<RestPeriod>& rests, double min_rest_s) {
  GyroBiasResult r{};
  double wsum = 0;
  for (const auto& p : rests) {
    for (int i = 0; i < 3; ++i) r.bias_rad_s[i] += p.mean_gyro_rad_s[i] * p.duration_s;
    wsum += p.duration_s;
  }
  r.periods = rests.size();
  r.rest_s = wsum;
  if (wsum <= 0) {
    r.reasons.push_back("no rest period found: hold the compass still for a few seconds");
    return r;
  }
  for (double& b : r.bias_rad_s) b /= wsum;
  for (const auto& p : rests)
    for (int i = 0; i < 3; ++i)
      r.spread_rad_s = std::max(r.spread_rad_s, std::abs(p.mean_gyro_rad_s[i] - r.bias_rad_s[i]));
  if (wsum < min_rest_s) {
    r.reasons.push_back("only " + std::to_string(wsum) + " s at rest; need " + std::to_string(min_rest_s) + " s");
    return r;
  }
  r.solved = true;
  return r;
}

SixFaceResult fit_six_face(const std::vector<Vec3d>& means, double g) {
  SixFaceResult r{};
  // Per face: sum of the axis value, and count.
  double face_sum[3][2]{}, face_n[3][2]{};
  for (const auto& m : means) {
    for (int i = 0; i < 3; ++i) {
      if (std::abs(m[i]) > 0.8 * g) {
        const int side = m[i] > 0 ? 0 : 1;
        face_sum[i][side] += m[i];
        face_n[i][side] += 1;
      }
    }
  }
  const char* axis = "xyz";
  for (int i = 0; i < 3; ++i)
    for (int side = 0; side < 2; ++side)
      if (face_n[i][side] == 0) r.missing.push_back(std::string(side == 0 ? "+" : "-") + axis[i]);
  if (!r.missing.empty()) {
    std::string f;
    for (const auto& m : r.missing) f += " " + m;
    r.reasons.push_back("faces never seen at rest (axis pointing up):" + f);
    return r;
  }
  for (int i = 0; i < 3; ++i) {
    const double up = face_sum[i][0] / face_n[i][0];
    const double down = face_sum[i][1] / face_n[i][1];
    r.bias_m_s2[i] = (up + down) / 2;
    r.scale[i] = 2 * g / (up - down);
  }
  double ss = 0;
  std::size_t n = 0;
  for (const auto& m : means) {
    double c2 = 0;
    for (int i = 0; i < 3; ++i) c2 += std::pow(r.scale[i] * (m[i] - r.bias_m_s2[i]), 2);
    ss += std::pow(std::sqrt(c2) - g, 2);
    ++n;
  }
  r.residual_m_s2 = n ? std::sqrt(ss / double(n)) : 0;
  r.solved = true;
  return r;
}

SixFaceFullResult fit_six_face_full(const std::vector<RestPeriod>& rests, const SixFaceFullSettings& s) {
  SixFaceFullResult r{};
  const double g = s.gravity_m_s2;
  const char* names[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};
  // 1. Which rests are faces: the raw direction within face_tolerance_deg of ±e_i.
  const double tol = std::sin(s.face_tolerance_deg * M_PI / 180.0);
  std::vector<int> face(rests.size(), -1);
  for (std::size_t k = 0; k < rests.size(); ++k) {
    const Eigen::Vector3d m(rests[k].mean_acc_m_s2[0], rests[k].mean_acc_m_s2[1], rests[k].mean_acc_m_s2[2]);
    const double n = m.norm();
    if (n <= 0) continue;
    int axis = 0;
    m.cwiseAbs().maxCoeff(&axis);
    const double off = std::sqrt(std::max(0.0, n * n - m[axis] * m[axis]));
    if (off <= tol * n) face[k] = 2 * axis + (m[axis] > 0 ? 0 : 1);
  }
  // 2. Per face, keep the rests that agree with its longest rest (the deliberate hold).
  const double spread = std::cos(s.face_spread_deg * M_PI / 180.0);
  for (int f = 0; f < 6; ++f) {
    std::size_t best = rests.size();
    for (std::size_t k = 0; k < rests.size(); ++k)
      if (face[k] == f && (best == rests.size() || rests[k].duration_s > rests[best].duration_s)) best = k;
    if (best == rests.size()) continue;
    const Eigen::Vector3d ref =
        Eigen::Vector3d(rests[best].mean_acc_m_s2[0], rests[best].mean_acc_m_s2[1], rests[best].mean_acc_m_s2[2]).normalized();
    for (std::size_t k = 0; k < rests.size(); ++k) {
      if (face[k] != f) continue;
      const Eigen::Vector3d d =
          Eigen::Vector3d(rests[k].mean_acc_m_s2[0], rests[k].mean_acc_m_s2[1], rests[k].mean_acc_m_s2[2]).normalized();
      if (d.dot(ref) < spread) {
        face[k] = -2;  // near a face, but not the face hold: neither a face nor a check rest
        ++r.dropped_rests;
      } else {
        ++r.face_rests[f];
      }
    }
  }
  for (int f = 0; f < 6; ++f)
    if (r.face_rests[f] == 0) r.missing.emplace_back(names[f]);
  if (!r.missing.empty()) {
    std::string list;
    for (const auto& m : r.missing) list += " " + m;
    r.reasons.push_back("faces never seen at rest (body axis pointing up):" + list +
                        "; hold each axis up and down on a level surface for a few seconds");
    return r;
  }
  // 3. Weighted least squares: row k [g u_k^T, 1] P = m_k^T, P = [C^T; b^T] (4x3).
  std::size_t n_face = 0;
  for (int f : face) n_face += f >= 0 ? 1 : 0;
  Eigen::MatrixXd X(long(n_face), 4);
  Eigen::MatrixXd M(long(n_face), 3);
  long row = 0;
  for (std::size_t k = 0; k < rests.size(); ++k) {
    if (face[k] < 0) continue;
    const double w = std::sqrt(std::max(rests[k].duration_s, 1e-3));
    Eigen::Vector3d u = Eigen::Vector3d::Zero();
    u[face[k] / 2] = face[k] % 2 == 0 ? 1.0 : -1.0;
    X.row(row) << w * g * u.transpose(), w;
    for (int i = 0; i < 3; ++i) M(row, i) = w * rests[k].mean_acc_m_s2[i];
    ++row;
  }
  const Eigen::MatrixXd P = X.colPivHouseholderQr().solve(M);
  const Eigen::Matrix3d C = P.topRows(3).transpose();
  const Eigen::Vector3d b = P.row(3).transpose();
  if (!C.allFinite() || !b.allFinite() || std::abs(C.determinant()) < 0.1) {
    r.reasons.emplace_back("six-face fit degenerate (accelerometer matrix not invertible)");
    return r;
  }
  const Eigen::Matrix3d A = C.inverse();
  for (int j = 0; j < 3; ++j) {
    r.bias_m_s2[j] = b[j];
    r.scale[j] = A(j, j);
    for (int i = 0; i < 3; ++i) {
      r.sensor_matrix[i][j] = C(i, j);
      r.misalignment[i][j] = A(i, j) / A(j, j);
    }
  }
  // 4. Quality: the faces' own misfit and the other rests' |g| as an independent check.
  double ss = 0, wsum = 0, cs = 0;
  for (std::size_t k = 0; k < rests.size(); ++k) {
    const Eigen::Vector3d m(rests[k].mean_acc_m_s2[0], rests[k].mean_acc_m_s2[1], rests[k].mean_acc_m_s2[2]);
    const Eigen::Vector3d cal = A * (m - b);
    if (face[k] >= 0) {
      Eigen::Vector3d u = Eigen::Vector3d::Zero();
      u[face[k] / 2] = face[k] % 2 == 0 ? 1.0 : -1.0;
      ss += (cal - g * u).squaredNorm();
      wsum += 1;
    } else if (face[k] == -1) {
      cs += std::pow(cal.norm() - g, 2);
      ++r.check_rests;
    }
  }
  r.residual_m_s2 = wsum > 0 ? std::sqrt(ss / wsum) : 0;
  r.check_residual_m_s2 = r.check_rests ? std::sqrt(cs / double(r.check_rests)) : 0;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(r.scale[i] - 1) > s.max_scale_error) {
      r.reasons.push_back(std::string("accelerometer scale of ") + "xyz"[i] + " is " + std::to_string(r.scale[i]) +
                          ", beyond 1 +- " + std::to_string(s.max_scale_error) + ": wrong faces or a damaged sensor");
    }
    for (int j = 0; j < 3; ++j) {
      if (i != j && std::abs(r.misalignment[i][j]) > s.max_cross_axis) {
        r.reasons.push_back("accelerometer cross-axis term " + std::to_string(r.misalignment[i][j]) + " at (" +
                            std::to_string(i) + "," + std::to_string(j) + ") beyond " + std::to_string(s.max_cross_axis) +
                            ": a face was not held level or not axis-aligned");
      }
    }
  }
  r.solved = r.reasons.empty();
  return r;
}

}  // namespace compass::fusion
