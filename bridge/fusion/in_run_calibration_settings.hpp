// The in-run magnetometer calibration's mode and parameters (bridge/fusion/in_run_calibration.hpp
// says what each test does). Apart from the fusion so that the host fusion's and the daemon's
// settings can carry them.
#pragma once

#include <cstddef>
#include <cstdint>

namespace compass::fusion {

// What becomes of the in-run magnetometer calibration (hard and soft iron learned while the
// compass turns). It never replaces the stored calibration: it corrects on top of it.
enum class InRunCalibrationMode : std::uint8_t {
  kOff,     // not estimated
  kHost,    // estimated and used by the host fusion; the device is left alone
  kDevice,  // as kHost, and the daemon also sends each new estimate to the device (not stored)
};

struct InRunCalibrationSettings {
  double sample_spacing_deg{4.0};     // rotation between two history samples
  double history_s{90.0};             // longest history kept (s)
  std::size_t history_samples{240};   // most history samples kept
  std::size_t history_samples_calibrated{320};  // the same on a stored calibration: a small change
                                      // of iron is found against the stored fit's residual only
                                      // over more of the sphere
  std::size_t min_samples{40};        // history needed before a fit counts
  std::size_t min_samples_change{240}; // the same for a change of iron on a stored calibration: a
                                       // stored calibration's own residual (soft iron a hard-iron
                                       // fit cannot follow) biases a fit over less of the sphere,
                                       // and learnt in haste that costs more than holding longer
  double consistency_tau_s{1.5};      // window of the world-frame spread
  // spread / |B| that counts as inconsistent. Real data spreads it too: fast turns and a phone's
  // standing field reach 0.06-0.10 on BROAD's calibrated data (taps and vibration themselves do
  // not), where a change learned turns the heading against the dataset's reference; chosen by
  // leave-one-out over BROAD (0.2 in every fold; the scenarios are indifferent, 0.1 by 0.02 deg).
  double spread_threshold{0.2};
  // A step of the field while the compass is still (turning slower than still_rate_deg_s, after
  // still_settle_s): the field moves by more than step_threshold |B| for step_time_s. Only the
  // sensor's noise moves it at rest, so a magnet attached to a compass held still shows there at
  // a size no test while turning can see. The step is learned as iron once the turns after it
  // explain the field with it at most step_misfit_ratio of the misfit without it.
  // step_threshold: the ten BROAD trials give the same figures from 0.01 to 0.03 and the
  // scenarios nearly so; step_misfit_ratio chosen on the scenarios (0.5: 2.225, 0.7 and 0.85:
  // 2.221 mean total, against 2.237 without the test).
  double still_rate_deg_s{3.0};
  double still_settle_s{1.0};
  double step_threshold{0.02};
  double step_time_s{0.3};
  double step_misfit_ratio{0.7};
  double change_time_s{2.0};          // inconsistent this long: the iron changed, history restarts
  double max_hold_s{60.0};            // longest heading hold after a change (gyro drift grows)
  double converged_sigma{0.01};       // hard-iron 1-sigma (horizontal) / |B| needed to converge
  double residual_limit_ut{1.0};      // RMS misfit a fit may have: the bar a stored fit must pass
                                      // (MagFitSettings::max_residual_ut)
  double residual_limit_calibrated_ut{1.5};  // the same on top of a stored calibration: its own
                                      // residual adds to the noise (BROAD's calibrated field keeps
                                      // about 1.2 µT per axis against its ground truth)
  double prior_sigma_uncalibrated{0.5};  // prior 1-sigma of h / |B| without a stored calibration
  double prior_sigma_calibrated{0.05};   // the same on top of a stored calibration
  // A new estimate must explain the field clearly better than the one in use: its misfit at most
  // this fraction of the one in use (else the iron did not change, the field is merely noisy).
  double improvement_ratio{1.0};
  double update_threshold{0.02};      // |h_fit - h_used| / |B| that makes a new estimate
  // On top of a stored calibration only iron it clearly misses is learned (a magnet that came
  // with the compass): smaller offsets are the stored fit's own residual.
  double update_threshold_calibrated{0.1};
};

}  // namespace compass::fusion
