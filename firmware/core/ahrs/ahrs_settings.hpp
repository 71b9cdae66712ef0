// Parameters of the AHRS estimator: one fixed set for every device and sample rate. Times are
// time constants (s), angles degrees, rates degrees per second, as a user thinks of them.
#pragma once

#include "core/ahrs/latency_estimator.hpp"

namespace compass::core::ahrs {

struct AhrsSettings {
  // Group delay of the gyroscope's reading (s): how long ago the motion it reports happened.
  // The output attitude is extrapolated over it with the current rate (internal state is not
  // changed). 0 = off. The default is the project's compass at its default configuration: the
  // QMI8658C's gyro low-pass in mode 11 at 224.2 Hz delays by 0.76 samples (drivers/qmi8658c.hpp,
  // whose configuration the device uses instead). BROAD's recordings lag by 5 ms (cmd_broad.cpp).
  float gyro_latency_s = 0.0034f;
  // Inclination correction: accelerometer low-passed in the gyro-integrated frame.
  float tau_acc_s = 3.0f;               // time constant of the inclination correction
  float acc_rejection_m_s2 = 2.0f;      // skip the correction while | |acc_lp| - g | exceeds this
  // Heading correction from the horizontal field.
  float tau_mag_s = 9.0f;               // time constant of the heading correction
  // Gyroscope bias estimation (Kalman filter on the bias, at rest and in motion).
  bool rest_bias_estimation = true;
  bool motion_bias_estimation = true;
  float bias_sigma_init_deg_s = 0.5f;   // prior 1-sigma of the bias
  float bias_forgetting_time_s = 100.0f;// time for the bias uncertainty to grow by 0.1 °/s
  float bias_clip_deg_s = 2.0f;         // largest bias (and per-update disagreement) accepted
  float bias_sigma_motion_deg_s = 0.1f; // steady-state 1-sigma of the bias learned in motion
  float bias_vertical_forgetting = 1e-4f; // weight of the vertical bias in motion (unobservable)
  float bias_sigma_rest_deg_s = 0.03f;  // steady-state 1-sigma of the bias learned at rest
  // Rest detection.
  float rest_min_time_s = 1.5f;         // stillness needed before rest is declared
  float rest_filter_tau_s = 0.5f;       // low-pass the deviations are measured from
  float rest_gyro_threshold_deg_s = 2.0f;
  float rest_acc_threshold_m_s2 = 0.5f;
  // Once the bias is known (sigma below 1.5 x bias_sigma_motion), a bias-corrected mean rate above
  // max(this, 3 sigma) is a slow rotation (a ship turning), not rest. 0 = off. (The vertical
  // bias sigma grows in motion; a steady turn at 0.5 deg/s is told from rest for ~35 min.)
  float rest_rate_threshold_deg_s = 0.2f;
  // Rest hold: at rest the true rate is zero, so the gyroscope is not integrated (its noise would
  // random-walk the attitude); the attitude is the average of accelerometer and field since the
  // stillness began, averaged over a time that grows to rest_max_averaging_s. Left at once when
  // the rest detector sees motion, when the gyro sees a rotation beyond the rest mean, or when the
  // field's azimuth departs from its average (a rotation too slow for the gyro tests).
  bool rest_hold = true;
  float rest_max_averaging_s = 60.0f;
  float rest_departure_deg = 0.3f;      // field azimuth over 1 s against its average since the hold began
  float rest_hold_motion_deg = 0.1f;    // rotation beyond the rest mean, seen by the gyro, that ends a hold
  // Magnetic disturbance rejection (field norm and dip against a learned reference).
  bool mag_disturbance_rejection = true;
  float mag_current_tau_s = 0.05f;      // smoothing of the measured norm and dip
  float mag_ref_tau_s = 20.0f;          // learning time of the reference norm and dip
  // A norm change counts as a disturbance when it could turn the horizontal field by more than
  // mag_anomaly_heading_deg: relative threshold sin(that) * cos(dip), at least the floor (noise
  // and calibration residual). mag_norm_threshold > 0 overrides it with a fixed fraction.
  float mag_anomaly_heading_deg = 10.0f;
  float mag_norm_threshold_floor = 0.02f;
  float mag_norm_threshold = 0.0f;
  float mag_dip_threshold_deg = 10.0f;  // dip deviation that counts as disturbed
  float mag_new_time_s = 20.0f;         // a new steady field is accepted after this (while turning)
  float mag_new_first_time_s = 5.0f;    // the same for the very first reference (also at rest)
  float mag_new_min_gyro_deg_s = 20.0f; // turning rate that makes a new field credible
  float mag_min_undisturbed_time_s = 0.5f; // agreement needed before mag is used again
  float mag_max_rejection_time_s = 60.0f;  // after this long rejected, use mag at reduced gain
  float mag_rejection_factor = 2.0f;    // gain divisor after the max rejection time
  // Magnetometer latency behind the gyroscope, learned online (0..7 gyro samples) and
  // compensated.
  bool latency_estimation = true;
  float latency_min_rate_deg_s = 30.0f; // turning rate at which a latency shows
  LatencySettings latency{};
  // Heading accuracy model.
  float mag_heading_noise_deg = 1.0f;   // 1-sigma random heading error of one field sample
  float mag_heading_floor_deg = 0.75f;  // systematic heading error of the field (residual
                                        // calibration, local anomalies below the thresholds)
  float heading_drift_floor_deg_s = 0.005f; // gyro heading drift beyond the bias uncertainty
  float gyro_scale_error = 0.003f;       // scale-factor + misalignment error (fraction of the rate)
  float gyro_scale_error_correlation_s = 0.5f; // how long such an error keeps one sign
  // Gyroscope range; |component| above it sets kFlagGyroSaturated (0 = off).
  float gyro_range_deg_s = 0.0f;
};

}  // namespace compass::core::ahrs
