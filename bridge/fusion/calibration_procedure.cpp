#include "bridge/fusion/calibration_procedure.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>

namespace compass::fusion {
namespace {

constexpr double kRadToDeg = 57.29577951308232;

Eigen::Vector3d ev(const Vec3d& v) { return {v[0], v[1], v[2]}; }

double norm3(const Vec3d& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

void mix(std::uint32_t& h, double v) {
  const float f = float(v);
  unsigned char b[sizeof f];
  std::memcpy(b, &f, sizeof f);
  for (unsigned char c : b) {
    h ^= c;
    h *= 16777619u;
  }
}

}  // namespace

double tilt_compensated_heading_deg(const Vec3d& acc, const Vec3d& mag) {
  const Eigen::Vector3d up = ev(acc).normalized();
  const Eigen::Vector3d east = ev(mag).cross(up).normalized();
  const Eigen::Vector3d north = up.cross(east);
  // Body +y expressed in ENU: (east·y, north·y).
  double h = std::atan2(east.y(), north.y()) * kRadToDeg;
  if (h < 0) h += 360;
  return h;
}

std::uint32_t content_id(const CalibrationModel& c) {
  std::uint32_t h = 2166136261u;
  for (double v : c.mag_hard_iron_ut) mix(h, v);
  for (const auto& row : c.mag_soft_iron)
    for (double v : row) mix(h, v);
  for (const auto& row : c.mag_to_imu)
    for (double v : row) mix(h, v);
  for (double v : c.gyro_bias_rad_s) mix(h, v);
  for (double v : c.acc_bias_m_s2) mix(h, v);
  for (double v : c.acc_scale) mix(h, v);
  for (const auto& row : c.acc_misalignment)
    for (double v : row) mix(h, v);
  for (const auto& row : c.gyro_matrix)
    for (double v : row) mix(h, v);
  return h == 0 ? 1u : h;
}

CalibrationReport run_calibration(const std::vector<ImuSample>& imu, const std::vector<MagSample>& mag,
                                  const CalibrationSettings& s, const CalibrationModel& previous) {
  CalibrationReport rep{};
  CalibrationModel& m = rep.model;
  m = CalibrationModel{};
  // Keep the previous IMU calibration unless this run replaces it.
  m.gyro_bias_rad_s = previous.gyro_bias_rad_s;
  m.acc_bias_m_s2 = previous.acc_bias_m_s2;
  m.acc_scale = previous.acc_scale;
  m.acc_misalignment = previous.acc_misalignment;
  m.gyro_matrix = previous.gyro_matrix;

  // 1. Rests: gyroscope bias and (optionally) the six faces.
  const std::vector<RestPeriod> rests = find_rest_periods(imu, s.rest);
  if (s.gyro_bias) {
    rep.gyro = fit_gyro_bias(rests);
    if (rep.gyro.solved) {
      m.gyro_bias_rad_s = rep.gyro.bias_rad_s;
    } else {
      for (const auto& r : rep.gyro.reasons) rep.warnings.push_back("gyroscope bias kept: " + r);
    }
  }
  if ((s.six_face || s.six_face_when_available) && s.acc_full_matrix) {
    SixFaceFullSettings fs = s.six_face_fit;
    fs.gravity_m_s2 = s.rest.gravity_m_s2;
    rep.acc_full = fit_six_face_full(rests, fs);
    if (rep.acc_full.solved) {
      m.acc_bias_m_s2 = rep.acc_full.bias_m_s2;
      m.acc_scale = rep.acc_full.scale;
      m.acc_misalignment = rep.acc_full.misalignment;
      rep.six_face_used = true;
    } else if (s.six_face) {
      for (const auto& r : rep.acc_full.reasons) rep.reasons.push_back("accelerometer six-face: " + r);
    } else {
      for (const auto& r : rep.acc_full.reasons) rep.warnings.push_back("accelerometer six-face fit not used: " + r);
    }
  } else if (s.six_face) {
    // Bias and per-axis scale only, for callers that want the diagonal model. The faces are picked
    // as for the full fit (a tumble rest with 80 % of g on one axis is no face), and bias and
    // 1/C_ii are what the classic up/down formulas give on clean faces.
    SixFaceFullSettings fs = s.six_face_fit;
    fs.gravity_m_s2 = s.rest.gravity_m_s2;
    rep.acc_full = fit_six_face_full(rests, fs);
    rep.acc.missing = rep.acc_full.missing;
    rep.acc.reasons = rep.acc_full.reasons;
    if (rep.acc_full.solved) {
      rep.acc.solved = true;
      rep.acc.bias_m_s2 = rep.acc_full.bias_m_s2;
      for (int i = 0; i < 3; ++i) rep.acc.scale[i] = 1.0 / rep.acc_full.sensor_matrix[i][i];
      double ss = 0;
      for (const auto& r : rests) {
        double c2 = 0;
        for (int i = 0; i < 3; ++i) c2 += std::pow(rep.acc.scale[i] * (r.mean_acc_m_s2[i] - rep.acc.bias_m_s2[i]), 2);
        ss += std::pow(std::sqrt(c2) - s.rest.gravity_m_s2, 2);
      }
      rep.acc.residual_m_s2 = rests.empty() ? 0 : std::sqrt(ss / double(rests.size()));
      m.acc_bias_m_s2 = rep.acc.bias_m_s2;
      m.acc_scale = rep.acc.scale;
      m.acc_misalignment = kIdentity3;
      rep.six_face_used = true;
    } else {
      for (const auto& r : rep.acc.reasons) rep.reasons.push_back("accelerometer six-face: " + r);
    }
  }

  if (!s.six_face && !rep.six_face_used && s.acc_from_tumble) {
    // One point per rest (a mean: noise and vibration averaged out) and the slow samples between.
    std::vector<Vec3d> quiet;
    for (const auto& r : rests) {
      const std::size_t weight = std::max<std::size_t>(1, (r.end - r.begin) / 20);
      for (std::size_t k = 0; k < weight; ++k) quiet.push_back(r.mean_acc_m_s2);
    }
    MagFitSettings as;
    as.expected_field_ut = s.rest.gravity_m_s2;  // "field" here is gravity, m/s²
    as.max_residual_ut = 0.05 * s.rest.gravity_m_s2;
    as.min_coverage = s.acc_min_coverage;
    as.min_samples = 10;
    as.max_field_error = 0.05;
    as.max_axis_ratio = 1.1;
    rep.acc_tumble = fit_ellipsoid(quiet, as);
    if (rep.acc_tumble.solved && rep.acc_tumble.quality.pass) {
      // The protocol carries a diagonal scale: keep the fitted centre and the diagonal of the shape,
      // scaled so that gravity comes out at its local value.
      const double k = s.rest.gravity_m_s2 / rep.acc_tumble.quality.field_strength_ut;
      m.acc_bias_m_s2 = rep.acc_tumble.hard_iron_ut;
      for (int i = 0; i < 3; ++i) m.acc_scale[i] = rep.acc_tumble.soft_iron[i][i] * k;
      m.acc_misalignment = kIdentity3;  // a previous six-face matrix belongs to the previous bias/scale
    } else {
      std::string why = rep.acc_tumble.quality.reasons.empty() ? "no fit" : rep.acc_tumble.quality.reasons[0];
      rep.warnings.push_back("accelerometer kept (tumble fit not usable: " + why + ")");
    }
  }

  // 2. Magnetometer.
  std::vector<Vec3d> raw;
  raw.reserve(mag.size());
  for (const auto& x : mag) raw.push_back(x.mag_ut);
  rep.mag = s.method == MagMethod::kEllipsoid ? fit_ellipsoid(raw, s.mag) : fit_minmax(raw, s.mag);
  for (const auto& r : rep.mag.quality.reasons) rep.reasons.push_back(r);
  if (rep.mag.solved) {
    m.mag_hard_iron_ut = rep.mag.hard_iron_ut;
    m.mag_soft_iron = rep.mag.soft_iron;
    m.field_strength_ut = rep.mag.quality.field_strength_ut;
    m.fit_residual_ut = rep.mag.quality.residual_ut;
    m.coverage = rep.mag.quality.coverage.fraction;
  }

  // 3. Quasi-static pairs (field sample + nearest IMU sample) for the alignment and the estimates.
  std::vector<AlignmentPair> pairs;
  std::vector<Vec3d> pair_raw_mag;
  for (const auto& x : mag) {
    const auto it = std::lower_bound(imu.begin(), imu.end(), x.time_us,
                                     [](const ImuSample& a, std::uint64_t t) { return a.time_us < t; });
    const ImuSample* best = nullptr;
    double gap = 1e9;
    for (auto c : {it, it == imu.begin() ? imu.end() : it - 1}) {
      if (c == imu.end()) continue;
      const double g = std::abs(double(c->time_us) - double(x.time_us)) * 1e-6;
      if (g < gap) {
        gap = g;
        best = &*c;
      }
    }
    if (best == nullptr || gap > s.pair_max_gap_s) continue;
    const Vec3d acc = apply_acc(m, best->acc_m_s2);
    const Vec3d gyr = apply_gyro(m, best->gyro_rad_s);
    if (norm3(gyr) > s.quasi_static_gyro_rad_s) continue;
    if (std::abs(norm3(acc) - s.rest.gravity_m_s2) > s.quasi_static_acc_tolerance * s.rest.gravity_m_s2) continue;
    pairs.push_back({acc, apply_mag(m, x.mag_ut)});  // mag_to_imu still identity here
    pair_raw_mag.push_back(x.mag_ut);
  }
  rep.alignment_pairs = pairs.size();
  if (s.align && s.method == MagMethod::kEllipsoid && rep.mag.solved) {
    rep.alignment = fit_alignment(pairs);
    if (rep.alignment.solved) {
      m.mag_to_imu = rep.alignment.rotation;
      for (const auto& r : rep.alignment.reasons) rep.warnings.push_back("alignment: " + r);
    } else {
      for (const auto& r : rep.alignment.reasons) rep.warnings.push_back("alignment not fitted: " + r);
    }
  }

  // 4. The gyroscope matrix: rest attitudes from the calibrated accelerometer and magnetometer.
  if (s.gyro_matrix && rep.mag.solved && (s.method == MagMethod::kEllipsoid)) {
    std::vector<Mat3d> attitude(rests.size(), kIdentity3);
    std::vector<bool> valid(rests.size(), false);
    for (std::size_t k = 0; k < rests.size(); ++k) {
      // The rest's middle 60 %: its edges may hold the start or end of a move.
      const std::size_t len = rests[k].end - rests[k].begin;
      const std::size_t b = rests[k].begin + len / 5, e = rests[k].end - len / 5;
      if (e <= b || e > imu.size()) continue;
      Vec3d acc{0, 0, 0}, field{0, 0, 0};
      for (std::size_t i = b; i < e; ++i)
        for (int j = 0; j < 3; ++j) acc[j] += imu[i].acc_m_s2[j] / double(e - b);
      const auto lo = std::lower_bound(mag.begin(), mag.end(), imu[b].time_us,
                                       [](const MagSample& a, std::uint64_t t) { return a.time_us < t; });
      std::size_t n = 0;
      for (auto it = lo; it != mag.end() && it->time_us <= imu[e - 1].time_us; ++it, ++n)
        for (int j = 0; j < 3; ++j) field[j] += it->mag_ut[j];
      if (n < 3) continue;
      for (double& v : field) v /= double(n);
      attitude[k] = triad_body_to_world(apply_acc(m, acc), apply_mag(m, field));
      valid[k] = true;
    }
    rep.gyro_fit = fit_gyro_matrix(imu, rests, attitude, valid, m.gyro_bias_rad_s, kIdentity3, s.gyro_fit);
    if (rep.gyro_fit.solved) {
      m.gyro_matrix = rep.gyro_fit.matrix;
      rep.gyro_matrix_used = true;
    } else {
      for (const auto& r : rep.gyro_fit.reasons) rep.warnings.push_back("gyroscope matrix not fitted: " + r);
    }
  }

  // 5. Estimates of the heading error before and after.
  if (!pairs.empty() && rep.mag.solved) {
    double ss = 0;
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      const double h_prev = tilt_compensated_heading_deg(pairs[i].acc_m_s2, apply_mag(previous, pair_raw_mag[i]));
      const double h_new = tilt_compensated_heading_deg(pairs[i].acc_m_s2, apply_mag(m, pair_raw_mag[i]));
      const double d = std::remainder(h_prev - h_new, 360.0);
      ss += d * d;
    }
    rep.heading_change_rms_deg = std::sqrt(ss / double(pairs.size()));
    const double dip = rep.alignment.solved ? rep.alignment.dip_deg : 60.0;
    const double horizontal = m.field_strength_ut * std::cos(dip / kRadToDeg);
    if (horizontal > 0) rep.heading_error_after_deg = std::atan2(m.fit_residual_ut, horizontal) * kRadToDeg;
  }

  m.id = s.id != 0 ? s.id : content_id(m);
  const auto sane = sanity_problems(m);
  for (const auto& r : sane) rep.reasons.push_back("model: " + r);
  rep.pass = rep.reasons.empty() && rep.mag.solved;
  if (!rep.mag.solved && rep.reasons.empty()) rep.reasons.push_back("magnetometer fit not solved");
  return rep;
}

}  // namespace compass::fusion
