// Stated heading accuracy of the host fusion (HostAttitude::heading_accuracy_deg, 1-sigma).
//
// Three parts, added as variances:
//  - the estimator's random part (gyro bias uncertainty integrated since the last field update it
//    used, field noise), its own fixed systematic floor taken out;
//  - the calibration's quality in place of that floor: none (wide until the in-run estimate
//    converges), min/max or ellipsoid and its residual, the in-run estimate's misfit;
//  - what the filter observes going wrong while it runs: the persistent part of the field's
//    heading innovation (the heading the magnetometer gives in the estimated frame, low-passed so
//    its noise averages out: a disagreement the filter has not removed yet), the field's misfit in
//    norm and dip (a misfit across the horizontal field, which turns the heading, is of the same
//    kind) and the turn rate (gyro scale and timing errors grow with |ω|; the field pulls the
//    heading back only over tau_mag). These are off by default, see below.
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
  // it. Frozen at 0.3 by leave-one-out on BROAD's stated-1-sigma coverage (0.3 in six of ten folds,
  // 0.4 in three; each fold chose without its own trial).
  double residual_to_heading{0.3};
  // An in-run estimate with no stored calibration under it has no soft iron: the misfit the
  // hard-iron fit leaves understates the heading error of the soft iron it cannot model. Frozen at 3
  // on the uncalibrated simulator scenarios (3 seeds each: converged 1-sigma coverage 0.67..0.80;
  // 2 gave 0.44..0.69, 5 gave 0.89..1.00).
  double in_run_alone_factor{3.0};
  // Share of the estimator's own random part kept (its scale-error walk overlaps the rate term).
  // Kept whole: leave-one-out on BROAD over 0.6..1.2 chose 1 in most folds.
  double estimator_weight{1.0};
  // The terms below are 0 (off) by default: on BROAD's ten trials, chosen by leave-one-out, none
  // of them predicts the heading error better than the calibration and the estimator's own part
  // (tests/accuracy/RESULTS.md); they stay for such studies (compass-eval --accuracy).
  // Persistent innovation: time constant of its low-pass (s) and the share of it stated.
  double innovation_tau_s{2.0};
  double innovation_weight{0.0};
  // Field consistency: time constant of the low-passed squared misfit (s) and the share of the
  // misfit across the horizontal field, as a fraction of the misfit seen in norm and dip.
  double field_tau_s{10.0};
  double field_weight{0.0};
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
  double field_deg{0};        // the field consistency's share
  double total_deg{0};        // root sum of squares, at most 180
  double innovation_rad{0};   // the low-passed heading innovation (signed)
  double rate_rad_s{0};       // the low-passed turn rate (rms)
  double field_misfit_ut{0};  // the low-passed field misfit in norm and dip (rms)
  double horizontal_ut{0};    // the horizontal field the heading is measured with (0 = unknown)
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
  // ref_norm_ut, ref_dip_rad: the field the estimator expects (0 = not learned yet).
  void on_mag(double dt_s, const Vec3d& mag_ut, const double q_body_to_enu[4], double ref_norm_ut, double ref_dip_rad,
              bool accepted);

  // estimator_sigma_deg: the estimator's own 1-sigma (its floor floor_deg included when have_mag).
  HeadingAccuracyParts state(double estimator_sigma_deg, double floor_deg, bool have_mag,
                             const HeadingCalibrationQuality& cal, double horizontal_ut) const;

  // Whether on_mag / on_gyro feed a term that is not off (the caller may skip the work).
  bool uses_field() const { return settings_.innovation_weight != 0 || settings_.field_weight != 0; }
  bool uses_rate() const { return settings_.rate_weight_s != 0; }
  const HeadingAccuracySettings& settings() const { return settings_; }

 private:
  HeadingAccuracySettings settings_;
  double innovation_rad_{0};
  double rate2_{0};
  double misfit2_{0};
  bool have_innovation_{false};
};

// The calibration's share alone (degrees), as HeadingAccuracy::state uses it.
double calibration_heading_sigma_deg(const HeadingAccuracySettings& s, double floor_deg, bool have_mag,
                                     const HeadingCalibrationQuality& cal, double horizontal_ut);

// A min/max fit: per-axis scales only (a diagonal soft iron that is not the identity).
bool is_minmax_calibration(const CalibrationModel& c);

}  // namespace compass::fusion
