#include "bridge/fusion/in_run_calibration.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace compass::fusion {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

// Body -> world rotation matrix of a unit quaternion (w, x, y, z).
Eigen::Matrix3d rotation(const double q[4]) {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
}

double norm3(const Vec3d& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

// Angle of the rotation between two unit quaternions.
double angle_between(const double a[4], const double b[4]) {
  const double d = std::fabs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]);
  return 2.0 * std::acos(std::min(1.0, d));
}

}  // namespace

InRunCalibration::InRunCalibration(const InRunCalibrationSettings& settings) : settings_(settings) {
  reset(false, InRunCalibrationMode::kHost);
}

void InRunCalibration::reset(bool calibrated, InRunCalibrationMode mode) {
  generation_ = 0;
  used_ = {0, 0, 0};
  used_sigma_ut_ = used_residual_ut_ = 0;
  history_.clear();
  have_last_ = have_time_ = have_prev_q_ = have_step_ = stepped_ = false;
  turn_rate_rad_s_ = still_s_ = step_over_s_ = 0;
  step_ut_ = {0, 0, 0};
  last_t_s_ = 0;
  w_mean_[0] = w_mean_[1] = w_mean_[2] = 0;
  w_var_ = 0;
  w_n_ = 0;
  spread_ut_ = field_ut_ = inconsistent_s_ = inconsistent_since_s_ = 0;
  change_pending_ = hold_ = false;
  change_t_s_ = 0;
  calibrated_ = calibrated;
  mode_ = mode;
  state_ = mode == InRunCalibrationMode::kOff ? InRunCalibrationState::kOff : InRunCalibrationState::kConverging;
}

void InRunCalibration::restart_history() {
  // Keep what came since the field became inconsistent: that is the new iron already.
  while (!history_.empty() && history_.front().t_s < inconsistent_since_s_) history_.pop_front();
}

InRunCalibrationOutput InRunCalibration::update(std::uint64_t time_us, const Vec3d& mag_cal_ut,
                                                const double q_body_to_world[4]) {
  InRunCalibrationOutput out{};
  if (mode_ == InRunCalibrationMode::kOff) return out;
  const double t_s = double(time_us) * 1e-6;
  double dt = have_time_ ? t_s - last_t_s_ : 0.0;
  if (!(dt >= 0.0)) dt = 0.0;
  if (dt > 1.0) dt = 1.0;
  have_time_ = true;
  last_t_s_ = t_s;

  const Eigen::Matrix3d r = rotation(q_body_to_world);
  const Eigen::Vector3d m(mag_cal_ut[0], mag_cal_ut[1], mag_cal_ut[2]);
  const Eigen::Vector3d mc = m - Eigen::Vector3d(used_[0], used_[1], used_[2]);
  const Eigen::Vector3d w = r * mc;

  // Field strength (slow) and the world-frame spread over the consistency window.
  const double n = mc.norm();
  const double k_field = w_n_ == 0 ? 1.0 : -std::expm1(-dt / 5.0);
  field_ut_ += std::max(k_field, 1.0 / double(w_n_ + 1)) * (n - field_ut_);
  double k = -std::expm1(-dt / settings_.consistency_tau_s);
  ++w_n_;
  k = std::max(k, 1.0 / double(w_n_));
  const Eigen::Vector3d d = w - Eigen::Vector3d(w_mean_[0], w_mean_[1], w_mean_[2]);
  for (int i = 0; i < 3; ++i) w_mean_[i] += k * d[i];
  w_var_ = (1.0 - k) * (w_var_ + k * d.squaredNorm());
  spread_ut_ = std::sqrt(w_var_);
  const double threshold = settings_.spread_threshold * field_ut_;
  const bool judged = w_n_ >= 10;
  const bool inconsistent = judged && spread_ut_ > threshold;
  if (inconsistent) {
    if (inconsistent_s_ == 0.0) inconsistent_since_s_ = t_s;
    inconsistent_s_ += dt;
  } else if (spread_ut_ < 0.7 * threshold) {
    inconsistent_s_ = 0.0;
  }
  if (inconsistent_s_ >= settings_.change_time_s && !change_pending_) {
    change_pending_ = true;
    change_t_s_ = t_s;
    restart_history();
    if (state_ != InRunCalibrationState::kRejected) state_ = InRunCalibrationState::kConverging;
  }
  const RestStep rest = step_at_rest(dt, w, r, q_body_to_world);
  if (rest.following && have_step_ && change_pending_) step_ut_ = rest.step_ut;  // the step completes
  if (rest.new_step && !change_pending_) {
    step_ut_ = rest.step_ut;
    have_step_ = true;
    change_pending_ = true;
    change_t_s_ = t_s;
    inconsistent_since_s_ = t_s;
    restart_history();
    if (state_ != InRunCalibrationState::kRejected) state_ = InRunCalibrationState::kConverging;
  }
  if (change_pending_ && t_s - change_t_s_ > settings_.max_hold_s && !inconsistent) {
    change_pending_ = false;
    have_step_ = false;
  }
  hold_ = change_pending_ && t_s - change_t_s_ <= settings_.max_hold_s;
  out.hold_heading = hold_;

  // Rotation history: one sample per few degrees turned.
  bool pushed = false;
  if (!have_last_ || angle_between(last_q_, q_body_to_world) >= settings_.sample_spacing_deg * kDegToRad) {
    const Eigen::Vector3d up = r.row(2).transpose();  // world up in the body frame
    history_.push_back(Sample{t_s, mag_cal_ut, {up.x(), up.y(), up.z()}});
    for (int i = 0; i < 4; ++i) last_q_[i] = q_body_to_world[i];
    have_last_ = true;
    pushed = true;
    const std::size_t most = calibrated_ ? settings_.history_samples_calibrated : settings_.history_samples;
    while (history_.size() > most ||
           (!history_.empty() && t_s - history_.front().t_s > settings_.history_s))
      history_.pop_front();
  }
  if (pushed && history_.size() >= (change_pending_ && calibrated_ ? settings_.min_samples_change : settings_.min_samples)) {
    const Fit f = fit();
    const double b = field_ut_ > 1.0 ? field_ut_ : 1.0;
    if (f.ok) {
      if (f.residual_ut > residual_limit_ut()) {
        // Well conditioned but the field is not one field seen through one iron (a field varying
        // in space, soft iron beyond a hard-iron fit): a converged estimate the recent field still
        // agrees with is kept; otherwise the stored calibration alone is used.
        if (state_ != InRunCalibrationState::kConverged || change_pending_) {
          state_ = InRunCalibrationState::kRejected;
          if (norm3(used_) > 0.0) {
            out.new_estimate = true;
            out.change_ut = norm3(used_);
            used_ = {0, 0, 0};
          }
          change_pending_ = false;
        }
      } else {
        const Vec3d diff{f.h[0] - used_[0], f.h[1] - used_[1], f.h[2] - used_[2]};
        const double change = norm3(diff);
        const double needed =
            std::max((calibrated_ ? settings_.update_threshold_calibrated : settings_.update_threshold) * b,
                     3.0 * f.sigma_h_ut);
        // Below the threshold the estimate in use stands: on a fresh start with a stored
        // calibration that is the stored one (nothing to add), after a change the same iron was
        // found again (a world-fixed disturbance, not iron). Without a stored calibration the
        // first converged fit is always taken.
        // On a stored calibration only a detected change of iron is learned: until the field
        // shows one, the stored fit stands (a fit over ordinary motion finds offsets of its own
        // residual's size that would only move the heading).
        const bool first_uncalibrated = !calibrated_ && generation_ == 0;
        // The stored calibration is taken back whenever the fit agrees with it again (the iron
        // went away, even if too gently for the consistency test).
        const bool back_to_stored = calibrated_ && norm3(f.h) <= needed && norm3(used_) > 0.0;
        const bool allowed = ((!calibrated_ || change_pending_) &&
                              f.residual_ut <= settings_.improvement_ratio * f.residual_used_ut) ||
                             back_to_stored;
        // A step of the field while the compass was still, measured there far better than any
        // fit over turns can, is the new iron if it moves with the compass: it is taken when the
        // turns since explain the field clearly better with it than without it (a world-fixed
        // field changes only the constants, and explains nothing better).
        const bool step_moves_with_compass = change_pending_ && have_step_ &&
                                             f.residual_step_ut < settings_.step_misfit_ratio * f.residual_used_ut;
        if ((change > needed && allowed) || step_moves_with_compass || first_uncalibrated) {
          // The step, when the turns confirm it, is the better estimate of the same iron.
          Vec3d next = f.h;
          if (back_to_stored)
            next = {0, 0, 0};
          else if (step_moves_with_compass)
            next = {used_[0] + step_ut_[0], used_[1] + step_ut_[1], used_[2] + step_ut_[2]};
          out.change_ut = norm3({next[0] - used_[0], next[1] - used_[1], next[2] - used_[2]});
          used_ = next;
          ++generation_;
          out.new_estimate = true;
        }
        state_ = InRunCalibrationState::kConverged;
        used_sigma_ut_ = f.sigma_h_ut;
        used_residual_ut_ = f.residual_ut;
        change_pending_ = false;
        have_step_ = false;
        hold_ = out.hold_heading = false;
      }
    }
  }
  out.hard_iron_ut = used_;
  return out;
}

InRunCalibration::RestStep InRunCalibration::step_at_rest(double dt, const Eigen::Vector3d& w, const Eigen::Matrix3d& r,
                                                          const double q[4]) {
  RestStep out;
  // Turn rate from the attitude itself, low-passed over half a second.
  if (have_prev_q_ && dt > 0.0) {
    const double rate = angle_between(prev_q_, q) / dt;
    turn_rate_rad_s_ += std::min(1.0, dt / 0.5) * (rate - turn_rate_rad_s_);
  }
  for (int i = 0; i < 4; ++i) prev_q_[i] = q[i];
  have_prev_q_ = true;
  if (turn_rate_rad_s_ >= settings_.still_rate_deg_s * kDegToRad) {
    still_s_ = step_over_s_ = 0;
    stepped_ = false;
    return out;
  }
  // Still: the field should not move. A fast and a slow mean since the compass came to rest,
  // in the gyro's world frame so that what little it still turns is not taken for a step;
  // they part when the field steps.
  if (still_s_ == 0.0)
    for (int i = 0; i < 3; ++i) rest_fast_[i] = rest_slow_[i] = w[i];
  still_s_ += dt;
  double apart2 = 0;
  for (int i = 0; i < 3; ++i) {
    rest_fast_[i] += std::min(1.0, dt / 0.25) * (w[i] - rest_fast_[i]);
    rest_slow_[i] += std::min(1.0, dt / 3.0) * (w[i] - rest_slow_[i]);
    apart2 += (rest_fast_[i] - rest_slow_[i]) * (rest_fast_[i] - rest_slow_[i]);
  }
  // The step in the body frame (where iron that moves with the compass stays), from the field
  // before it.
  auto step_from_before = [&] {
    const Eigen::Vector3d d = r.transpose() * Eigen::Vector3d(rest_fast_[0] - rest_before_[0],
                                                              rest_fast_[1] - rest_before_[1],
                                                              rest_fast_[2] - rest_before_[2]);
    return Vec3d{d.x(), d.y(), d.z()};
  };
  if (stepped_) {
    // One step per rest, followed while the compass stays still: a magnet is put on over a
    // second or so, and the step is what it adds once it is on.
    out.following = true;
    out.step_ut = step_from_before();
    return out;
  }
  // The reference is the field once the compass has settled (the estimate, too, settles after a
  // turn stops): until then the slow mean follows the fast one.
  if (still_s_ < settings_.still_settle_s) {
    for (int i = 0; i < 3; ++i) rest_slow_[i] = rest_fast_[i];
    apart2 = 0;
  }
  const double b = field_ut_ > 1.0 ? field_ut_ : 1.0;
  if (std::sqrt(apart2) <= settings_.step_threshold * b) {
    step_over_s_ = 0;
    for (int i = 0; i < 3; ++i) rest_before_[i] = rest_slow_[i];
    return out;
  }
  step_over_s_ += dt;
  if (step_over_s_ < settings_.step_time_s) return out;
  stepped_ = true;
  out.new_step = true;
  out.step_ut = step_from_before();
  return out;
}

InRunCalibration::Fit InRunCalibration::fit() const {
  Fit f{};
  const std::size_t count = history_.size();
  if (count < settings_.min_samples) return f;
  // Unknowns x = (h, c, bz): |m - h|^2 = B^2 written as (m / B) h + c = |m|^2 / (2B), and
  // up (m - h) = bz. Both rows are in µT near the solution.
  double b = 0;
  for (const Sample& s : history_) b += norm3({s.m[0] - used_[0], s.m[1] - used_[1], s.m[2] - used_[2]});
  b /= double(count);
  if (!(b > 1.0)) return f;
  Eigen::Matrix<double, 5, 5> a = Eigen::Matrix<double, 5, 5>::Zero();
  Eigen::Matrix<double, 5, 1> y = Eigen::Matrix<double, 5, 1>::Zero();
  Eigen::Vector3d up_mean = Eigen::Vector3d::Zero();
  for (const Sample& s : history_) {
    const Eigen::Vector3d m(s.m[0], s.m[1], s.m[2]);
    const Eigen::Vector3d up(s.up[0], s.up[1], s.up[2]);
    Eigen::Matrix<double, 5, 1> rn, rv;
    rn << m / b, 1.0, 0.0;
    rv << up, 0.0, 1.0;
    a += rn * rn.transpose() + rv * rv.transpose();
    y += rn * (m.squaredNorm() / (2 * b)) + rv * up.dot(m);
    up_mean += up;
  }
  auto solve = [&](double lambda) {
    Eigen::Matrix<double, 5, 5> ap = a;
    for (int i = 0; i < 3; ++i) ap(i, i) += lambda;  // prior: h = 0 (the stored calibration)
    return Eigen::Matrix<double, 5, 1>(ap.ldlt().solve(y));
  };
  auto rms = [&](const Eigen::Matrix<double, 5, 1>& x) {
    return misfit_of({x(0), x(1), x(2)}, x(3), x(4), b);
  };
  const double prior = (calibrated_ ? settings_.prior_sigma_calibrated : settings_.prior_sigma_uncalibrated) * b;
  // Noise first from a nearly unregularised solve, then the prior weighed against it.
  const double noise = std::max(rms(solve(1e-9)), 1e-3 * b);
  const double lambda = noise * noise / (prior * prior);
  const Eigen::Matrix<double, 5, 1> x = solve(lambda);
  Eigen::Matrix<double, 5, 5> ap = a;
  for (int i = 0; i < 3; ++i) ap(i, i) += lambda;
  const Eigen::Matrix<double, 5, 5> cov = noise * noise * ap.inverse();
  // Heading needs the hard iron across the field's horizontal plane, in the body frame that is
  // the plane normal to the mean up.
  const Eigen::Vector3d u = up_mean.normalized();
  const Eigen::Matrix3d proj = Eigen::Matrix3d::Identity() - u * u.transpose();
  const Eigen::Matrix3d ph = proj * cov.topLeftCorner<3, 3>() * proj;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(ph);
  f.sigma_h_ut = std::sqrt(std::max(0.0, eig.eigenvalues().maxCoeff()));
  f.h = {x(0), x(1), x(2)};
  f.residual_ut = rms(x);
  f.residual_used_ut = misfit_with(used_, b);
  if (have_step_)
    f.residual_step_ut = misfit_with({used_[0] + step_ut_[0], used_[1] + step_ut_[1], used_[2] + step_ut_[2]}, b);
  f.ok = f.sigma_h_ut < settings_.converged_sigma * b && std::isfinite(f.residual_ut);
  return f;
}

double InRunCalibration::misfit_of(const Vec3d& h_ut, double c, double bz, double b) const {
  const Eigen::Vector3d h(h_ut[0], h_ut[1], h_ut[2]);
  double sum = 0;
  for (const Sample& s : history_) {
    const Eigen::Vector3d m(s.m[0], s.m[1], s.m[2]);
    const Eigen::Vector3d up(s.up[0], s.up[1], s.up[2]);
    const double en = m.dot(h) / b + c - m.squaredNorm() / (2 * b);
    const double ev = up.dot(m - h) - bz;
    sum += en * en + ev * ev;
  }
  return std::sqrt(sum / double(2 * history_.size()));
}

double InRunCalibration::misfit_with(const Vec3d& h_ut, double b) const {
  // With the hard iron given the two constants are plain means.
  const Eigen::Vector3d h(h_ut[0], h_ut[1], h_ut[2]);
  double c = 0, bz = 0;
  for (const Sample& s : history_) {
    const Eigen::Vector3d m(s.m[0], s.m[1], s.m[2]);
    const Eigen::Vector3d up(s.up[0], s.up[1], s.up[2]);
    c += m.squaredNorm() / (2 * b) - m.dot(h) / b;
    bz += up.dot(m - h);
  }
  const double count = double(history_.size());
  return misfit_of(h_ut, c / count, bz / count, b);
}

double InRunCalibration::heading_sigma_rad(double horizontal_ut) const {
  if (state_ != InRunCalibrationState::kConverged || !(horizontal_ut > 0)) return NAN;
  return std::sqrt(used_sigma_ut_ * used_sigma_ut_ + used_residual_ut_ * used_residual_ut_) / horizontal_ut;
}

CalibrationModel InRunCalibration::compose(const CalibrationModel& stored, const Vec3d& h) {
  // apply_mag = M S (raw - b). Subtracting h after it: M S (raw - b - (M S)^-1 h).
  Eigen::Matrix3d ms;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      double v = 0;
      for (int k = 0; k < 3; ++k) v += stored.mag_to_imu[r][k] * stored.mag_soft_iron[k][c];
      ms(r, c) = v;
    }
  const Eigen::Vector3d raw = ms.inverse() * Eigen::Vector3d(h[0], h[1], h[2]);
  CalibrationModel out = stored;
  for (int i = 0; i < 3; ++i) out.mag_hard_iron_ut[i] += raw[i];
  return out;
}

}  // namespace compass::fusion
