#include "bridge/fusion/thermal_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "bridge/fusion/imu_calibration.hpp"

namespace compass::fusion {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr const char* kAxis[3] = {"x", "y", "z"};

double norm3(const Vec3d& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

std::string format(const char* fmt, double a, double b = 0, double c = 0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  return buf;
}

// The same with the axis name first.
std::string format_axis(const char* fmt, int axis, double a, double b = 0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, fmt, kAxis[axis], a, b);
  return buf;
}

// Means of one run of samples [b, e).
ThermalRest summarise(const std::vector<ThermalSample>& x, std::size_t b, std::size_t e) {
  ThermalRest r;
  double tmin = INFINITY, tmax = -INFINITY, tsum = 0;
  for (std::size_t i = b; i < e; ++i) {
    for (int k = 0; k < 3; ++k) {
      r.acc_mean_m_s2[k] += x[i].acc_m_s2[k];
      r.gyro_mean_rad_s[k] += x[i].gyro_rad_s[k];
    }
    tsum += x[i].temperature_c;
    tmin = std::min(tmin, x[i].temperature_c);
    tmax = std::max(tmax, x[i].temperature_c);
  }
  const double n = double(e - b);
  for (int k = 0; k < 3; ++k) {
    r.acc_mean_m_s2[k] /= n;
    r.gyro_mean_rad_s[k] /= n;
  }
  r.temperature_c = tsum / n;
  r.temperature_range_c = tmax - tmin;
  r.samples = e - b;
  r.duration_s = double(x[e - 1].time_us - x[b].time_us) * 1e-6;
  return r;
}

// Weighted least squares y = X beta; returns false when X is rank deficient. Fills the residuals
// and the standard errors of beta from the weighted residual scatter (0 without degrees of freedom).
bool solve_wls(const Eigen::MatrixXd& x, const Eigen::VectorXd& y, const Eigen::VectorXd& w, Eigen::VectorXd& beta,
               Eigen::VectorXd& residual, Eigen::VectorXd& se) {
  const Eigen::VectorXd sw = w.cwiseSqrt();
  const Eigen::MatrixXd xw = sw.asDiagonal() * x;
  const Eigen::VectorXd yw = sw.asDiagonal() * y;
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(xw);
  if (qr.rank() < x.cols()) return false;
  beta = qr.solve(yw);
  residual = y - x * beta;
  const long dof = long(x.rows()) - long(x.cols());
  se = Eigen::VectorXd::Zero(x.cols());
  if (dof > 0) {
    const double sigma2 = (sw.asDiagonal() * residual).squaredNorm() / double(dof);
    const Eigen::MatrixXd cov = sigma2 * (xw.transpose() * xw).inverse();
    for (long i = 0; i < x.cols(); ++i) se(i) = std::sqrt(std::max(0.0, cov(i, i)));
  }
  return true;
}

}  // namespace

std::vector<ThermalRest> find_thermal_rests(const std::vector<ThermalSample>& x, const ThermalRestSettings& s) {
  std::vector<ThermalRest> out;
  std::vector<ImuSample> imu;
  imu.reserve(x.size());
  for (const auto& v : x) imu.push_back({v.time_us, v.acc_m_s2, v.gyro_rad_s});
  RestSettings rs;
  rs.gravity_m_s2 = s.gravity_m_s2;
  const auto still = find_rest_periods(imu, rs);
  const auto guard_us = std::uint64_t(std::max(0.0, s.guard_s) * 1e6);
  auto emit = [&](std::size_t b, std::size_t e) {
    // Drop the guard time at both ends, then keep what is long enough.
    std::size_t gb = b, ge = e;
    while (gb < e && x[gb].time_us < x[b].time_us + guard_us) ++gb;
    while (ge > gb && x[ge - 1].time_us + guard_us > x[e - 1].time_us) --ge;
    if (ge <= gb + 1) return;
    if (double(x[ge - 1].time_us - x[gb].time_us) * 1e-6 < s.min_duration_s) return;
    out.push_back(summarise(x, gb, ge));
  };
  for (const auto& p : still) {
    // Cut the still period where the temperature leaves the band around the run's running extremes.
    std::size_t b = p.begin;
    double lo = INFINITY, hi = -INFINITY;
    for (std::size_t i = p.begin; i < p.end; ++i) {
      const double t = x[i].temperature_c;
      if (!std::isfinite(t)) {
        if (i > b) emit(b, i);
        b = i + 1;
        lo = INFINITY;
        hi = -INFINITY;
        continue;
      }
      if (std::max(hi, t) - std::min(lo, t) > s.max_temperature_range_c) {
        emit(b, i);
        b = i;
        lo = hi = t;
        continue;
      }
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
    if (p.end > b) emit(b, p.end);
  }
  return out;
}

void assign_face_gravity(std::vector<ThermalRest>& rests, double g, double max_tilt_deg) {
  const double cos_max = std::cos(max_tilt_deg * kPi / 180.0);
  for (auto& r : rests) {
    const double n = norm3(r.acc_mean_m_s2);
    r.known = false;
    if (!(n > 0)) continue;
    int best = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(r.acc_mean_m_s2[k]) > std::abs(r.acc_mean_m_s2[best])) best = k;
    if (std::abs(r.acc_mean_m_s2[best]) / n < cos_max) continue;
    r.known_specific_force_m_s2 = {0, 0, 0};
    r.known_specific_force_m_s2[best] = r.acc_mean_m_s2[best] > 0 ? g : -g;
    r.known = true;
  }
}

ThermalFitResult fit_thermal(const std::vector<ThermalRest>& all, const ThermalFitSettings& s) {
  ThermalFitResult res;
  ThermalFitQuality& q = res.quality;
  std::vector<const ThermalRest*> rests;
  for (const auto& r : all) {
    const bool finite = std::isfinite(r.temperature_c) && std::isfinite(norm3(r.acc_mean_m_s2)) &&
                        std::isfinite(norm3(r.gyro_mean_rad_s)) && r.samples > 0;
    if (r.known && finite) rests.push_back(&r);
    else ++q.rests_ignored;
  }
  q.rests = rests.size();
  if (q.rests_ignored > 0)
    res.warnings.push_back(format("%.0f rest(s) ignored: orientation unknown or values not finite", double(q.rests_ignored)));
  if (rests.empty()) {
    res.reasons.emplace_back("no rest with a known orientation");
    return res;
  }

  // Reference temperature, temperature levels and span.
  double wsum = 0, tw = 0;
  q.min_temperature_c = INFINITY;
  q.max_temperature_c = -INFINITY;
  std::vector<double> temps;
  for (const auto* r : rests) {
    wsum += double(r->samples);
    tw += double(r->samples) * r->temperature_c;
    q.min_temperature_c = std::min(q.min_temperature_c, r->temperature_c);
    q.max_temperature_c = std::max(q.max_temperature_c, r->temperature_c);
    temps.push_back(r->temperature_c);
  }
  q.span_c = q.max_temperature_c - q.min_temperature_c;
  res.reference_temperature_c = std::isfinite(s.reference_temperature_c) ? s.reference_temperature_c : tw / wsum;
  std::sort(temps.begin(), temps.end());
  double level_start = -INFINITY;
  for (double t : temps) {
    if (t - level_start > 1.0) {
      ++q.temperature_levels;
      level_start = t;
    }
  }

  // Orientation groups by known specific force (within 5°).
  std::vector<int> group(rests.size(), -1);
  for (std::size_t i = 0; i < rests.size(); ++i) {
    const Vec3d& f = rests[i]->known_specific_force_m_s2;
    const double nf = norm3(f);
    for (std::size_t g = 0; g < res.group_specific_force_m_s2.size() && group[i] < 0; ++g) {
      const Vec3d& h = res.group_specific_force_m_s2[g];
      const double nh = norm3(h);
      const double c = (f[0] * h[0] + f[1] * h[1] + f[2] * h[2]) / (nf > 0 && nh > 0 ? nf * nh : 1);
      if ((nf == 0 && nh == 0) || (nf > 0 && nh > 0 && c > std::cos(5 * kPi / 180.0))) group[i] = int(g);
    }
    if (group[i] < 0) {
      group[i] = int(res.group_specific_force_m_s2.size());
      res.group_specific_force_m_s2.push_back(f);
    }
  }
  const long groups = long(res.group_specific_force_m_s2.size());
  q.orientation_groups = std::size_t(groups);

  if (q.rests < s.min_rests)
    res.reasons.push_back(format("too few rests: %.0f < %.0f", double(q.rests), double(s.min_rests)));
  if (q.temperature_levels < s.min_temperature_levels)
    res.reasons.push_back(format("too few temperature levels: %.0f < %.0f (linearity cannot be checked)",
                                 double(q.temperature_levels), double(s.min_temperature_levels)));
  if (q.span_c < s.min_span_c)
    res.reasons.push_back(format("temperature span %.1f C < %.1f C", q.span_c, s.min_span_c));

  // Linear and quadratic designs: one intercept per group, then dT (and dT²).
  const long n = long(rests.size());
  const double t_mid = 0.5 * (q.min_temperature_c + q.max_temperature_c);
  Eigen::MatrixXd x1 = Eigen::MatrixXd::Zero(n, groups + 1), x2 = Eigen::MatrixXd::Zero(n, groups + 2);
  Eigen::VectorXd w(n);
  for (long i = 0; i < n; ++i) {
    const double dt = rests[std::size_t(i)]->temperature_c - res.reference_temperature_c;
    x1(i, group[std::size_t(i)]) = x2(i, group[std::size_t(i)]) = 1;
    x1(i, groups) = x2(i, groups) = dt;
    // Centred at mid-span so the quadratic column is not collinear with the linear one.
    const double dm = rests[std::size_t(i)]->temperature_c - t_mid;
    x2(i, groups + 1) = dm * dm;
    w(i) = double(rests[std::size_t(i)]->samples);
  }
  w /= w.mean();
  const bool quad_possible = n > groups + 2 && q.temperature_levels >= 3;
  res.group_acc_offset_m_s2.assign(std::size_t(groups), Vec3d{0, 0, 0});

  auto fit_axis = [&](bool acc, int axis, ThermalAxisFit& out) {
    Eigen::VectorXd y(n);
    for (long i = 0; i < n; ++i) {
      const ThermalRest& r = *rests[std::size_t(i)];
      y(i) = acc ? r.acc_mean_m_s2[std::size_t(axis)] - r.known_specific_force_m_s2[std::size_t(axis)]
                 : r.gyro_mean_rad_s[std::size_t(axis)];
    }
    Eigen::VectorXd beta, resid, se;
    if (!solve_wls(x1, y, w, beta, resid, se)) return false;
    out.tempco_per_c = beta(groups);
    out.tempco_se_per_c = se(groups);
    out.residual_rms = std::sqrt(resid.squaredNorm() / double(n));
    for (long g = 0; g < groups; ++g) {
      if (acc) res.group_acc_offset_m_s2[std::size_t(g)][std::size_t(axis)] = beta(g);
    }
    if (!acc) {
      // Sample-weighted mean of the group intercepts (the Earth rate differs between groups).
      double sum = 0, ws = 0;
      for (long i = 0; i < n; ++i) {
        sum += w(i) * beta(group[std::size_t(i)]);
        ws += w(i);
      }
      res.gyro_offset_rad_s[std::size_t(axis)] = sum / ws;
    }
    if (quad_possible) {
      Eigen::VectorXd b2, r2, se2;
      if (solve_wls(x2, y, w, b2, r2, se2)) {
        out.quadratic_per_c2 = b2(groups + 1);
        out.quadratic_t = se2(groups + 1) > 0 ? b2(groups + 1) / se2(groups + 1) : 0;
        out.quadratic_effect = std::abs(b2(groups + 1)) * 0.25 * q.span_c * q.span_c;
        const double floor = acc ? s.quadratic_floor_acc_m_s2 : s.quadratic_floor_gyro_rad_s;
        // Without degrees of freedom the t value is unknown: a large effect alone does not count.
        out.quadratic_warranted = se2(groups + 1) > 0 && std::abs(out.quadratic_t) > s.quadratic_t_min &&
                                  out.quadratic_effect > floor;
      }
    }
    return true;
  };

  bool solvable = true;
  for (int a = 0; a < 3; ++a) {
    solvable = fit_axis(true, a, res.acc[a]) && solvable;
    solvable = fit_axis(false, a, res.gyro[a]) && solvable;
  }
  if (!solvable) {
    res.reasons.emplace_back("slope undetermined: no orientation was held at two different temperatures");
    res.pass = false;
    return res;
  }
  for (int a = 0; a < 3; ++a) {
    q.acc_residual_m_s2 = std::max(q.acc_residual_m_s2, res.acc[a].residual_rms);
    q.gyro_residual_rad_s = std::max(q.gyro_residual_rad_s, res.gyro[a].residual_rms);
    if (std::abs(res.acc[a].tempco_per_c) > s.max_acc_tempco_m_s2_per_c)
      res.reasons.push_back(format_axis("accelerometer %s tempco %.4f m/s^2/C implausible (> %.4f)", a,
                                        res.acc[a].tempco_per_c, s.max_acc_tempco_m_s2_per_c));
    if (std::abs(res.gyro[a].tempco_per_c) > s.max_gyro_tempco_rad_s_per_c)
      res.reasons.push_back(format_axis("gyroscope %s tempco %.5f rad/s/C implausible (> %.5f)", a,
                                        res.gyro[a].tempco_per_c, s.max_gyro_tempco_rad_s_per_c));
    if (res.acc[a].quadratic_warranted)
      res.warnings.push_back(format_axis("accelerometer %s: a quadratic term is warranted (t %.1f, %.2f mg over "
                                         "the span); the model is linear", a, res.acc[a].quadratic_t,
                                    res.acc[a].quadratic_effect / 9.80665e-3));
    if (res.gyro[a].quadratic_warranted)
      res.warnings.push_back(format_axis("gyroscope %s: a quadratic term is warranted (t %.1f, %.4f deg/s over "
                                         "the span); the model is linear", a, res.gyro[a].quadratic_t,
                                    res.gyro[a].quadratic_effect * 180.0 / kPi));
  }
  if (q.acc_residual_m_s2 > s.max_acc_residual_m_s2)
    res.reasons.push_back(format("accelerometer residual %.4f m/s^2 RMS > %.4f", q.acc_residual_m_s2, s.max_acc_residual_m_s2));
  if (q.gyro_residual_rad_s > s.max_gyro_residual_rad_s)
    res.reasons.push_back(format("gyroscope residual %.6f rad/s RMS > %.6f", q.gyro_residual_rad_s, s.max_gyro_residual_rad_s));
  res.pass = res.reasons.empty();
  return res;
}

CalibrationModel with_thermal_fit(const CalibrationModel& model, const ThermalFitResult& fit) {
  CalibrationModel m = model;
  for (int a = 0; a < 3; ++a) {
    m.acc_bias_tempco_m_s2_per_c[std::size_t(a)] = fit.acc[a].tempco_per_c;
    m.gyro_bias_tempco_rad_s_per_c[std::size_t(a)] = fit.gyro[a].tempco_per_c;
  }
  m.reference_temperature_c = fit.reference_temperature_c;
  // FNV-1a over the previous id and the new fields: a new id for a new model.
  std::uint32_t h = 2166136261u ^ model.id;
  auto mix = [&h](double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    for (int i = 0; i < 8; ++i) {
      h ^= std::uint32_t((bits >> (8 * i)) & 0xFF);
      h *= 16777619u;
    }
  };
  for (double v : m.acc_bias_tempco_m_s2_per_c) mix(v);
  for (double v : m.gyro_bias_tempco_rad_s_per_c) mix(v);
  mix(m.reference_temperature_c);
  m.id = h == 0 || h == model.id ? model.id + 1 : h;
  if (m.id == 0) m.id = 1;
  return m;
}

}  // namespace compass::fusion
