#include "bridge/fusion/gyro_matrix_fit.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace compass::fusion {
namespace {

constexpr double kRadToDeg = 57.29577951308232;

Eigen::Vector3d ev(const Vec3d& v) { return {v[0], v[1], v[2]}; }

Eigen::Matrix3d em(const Mat3d& m) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m[i][j];
  return r;
}

// One move: the measured rotation from body at rest a to body at rest b, and the bias-corrected
// raw rates (trapezoid of neighbouring samples) with their intervals.
struct Move {
  Eigen::Quaterniond measured;  // R_a^T R_b
  std::vector<Eigen::Vector3d> rate_dt;  // (raw - bias) * dt, rad
};

Eigen::Quaterniond integrate(const Move& m, const Eigen::Matrix3d& G) {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  for (const auto& w : m.rate_dt) {
    const Eigen::Vector3d phi = G * w;
    const double a = phi.norm();
    if (a < 1e-15) continue;
    q = q * Eigen::Quaterniond(Eigen::AngleAxisd(a, phi / a));
  }
  return q.normalized();
}

Eigen::Vector3d misfit(const Move& m, const Eigen::Matrix3d& G) {
  const Eigen::AngleAxisd e(m.measured.conjugate() * integrate(m, G));
  double angle = e.angle();
  if (angle > M_PI) angle -= 2 * M_PI;
  return angle * e.axis();
}

Eigen::Matrix3d unpack(const Eigen::Matrix<double, 9, 1>& p) {
  Eigen::Matrix3d G;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) G(i, j) = p[3 * i + j];
  return G;
}

Eigen::VectorXd residuals(const std::vector<Move>& moves, const std::vector<bool>& use, const Eigen::Matrix3d& G) {
  Eigen::VectorXd r = Eigen::VectorXd::Zero(long(3 * moves.size()));
  for (std::size_t k = 0; k < moves.size(); ++k)
    if (use[k]) r.segment<3>(long(3 * k)) = misfit(moves[k], G);
  return r;
}

// The misfit of one move and its Jacobian with respect to vec(G) (row-major), in one pass: a change
// dG in step i turns the end attitude by P_end^T P_i dG w_i dt (right perturbation, small steps), so
// J = J_r^-1(r) P_end^T sum_i P_i B_i with B_i vec(dG) = dG w_i dt.
void misfit_and_jacobian(const Move& m, const Eigen::Matrix3d& G, Eigen::Vector3d& r, Eigen::Matrix<double, 3, 9>& J) {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Matrix<double, 3, 9> S = Eigen::Matrix<double, 3, 9>::Zero();
  for (const auto& w : m.rate_dt) {
    const Eigen::Vector3d phi = G * w;
    const double a = phi.norm();
    if (a >= 1e-15) q = q * Eigen::Quaterniond(Eigen::AngleAxisd(a, phi / a));
    const Eigen::Matrix3d P = q.toRotationMatrix();
    for (int row = 0; row < 3; ++row)
      for (int c = 0; c < 3; ++c) S.col(3 * row + c) += P.col(row) * w[c];
  }
  q.normalize();
  const Eigen::AngleAxisd e(m.measured.conjugate() * q);
  r = e.angle() * e.axis();
  Eigen::Matrix3d rx;
  rx << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
  J = (Eigen::Matrix3d::Identity() + 0.5 * rx) * q.toRotationMatrix().transpose() * S;
}

double rms_deg(const Eigen::VectorXd& r, std::size_t n) {
  return n ? std::sqrt(r.squaredNorm() / double(n)) * kRadToDeg : 0;
}

}  // namespace

Mat3d triad_body_to_world(const Vec3d& acc, const Vec3d& mag) {
  const Eigen::Vector3d up = ev(acc).normalized();
  const Eigen::Vector3d east = ev(mag).cross(up).normalized();
  const Eigen::Vector3d north = up.cross(east);
  Mat3d r{};
  for (int j = 0; j < 3; ++j) {
    r[0][j] = east[j];
    r[1][j] = north[j];
    r[2][j] = up[j];
  }
  return r;
}

GyroMatrixFit fit_gyro_matrix(const std::vector<ImuSample>& imu, const std::vector<RestPeriod>& rests,
                              const std::vector<Mat3d>& attitude, const std::vector<bool>& valid,
                              const Vec3d& bias_rad_s, const Mat3d& initial, const GyroFitSettings& s) {
  GyroMatrixFit out{};
  out.matrix = initial;
  // 1. Anchors: rests with an attitude whose mean rate is the bias (not a slow turn).
  std::vector<std::size_t> anchors;
  for (std::size_t k = 0; k < rests.size() && k < attitude.size() && k < valid.size(); ++k) {
    if (!valid[k] || rests[k].end <= rests[k].begin || rests[k].end > imu.size()) continue;
    if ((ev(rests[k].mean_gyro_rad_s) - ev(bias_rad_s)).norm() > s.max_rest_rate_dev_rad_s) continue;
    anchors.push_back(k);
  }
  // 2. Moves between consecutive anchors, middle to middle.
  const Eigen::Matrix3d G0 = em(initial);
  std::vector<Move> moves;
  Eigen::Vector3d axis_rot = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> move_axis_rot;
  for (std::size_t n = 0; n + 1 < anchors.size(); ++n) {
    const RestPeriod& a = rests[anchors[n]];
    const RestPeriod& b = rests[anchors[n + 1]];
    const std::size_t ia = (a.begin + a.end) / 2, ib = (b.begin + b.end) / 2;
    if (ib <= ia + 1) continue;
    const double span_s = double(imu[ib].time_us - imu[ia].time_us) * 1e-6;
    const Eigen::Matrix3d Ra = em(attitude[anchors[n]]), Rb = em(attitude[anchors[n + 1]]);
    Move m;
    const Eigen::Matrix3d rel = Ra.transpose() * Rb;
    m.measured = Eigen::Quaterniond(rel).normalized();
    const double angle_deg = Eigen::AngleAxisd(m.measured).angle() * kRadToDeg;
    if (span_s > s.max_move_s || angle_deg < s.min_move_deg) {
      ++out.moves_skipped;
      continue;
    }
    const Eigen::Vector3d bias = 0.5 * (ev(a.mean_gyro_rad_s) + ev(b.mean_gyro_rad_s));
    Eigen::Vector3d rot = Eigen::Vector3d::Zero();
    m.rate_dt.reserve(ib - ia);
    for (std::size_t i = ia + 1; i <= ib; ++i) {
      const double dt = double(imu[i].time_us - imu[i - 1].time_us) * 1e-6;
      const Eigen::Vector3d w = 0.5 * (ev(imu[i].gyro_rad_s) + ev(imu[i - 1].gyro_rad_s)) - bias;
      m.rate_dt.push_back(w * dt);
      rot += (G0 * w * dt).cwiseAbs();
    }
    moves.push_back(std::move(m));
    move_axis_rot.push_back(rot);
  }
  std::vector<bool> use(moves.size(), true);
  auto count_used = [&] { return std::size_t(std::count(use.begin(), use.end(), true)); };
  auto excitation = [&] {
    axis_rot.setZero();
    for (std::size_t k = 0; k < moves.size(); ++k)
      if (use[k]) axis_rot += move_axis_rot[k];
    for (int i = 0; i < 3; ++i) out.axis_rotation_deg[i] = axis_rot[i] * kRadToDeg;
  };
  excitation();
  out.moves = count_used();
  if (out.moves < s.min_moves) {
    out.reasons.push_back("only " + std::to_string(out.moves) + " moves between rests (need " +
                          std::to_string(s.min_moves) + "): turn the compass between short rests of >= 1 s");
    return out;
  }
  const char* axes = "xyz";
  for (int i = 0; i < 3; ++i) {
    if (out.axis_rotation_deg[i] < s.min_axis_rotation_deg) {
      out.reasons.push_back(std::string("the moves turn about body ") + axes[i] + " by only " +
                            std::to_string(int(out.axis_rotation_deg[i])) + " deg in total (need " +
                            std::to_string(int(s.min_axis_rotation_deg)) + "): turn about every axis");
    }
  }
  if (!out.reasons.empty()) return out;

  // 3. Gauss-Newton on vec(G) with the one-pass Jacobian.
  Eigen::Matrix<double, 9, 1> p;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) p[3 * i + j] = initial[i][j];
  out.residual_before_deg = rms_deg(residuals(moves, use, G0), out.moves);
  auto solve = [&](Eigen::Matrix<double, 9, 1>& params) -> bool {
    for (int it = 0; it < s.max_iterations; ++it) {
      ++out.iterations;
      const Eigen::Matrix3d G = unpack(params);
      Eigen::Matrix<double, 9, 9> H = Eigen::Matrix<double, 9, 9>::Zero();
      Eigen::Matrix<double, 9, 1> grad = Eigen::Matrix<double, 9, 1>::Zero();
      for (std::size_t k = 0; k < moves.size(); ++k) {
        if (!use[k]) continue;
        Eigen::Vector3d r;
        Eigen::Matrix<double, 3, 9> J;
        misfit_and_jacobian(moves[k], G, r, J);
        H += J.transpose() * J;
        grad += J.transpose() * r;
      }
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> eig(H);
      const double lmax = eig.eigenvalues().maxCoeff();
      out.information_ratio = lmax > 0 ? eig.eigenvalues().minCoeff() / lmax : 0;
      if (out.information_ratio < s.min_information_ratio) return false;
      const Eigen::Matrix<double, 9, 1> step = H.ldlt().solve(-grad);
      params += step;
      if (step.norm() < 1e-10) break;
    }
    return true;
  };
  if (!solve(p)) {
    out.reasons.push_back("the moves do not separate the gyroscope matrix's terms (information ratio " +
                          std::to_string(out.information_ratio) + "): turn about all three axes, not one at a time only");
    return out;
  }
  // 4. One outlier pass: a move misfitting far beyond the rest (a bad anchor) is dropped.
  Eigen::VectorXd r = residuals(moves, use, unpack(p));
  const double rms = rms_deg(r, out.moves);
  bool dropped = false;
  for (std::size_t k = 0; k < moves.size(); ++k) {
    const double e = r.segment<3>(long(3 * k)).norm() * kRadToDeg;
    if (use[k] && e > s.outlier_deg && e > 4 * rms) {
      use[k] = false;
      dropped = true;
      ++out.moves_skipped;
    }
  }
  if (dropped) {
    out.moves = count_used();
    excitation();
    if (out.moves < s.min_moves || !solve(p)) {
      out.reasons.emplace_back("too few consistent moves left after dropping the outliers");
      return out;
    }
    r = residuals(moves, use, unpack(p));
  }
  out.residual_deg = rms_deg(r, out.moves);
  for (std::size_t k = 0; k < moves.size(); ++k)
    if (use[k]) out.max_residual_deg = std::max(out.max_residual_deg, r.segment<3>(long(3 * k)).norm() * kRadToDeg);
  const Eigen::Matrix3d G = unpack(p);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out.matrix[i][j] = G(i, j);
  if (!G.allFinite() || std::abs(G.determinant() - 1) > 0.3) {
    out.reasons.emplace_back("fitted gyroscope matrix implausible (determinant far from 1)");
  }
  if (out.residual_deg > s.max_residual_deg) {
    out.reasons.push_back("moves misfit by " + std::to_string(out.residual_deg) + " deg RMS (limit " +
                          std::to_string(s.max_residual_deg) + "): rest attitudes unreliable");
  }
  out.solved = out.reasons.empty();
  return out;
}

}  // namespace compass::fusion
