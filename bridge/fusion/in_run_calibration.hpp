// In-run magnetometer calibration: learns the hard iron (on top of the stored calibration) from
// the rotation history while the compass is used, and tells a field that moves with the compass
// from one that only rotates.
//
// A world-fixed field seen through the gyro-integrated attitude is constant; iron that moves with
// the compass is not: its offset turns with the compass. Two tests follow from that:
//  - consistency: the spread of the field in the gyro's world frame over a few seconds. A magnet
//    attached or removed (a step), or a wrong hard iron while turning, spreads it; the heading is
//    then held on the gyroscope;
//  - the fit: over the rotation history (one sample per few degrees turned), the hard iron h that
//    keeps both the norm |m - h| and the vertical component up·(m - h) constant. Both are blind to
//    the heading's slow drift about the vertical, so the history can be long. A constant world-fixed
//    disturbance changes only the constants, never h: it is not learned as iron.
//  - a step at rest: while the compass is still only the sensor's noise moves the field, so a
//    magnet attached to a compass held still shows at a size no test while turning can tell from
//    a stored calibration's residual. The heading is held, and the step (in the body frame) is
//    learned once the turns that follow explain the field clearly better with it than without
//    it; a world-fixed field placed near the compass is not, since it only moves the constants.
// A spread that lasts (the iron changed) restarts the history, so the fit sees only the new iron.
// The estimate never replaces the stored calibration: it is subtracted from the field the stored
// calibration produced.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <deque>

#include <Eigen/Core>

#include "bridge/fusion/calibration_model.hpp"
#include "bridge/fusion/host_fusion.hpp"
#include "bridge/fusion/in_run_calibration_settings.hpp"

namespace compass::fusion {

// What the fusion needs to know about the learned correction, per field sample.
struct InRunCalibrationOutput {
  Vec3d hard_iron_ut{0, 0, 0};    // subtract from the stored-calibrated field (body frame)
  bool hold_heading{false};       // the field is not to be trusted for the heading now
  bool new_estimate{false};       // this sample put a new estimate in use
  double change_ut{0};            // |new - previous| estimate when new_estimate
};

class InRunCalibration {
 public:
  explicit InRunCalibration(const InRunCalibrationSettings& settings = {});

  // Starts from nothing; `calibrated` says whether a stored calibration is under the estimate.
  void reset(bool calibrated, InRunCalibrationMode mode);

  // One field sample: time, the stored-calibrated field (µT, body frame), the gyro-integrated
  // attitude body -> world (w, x, y, z; heading arbitrary but continuous), and whether the
  // compass is at rest.
  InRunCalibrationOutput update(std::uint64_t time_us, const Vec3d& mag_cal_ut, const double q_body_to_world[4]);

  InRunCalibrationState state() const { return state_; }
  std::uint32_t generation() const { return generation_; }
  const Vec3d& hard_iron_ut() const { return used_; }
  // 1-sigma heading error (rad) the in-run estimate leaves, for a horizontal field h_ut; NaN when
  // no estimate is converged.
  double heading_sigma_rad(double horizontal_ut) const;
  // Spread of the world-frame field (µT) over the consistency window.
  double spread_ut() const { return spread_ut_; }
  double field_ut() const { return field_ut_; }
  // The consistency test's statistic, spread / |B| (compared with spread_threshold); 0 before
  // the first field sample.
  double spread_fraction() const { return field_ut_ > 1.0 ? spread_ut_ / field_ut_ : 0.0; }
  bool holding() const { return hold_; }
  // The stored calibration with the learned hard iron folded in (apply_mag of the result equals
  // apply_mag of the stored one minus the estimate).
  static CalibrationModel compose(const CalibrationModel& stored, const Vec3d& hard_iron_cal_ut);

 private:
  struct Sample {
    double t_s;
    Vec3d m;   // stored-calibrated field, body
    Vec3d up;  // world up in the body frame
  };
  struct Fit {
    bool ok{false};
    Vec3d h{0, 0, 0};
    double residual_ut{0};
    double residual_used_ut{0};  // the same misfit with the hard iron in use
    double residual_step_ut{NAN};  // ... and with the step found at rest added to it
    double sigma_h_ut{0};   // largest 1-sigma of h across the body's mean horizontal plane
  };
  Fit fit() const;
  // RMS misfit of the history (µT) with the hard iron h_ut and the constants c (norm row) and bz
  // (vertical row); b: the mean norm. misfit_with: the same with the best constants for h_ut.
  double misfit_of(const Vec3d& h_ut, double c, double bz, double b) const;
  double misfit_with(const Vec3d& h_ut, double b) const;
  double residual_limit_ut() const {
    return calibrated_ ? settings_.residual_limit_calibrated_ut : settings_.residual_limit_ut;
  }
  void restart_history();
  // Steps of the field while the compass is still (w: world frame, hard iron in use removed;
  // r: body -> world): new_step once per rest when the field stepped, then following while the
  // compass stays still; step_ut is the step in the body frame.
  struct RestStep {
    bool new_step{false}, following{false};
    Vec3d step_ut{0, 0, 0};
  };
  RestStep step_at_rest(double dt, const Eigen::Vector3d& w, const Eigen::Matrix3d& r, const double q[4]);

  InRunCalibrationSettings settings_;
  InRunCalibrationMode mode_{InRunCalibrationMode::kHost};
  InRunCalibrationState state_{InRunCalibrationState::kOff};
  bool calibrated_{false};
  std::uint32_t generation_{0};
  Vec3d used_{0, 0, 0};
  double used_sigma_ut_{0}, used_residual_ut_{0};
  std::deque<Sample> history_;
  double last_q_[4]{1, 0, 0, 0};
  bool have_last_{false};
  // Steps of the field at rest (step_at_rest).
  double prev_q_[4]{1, 0, 0, 0};  // the previous sample's attitude (turn rate)
  bool have_prev_q_{false};
  double turn_rate_rad_s_{0};
  double still_s_{0}, step_over_s_{0};
  double rest_fast_[3]{0, 0, 0}, rest_slow_[3]{0, 0, 0};
  double rest_before_[3]{0, 0, 0};  // the settled field before the step
  bool stepped_{false};             // a step was found in this rest
  Vec3d step_ut_{0, 0, 0};  // the last step found at rest (body frame), while its change is pending
  bool have_step_{false};
  double last_t_s_{0};
  bool have_time_{false};
  // Consistency (world-frame mean and spread).
  double w_mean_[3]{0, 0, 0};
  double w_var_{0};
  int w_n_{0};
  double spread_ut_{0};
  double field_ut_{0};
  double inconsistent_s_{0}, inconsistent_since_s_{0};
  bool change_pending_{false};
  double change_t_s_{0};
  bool hold_{false};
};

}  // namespace compass::fusion
