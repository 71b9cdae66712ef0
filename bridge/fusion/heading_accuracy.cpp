#include "bridge/fusion/heading_accuracy.hpp"

#include <algorithm>
#include <cmath>

namespace compass::fusion {
namespace {

constexpr double kRadToDeg = 57.29577951308232;

// Share of a new sample in a first-order low-pass of time constant tau (the first sample sets it).
double blend(double dt_s, double tau_s) {
  if (!(tau_s > 0)) return 1.0;
  if (!(dt_s > 0)) return 0.0;
  return std::min(1.0, dt_s / tau_s);
}

}  // namespace

bool is_minmax_calibration(const CalibrationModel& c) {
  bool scaled = false;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) {
      if (r != k && c.mag_soft_iron[r][k] != 0.0) return false;
      if (r == k && c.mag_soft_iron[r][k] != 1.0) scaled = true;
    }
  return scaled;
}

double calibration_heading_sigma_deg(const HeadingAccuracySettings& s, double floor_deg, bool have_mag,
                                     const HeadingCalibrationQuality& cal, double horizontal_ut) {
  const double h = horizontal_ut;
  if (!have_mag) return 0.0;
  if (cal.in_run_converged && h > 0) {
    const double k = cal.stored ? s.residual_to_heading : s.residual_to_heading * s.in_run_alone_factor;
    return std::max(floor_deg, k * cal.in_run_sigma_rad * kRadToDeg);
  }
  if (!cal.stored) return s.uncalibrated_sigma_deg;
  if (!(h > 0)) return floor_deg;
  double r = cal.fit_residual_ut > 0 ? cal.fit_residual_ut : s.stored_residual_unknown_ut;
  if (cal.minmax) r *= s.minmax_residual_factor;
  return std::max(floor_deg, std::atan2(s.residual_to_heading * r, h) * kRadToDeg);
}

HeadingAccuracy::HeadingAccuracy(const HeadingAccuracySettings& settings) : settings_(settings) {}

void HeadingAccuracy::reset() {
  innovation_rad_ = 0;
  rate2_ = 0;
  misfit2_ = 0;
  have_innovation_ = false;
}

void HeadingAccuracy::on_gyro(double dt_s, const Vec3d& w) {
  const double w2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
  if (!std::isfinite(w2)) return;
  rate2_ += blend(dt_s, settings_.rate_tau_s) * (w2 - rate2_);
}

void HeadingAccuracy::on_mag(double dt_s, const Vec3d& m, const double q[4], double ref_norm_ut, double ref_dip_rad,
                             bool accepted) {
  if (!accepted) return;
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  // The field in the estimated ENU frame; its horizontal direction is magnetic north when the
  // estimate agrees with the field.
  const double ex = (1 - 2 * (y * y + z * z)) * m[0] + 2 * (x * y - w * z) * m[1] + 2 * (x * z + w * y) * m[2];
  const double ey = 2 * (x * y + w * z) * m[0] + (1 - 2 * (x * x + z * z)) * m[1] + 2 * (y * z - w * x) * m[2];
  if (!(ex * ex + ey * ey > 0) || !std::isfinite(ex) || !std::isfinite(ey)) return;
  const double ez = 2 * (x * z - w * y) * m[0] + 2 * (y * z + w * x) * m[1] + (1 - 2 * (x * x + y * y)) * m[2];
  const double d = std::atan2(ex, ey);
  if (!have_innovation_) {
    // The first innovation may be the estimator's start: only the low-pass of what follows counts.
    have_innovation_ = true;
    innovation_rad_ = 0;
  }
  innovation_rad_ += blend(dt_s, settings_.innovation_tau_s) * (d - innovation_rad_);
  if (ref_norm_ut > 0) {
    // Misfit along the field (norm) and across it in the vertical plane (dip); the misfit across
    // the horizontal field, which turns the heading, is not seen but is of the same kind.
    const double norm = std::sqrt(ex * ex + ey * ey + ez * ez);
    const double dip = std::atan2(-ez, std::sqrt(ex * ex + ey * ey));
    const double dn = norm - ref_norm_ut, dd = ref_norm_ut * (dip - ref_dip_rad);
    misfit2_ += blend(dt_s, settings_.field_tau_s) * (dn * dn + dd * dd - misfit2_);
  }
}

HeadingAccuracyParts HeadingAccuracy::state(double estimator_sigma_deg, double floor_deg, bool have_mag,
                                            const HeadingCalibrationQuality& cal, double horizontal_ut) const {
  HeadingAccuracyParts p;
  p.innovation_rad = innovation_rad_;
  p.rate_rad_s = std::sqrt(rate2_);
  p.field_misfit_ut = std::sqrt(misfit2_);
  p.horizontal_ut = horizontal_ut;
  // The estimator's fixed systematic floor is replaced by the calibration's quality.
  const double random2 =
      std::max(0.0, estimator_sigma_deg * estimator_sigma_deg - (have_mag ? floor_deg * floor_deg : 0.0));
  p.random_deg = settings_.estimator_weight * std::sqrt(random2);
  p.calibration_deg = calibration_heading_sigma_deg(settings_, floor_deg, have_mag, cal, horizontal_ut);
  if (have_mag) {
    p.innovation_deg = settings_.innovation_weight * std::fabs(innovation_rad_) * kRadToDeg;
    p.rate_deg = settings_.rate_weight_s * p.rate_rad_s * kRadToDeg;
    if (settings_.field_weight != 0 && horizontal_ut > 0)
      p.field_deg = std::atan2(settings_.field_weight * p.field_misfit_ut, horizontal_ut) * kRadToDeg;
  }
  const double total = std::sqrt(p.random_deg * p.random_deg + p.calibration_deg * p.calibration_deg +
                                 p.innovation_deg * p.innovation_deg + p.rate_deg * p.rate_deg +
                                 p.field_deg * p.field_deg);
  p.total_deg = std::min(total, 180.0);
  return p;
}

}  // namespace compass::fusion
