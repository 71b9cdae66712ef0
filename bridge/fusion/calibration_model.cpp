#include "bridge/fusion/calibration_model.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <sstream>

#include "protocol/calibration_limits.hpp"

namespace compass::fusion {

namespace lim = protocol::calibration_limits;

Vec3d apply_mag(const CalibrationModel& c, const Vec3d& m) {
  Vec3d d{m[0] - c.mag_hard_iron_ut[0], m[1] - c.mag_hard_iron_ut[1], m[2] - c.mag_hard_iron_ut[2]};
  Vec3d s{}, out{};
  for (int r = 0; r < 3; ++r) {
    s[r] = c.mag_soft_iron[r][0] * d[0] + c.mag_soft_iron[r][1] * d[1] + c.mag_soft_iron[r][2] * d[2];
  }
  for (int r = 0; r < 3; ++r) {
    out[r] = c.mag_to_imu[r][0] * s[0] + c.mag_to_imu[r][1] * s[1] + c.mag_to_imu[r][2] * s[2];
  }
  return out;
}

namespace {

double temperature_offset(const CalibrationModel& c, double temperature_c) {
  return std::isfinite(temperature_c) ? temperature_c - c.reference_temperature_c : 0.0;
}

Vec3d times(const Mat3d& m, const Vec3d& v) {
  Vec3d out{};
  for (int r = 0; r < 3; ++r) out[r] = m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2];
  return out;
}

}  // namespace

Vec3d apply_acc(const CalibrationModel& c, const Vec3d& a, double temperature_c) {
  const double dt = temperature_offset(c, temperature_c);
  Vec3d s{};
  for (int i = 0; i < 3; ++i)
    s[i] = c.acc_scale[i] * (a[i] - c.acc_bias_m_s2[i] - c.acc_bias_tempco_m_s2_per_c[i] * dt);
  return times(c.acc_misalignment, s);
}

Vec3d apply_gyro(const CalibrationModel& c, const Vec3d& g, double temperature_c) {
  const double dt = temperature_offset(c, temperature_c);
  Vec3d d{};
  for (int i = 0; i < 3; ++i) d[i] = g[i] - c.gyro_bias_rad_s[i] - c.gyro_bias_tempco_rad_s_per_c[i] * dt;
  return times(c.gyro_matrix, d);
}

std::vector<std::string> sanity_problems(const CalibrationModel& c) {
  std::vector<std::string> why;
  auto finite3 = [](const Vec3d& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); };
  if (!finite3(c.mag_hard_iron_ut) || !finite3(c.gyro_bias_rad_s) || !finite3(c.acc_bias_m_s2) ||
      !finite3(c.acc_scale) || !finite3(c.mag_soft_iron[0]) || !finite3(c.mag_soft_iron[1]) ||
      !finite3(c.mag_soft_iron[2]) || !finite3(c.mag_to_imu[0]) || !finite3(c.mag_to_imu[1]) ||
      !finite3(c.mag_to_imu[2])) {
    why.emplace_back("non-finite value in the calibration");
    return why;
  }
  for (double b : c.mag_hard_iron_ut) {
    if (std::abs(b) > 2000) {  // µT: beyond the ±8 G range of the QMC5883L
      why.emplace_back("magnetometer hard iron beyond the sensor range (|b| > 2000 uT)");
      break;
    }
  }
  Eigen::Matrix3d s;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) s(r, k) = c.mag_soft_iron[r][k];
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(s);
  const auto sv = svd.singularValues();
  if (sv(2) <= 1e-6 || s.determinant() <= 0) {
    why.emplace_back("magnetometer soft-iron matrix is singular or mirrors the axes");
  } else if (sv(0) / sv(2) > 3.0 || sv(0) > 5.0 || sv(2) < 0.2) {
    std::ostringstream o;
    o << "magnetometer soft-iron matrix implausible (singular values " << sv(0) << ", " << sv(2) << ")";
    why.push_back(o.str());
  }
  Eigen::Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) r(i, k) = c.mag_to_imu[i][k];
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-4 || r.determinant() < 0) {
    why.emplace_back("magnetometer-to-IMU alignment is not a rotation");
  } else if (Eigen::AngleAxisd(r).angle() > 0.35) {
    why.emplace_back("magnetometer-to-IMU alignment beyond 20 degrees: implausible for one board");
  }
  auto finite_m = [&](const Mat3d& m) { return finite3(m[0]) && finite3(m[1]) && finite3(m[2]); };
  if (!finite_m(c.acc_misalignment) || !finite_m(c.gyro_matrix) || !finite3(c.acc_bias_tempco_m_s2_per_c) ||
      !finite3(c.gyro_bias_tempco_rad_s_per_c) || !std::isfinite(c.reference_temperature_c)) {
    why.emplace_back("non-finite value in the calibration");
    return why;
  }
  auto near_identity = [](const Mat3d& m, double tolerance) {
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k)
        if (std::abs(m[r][k] - (r == k ? 1.0 : 0.0)) > tolerance) return false;
    return true;
  };
  if (!near_identity(c.acc_misalignment, lim::kAccMisalignmentMax)) why.emplace_back("accelerometer misalignment matrix beyond 0.1 of identity");
  if (!near_identity(c.gyro_matrix, lim::kGyroMatrixMax)) why.emplace_back("gyroscope scale/misalignment matrix beyond 0.2 of identity");
  for (double k : c.acc_bias_tempco_m_s2_per_c) {
    if (std::abs(k) > lim::kAccBiasTempcoMax) {
      why.emplace_back("accelerometer bias tempco beyond 0.05 m/s^2/C");
      break;
    }
  }
  for (double k : c.gyro_bias_tempco_rad_s_per_c) {
    if (std::abs(k) > lim::kGyroBiasTempcoMax) {
      why.emplace_back("gyroscope bias tempco beyond 0.01 rad/s/C");
      break;
    }
  }
  if (c.reference_temperature_c < lim::kReferenceTemperatureMin || c.reference_temperature_c > lim::kReferenceTemperatureMax)
    why.emplace_back("reference temperature outside -60..125 C");
  for (double k : c.acc_scale) {
    if (k < 0.8 || k > 1.25) {
      why.emplace_back("accelerometer scale outside 0.8..1.25");
      break;
    }
  }
  for (double b : c.acc_bias_m_s2) {
    if (std::abs(b) > 3.0) {
      why.emplace_back("accelerometer bias beyond 3 m/s^2");
      break;
    }
  }
  for (double b : c.gyro_bias_rad_s) {
    if (std::abs(b) > 0.5) {
      why.emplace_back("gyroscope bias beyond 0.5 rad/s");
      break;
    }
  }
  return why;
}

}  // namespace compass::fusion
