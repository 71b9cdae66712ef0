// Stated heading accuracy of the host fusion (HostAttitude::heading_accuracy_deg, 1-sigma).
//
// Three parts, added as variances:
//  - the estimator's random part (gyro bias uncertainty integrated since the last field update it
//    used, field noise), its own fixed systematic floor taken out;
//  - the calibration's quality in place of that floor: none (wide until the in-run estimate
//    converges), min/max or ellipsoid and its residual, the in-run estimate's misfit;
//  - what the filter observes going wrong while it runs: the persistent part of the field's
//    heading innovation (the heading the magnetometer gives in the estimated frame, low-passed so
//    its noise averages out: a disagreement the filter has not removed yet) and the turn rate
//    (gyro scale and timing errors, and the field's lag behind the gyro, grow with |ω|; the field
//    pulls the heading back only over tau_mag, so the innovation sees little of it).
#pragma once

#include <cstdint>

#include "bridge/fusion/calibration_model.hpp"

namespace compass::fusion {

struct HeadingAccuracySettings {
  // Without any calibration and before the in-run estimate converges, the hard iron is unknown and
  // can turn the heading by anything: the claim stays wide.
  double uncalibrated_sigma_deg{45.0};
  // A stored calibration whose fit residual is unknown is taken at the residual a fit may have to
  // pass (MagFitSettings::max_residual_ut).
  double stored_residual_unknown_ut{1.0};
  // A min/max (diagonal) calibration leaves the soft iron's cross terms: it counts double.
  double minmax_residual_factor{2.0};
  // The heading error a field misfit of r µT leaves, as a fraction of r / H: the heading follows
  // the field over many attitudes (tau_mag), and only the misfit across the horizontal field turns
  // it.
  double residual_to_heading{0.3};
  // An in-run estimate with no stored calibration under it has no soft iron: the misfit the
  // hard-iron fit leaves understates the heading error of the soft iron it cannot model.
  double in_run_alone_factor{3.0};
  // Persistent innovation: time constant of its low-pass (s) and the share of it stated.
  double innovation_tau_s{2.0};
  double innovation_weight{0.0};
  // Turn rate: time constant of the low-passed |ω|² (s) and the heading error per rad/s (s).
  double rate_tau_s{2.0};
  double rate_weight_s{0.0};
};

// What the fusion knows about its calibration when the accuracy is stated.
struct HeadingCalibrationQuality {
  bool stored{false};            // a stored calibration is in use (not the identity)
  bool minmax{false};            // ... and it is a min/max (diagonal) fit
  double fit_residual_ut{0};     // its fit residual (0 = unknown)
  bool in_run_converged{false};  // an in-run estimate is in use
  double in_run_sigma_rad{0};    // its heading 1-sigma (InRunCalibration::heading_sigma_rad)
};

// The parts of the stated accuracy, degrees (for tests and logs).
struct HeadingAccuracyParts {
  double random_deg{0};       // the estimator's random part
  double calibration_deg{0};  // the calibration's quality
  double innovation_deg{0};   // the persistent innovation's share
  double rate_deg{0};         // the turn rate's share
  double total_deg{0};        // root sum of squares, at most 180
  double innovation_rad{0};   // the low-passed heading innovation (signed)
  double rate_rad_s{0};       // the low-passed turn rate (rms)
};

class HeadingAccuracy {
 public:
  explicit HeadingAccuracy(const HeadingAccuracySettings& settings = {});
  void reset();

  // One gyro sample (rad/s, bias removed or not: its size matters), dt_s since the previous one.
  void on_gyro(double dt_s, const Vec3d& gyro_rad_s);
  // One field sample used by the estimator: the calibrated field (µT, body frame) and the
  // estimate body -> magnetic ENU (w, x, y, z) it meets; `accepted` false while the estimator
  // rejects or holds the field (a disturbance is not the estimate's error).
  void on_mag(double dt_s, const Vec3d& mag_ut, const double q_body_to_enu[4], bool accepted);

  // estimator_sigma_deg: the estimator's own 1-sigma (its floor floor_deg included when have_mag).
  HeadingAccuracyParts state(double estimator_sigma_deg, double floor_deg, bool have_mag,
                             const HeadingCalibrationQuality& cal, double horizontal_ut) const;

  // The low-passed innovation (rad, signed) and |ω|² ((rad/s)²).
  double innovation_rad() const { return innovation_rad_; }
  double rate2_rad2_s2() const { return rate2_; }
  const HeadingAccuracySettings& settings() const { return settings_; }

 private:
  HeadingAccuracySettings settings_;
  double innovation_rad_{0};
  double rate2_{0};
  bool have_innovation_{false};
};

// The calibration's share alone (degrees), as HeadingAccuracy::state uses it.
double calibration_heading_sigma_deg(const HeadingAccuracySettings& s, double floor_deg, bool have_mag,
                                     const HeadingCalibrationQuality& cal, double horizontal_ut);

// A min/max fit: per-axis scales only (a diagonal soft iron that is not the identity).
bool is_minmax_calibration(const CalibrationModel& c);

}  // namespace compass::fusion
