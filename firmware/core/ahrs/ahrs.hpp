// The compass's attitude estimator (the `ahrs` estimator, EstimatorId::kAhrs). Design after VQF
// (Laidig & Seel 2023), written here from the published description:
//  - strapdown integration of the bias-corrected gyroscope into an almost-inertial frame I;
//  - inclination: the accelerometer, rotated into I and low-passed there (tau_acc), tilts I onto
//    the 6D earth frame E6 — linear accelerations average out in I because velocity is bounded;
//  - heading: the horizontal field in E6 turns E6 about the vertical onto ENU (tau_mag), unless
//    the field's norm or dip disagree with a learned reference (magnetic disturbance);
//  - gyroscope bias: one Kalman filter, measured by the gyro itself at rest and by the
//    inclination correction in motion.
// Beyond VQF: the magnetometer's latency behind the gyroscope is learned online
// (LatencyEstimator) and each field sample is paired with the attitude of the instant it
// describes (a lagging field smears the heading by rate x latency); the first field reference is
// taken even at rest, so a magnet that arrives later is recognised as a disturbance; the output
// is predicted forward over the gyroscope's group delay.
// Sample periods are measured per sensor from the timestamps, so the same parameters are right
// at any rate and with the magnetometer slower than the IMU. No heap, no exceptions.
#pragma once

#include <cmath>
#include <cstdint>

#include "core/ahrs/ahrs_settings.hpp"
#include "core/ahrs/bias_kalman.hpp"
#include "core/ahrs/latency_estimator.hpp"
#include "core/ahrs/lowpass.hpp"
#include "core/ahrs/sample_period.hpp"
#include "core/estimator.hpp"
#include "core/math/vec_quat.hpp"

namespace compass::core::ahrs {

using math::operator*;
using math::operator+;
using math::operator-;

// Read-only view of the internals, for tests, logs and the ATTITUDE flags.
template <typename T>
struct AhrsState {
  Vec3<T> gyro_bias_rad_s{};
  T gyro_bias_sigma_rad_s{};     // sqrt of the largest diagonal element of the bias covariance
  T heading_offset_rad{};        // rotation E6 -> ENU about the vertical
  T mag_ref_norm_ut{};           // learned reference field norm (0: none yet)
  T mag_ref_dip_rad{};           // learned reference dip (positive: field points down)
  T mag_reject_time_s{};         // how long the magnetometer has been rejected
  T mag_latency_s{};             // learned delay of the magnetometer behind the gyroscope
  std::uint32_t non_finite_readings{0};  // readings dropped because a component was NaN/inf
  bool at_rest{false};
  bool rest_hold{false};         // at rest, gyroscope not integrated, attitude from the averages
  bool mag_disturbed{true};
  bool acc_rejected{false};
};

template <typename T>
class Ahrs final : public Estimator<T> {
 public:
  explicit Ahrs(const AhrsSettings& settings = AhrsSettings{}) : settings_(settings) { reset(); }

  void update(const EstimatorInput<T>& in) override {
    // A non-finite reading would poison the state for good: drop it and count it.
    if (in.gyro_rad_s.valid) {
      if (finite(in.gyro_rad_s.value)) update_gyro(in.gyro_rad_s); else ++state_.non_finite_readings;
    }
    if (in.acc_m_s2.valid) {
      if (finite(in.acc_m_s2.value)) update_acc(in.acc_m_s2); else ++state_.non_finite_readings;
    }
    if (in.mag_ut.valid) {
      if (finite(in.mag_ut.value)) update_mag(in.mag_ut); else ++state_.non_finite_readings;
    }
  }

  EstimatorOutput<T> output() const override {
    EstimatorOutput<T> out;
    out.time_us = time_us_;
    out.q_body_to_enu = quat9d();
    std::uint16_t flags = 0;
    if (!have_acc_) flags |= kFlagInitialising;
    if (have_mag_ && state_.mag_disturbed && settings_.mag_disturbance_rejection && k_mag_init_ == T(0))
      flags |= kFlagMagDisturbance;
    if (state_.acc_rejected) flags |= kFlagAccRejected;
    if (!have_mag_) flags |= kFlagMagUnavailable;
    if (state_.gyro_bias_sigma_rad_s < hold_.bias_converged_rad_s) flags |= kFlagGyroBiasConverged;
    if (state_.at_rest) flags |= kFlagAtRest;
    if (gyro_saturated_) flags |= kFlagGyroSaturated;
    out.flags = flags;
    // Random part (integrated by the filter) plus the magnetometer's systematic floor.
    T sigma = math::sqrt(heading_var_rad2_ + (have_mag_ ? hold_.floor2 : T(0)));
    out.heading_accuracy_rad = sigma < kPi ? sigma : kPi;
    return out;
  }

  void reset() override {
    q_gyr_ = Quat<T>{};
    q_acc_ = Quat<T>{};
    state_ = AhrsState<T>{};
    gyro_period_.reset();
    acc_period_.reset();
    mag_period_.reset();
    acc_lp_.reset();
    rest_gyro_lp_.reset();
    rest_acc_lp_.reset();
    motion_lp_.reset();
    mag_norm_dip_lp_.reset();
    // The motion-bias measurement's, the rest detector's and the field norm/dip filters: their
    // last bits are far below the sensor noise (the inclination filter keeps its compensated sum).
    mag_norm_dip_lp_.set_compensated(false);
    motion_lp_.set_compensated(false);
    rest_gyro_lp_.set_compensated(false);
    rest_acc_lp_.set_compensated(false);
    configure_acc_filters(T(0.01));
    configure_gyro_filters(T(0.01));
    configure_mag_filters(T(0.01));
    bias_.reset(square(deg(settings_.bias_sigma_init_deg_s)));
    state_.gyro_bias_sigma_rad_s = bias_.sigma();
    rest_gyro_lp_value_ = Vec3<T>{};
    end_rest();  // state_ is reset: no hold to end, the rest timers and averages restart
    hold_.moved = false;
    mag_candidate_norm_ = T(-1);
    mag_candidate_dip_ = T(0);
    mag_candidate_time_s_ = T(0);
    mag_undisturbed_time_s_ = T(0);
    k_mag_init_ = T(1);
    heading_var_rad2_ = kPi * kPi;
    time_us_ = 0;
    have_acc_ = have_mag_ = false;
    hist_head_ = hist_count_ = 0;
    motion_phase_ = 0;
    mag_latency_.reset();
    last_gyro_ = Vec3<T>{};
    gyro_saturated_ = false;
    sin_anomaly_heading_ = math::sin(deg(settings_.mag_anomaly_heading_deg));

  }

  EstimatorId id() const override { return EstimatorId::kAhrs; }

  const AhrsState<T>& state() const { return state_; }
  const AhrsSettings& settings() const { return settings_; }
  // Orientation without the magnetometer (heading arbitrary but continuous).
  Quat<T> quat6d() const { return q_acc_ * q_gyr_; }

  // Hooks for a caller that judges the field by more than its norm and dip (the host's in-run
  // calibration). Unused, they change nothing.
  // While held, no field sample moves the heading: it is carried by the gyroscope and its
  // variance grows as during a rejection.
  void hold_heading(bool on) { heading_hold_ = on; }
  // The field's correction changed (new hard/soft iron): the learned norm and dip no longer
  // apply and are learned again as at switch-on; restart_heading also lets the heading converge
  // afresh, as at switch-on (the old one came from the wrongly corrected field).
  void forget_field_reference(bool restart_heading) {
    state_.mag_ref_norm_ut = T(0);
    state_.mag_ref_dip_rad = T(0);
    state_.mag_disturbed = true;
    mag_candidate_norm_ = T(-1);
    mag_candidate_time_s_ = T(0);
    mag_undisturbed_time_s_ = T(0);
    if (restart_heading) {
      k_mag_init_ = T(1);
      heading_var_rad2_ = kPi * kPi;
    }
  }

 private:
  static constexpr T kPi = T(3.14159265358979323846);
  static bool finite(const Vec3<T>& v) { return math::is_finite(v.x) && math::is_finite(v.y) && math::is_finite(v.z); }
  // Degrees (the settings' unit) to radians, in T: the float build never touches double.
  static constexpr T deg(float v) { return T(v) * (kPi / T(180)); }  // one multiplication
  template <typename U>
  static U square(U v) { return v * v; }

  // The gyro-integrated attitude `back` samples ago (0 = now; clamped to the history kept).
  Quat<T> q_gyr_back(int back) const {
    if (back <= 0 || hist_count_ == 0) return q_gyr_;
    if (back >= hist_count_) back = hist_count_ - 1;
    return hist_q_[(hist_head_ - 1 - back + 2 * kHist) % kHist];
  }
  // The same a fractional number of samples back (normalised linear interpolation).
  Quat<T> q_gyr_latency(T back) const {
    const int i = int(back);
    const T f = back - T(i);
    const Quat<T> a = q_gyr_back(i);
    if (!(f > T(0))) return a;
    Quat<T> b = q_gyr_back(i + 1);
    if (a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z < T(0)) b = Quat<T>{-b.w, -b.x, -b.y, -b.z};
    // Neighbouring attitudes: the blend is unit to rounding, no square root needed.
    return math::renormalized(Quat<T>{a.w + f * (b.w - a.w), a.x + f * (b.x - a.x), a.y + f * (b.y - a.y),
                                      a.z + f * (b.z - a.z)});
  }
  bool turning() const {
    const Vec3<T> w = last_gyro_ - state_.gyro_bias_rad_s;
    return math::dot(w, w) >= lim_.latency_min_rate2;  // squared: no square root
  }
  // Feeds a latency estimator with `v` seen through the attitude of each candidate instant
  // (`pre` maps I to the world frame the vector is constant in).
  template <typename Est>
  void learn_latency(Est& est, const Quat<T>& pre, const Vec3<T>& v, const typename Est::Gains& gains) {
    if (!settings_.latency_estimation || hist_count_ < Est::kCandidates) return;
    // pre as a matrix, built once: 9 multiplications per candidate instead of a quaternion
    // product (16) before the rotation.
    T r[9];
    math::to_matrix(pre, r);
    Vec3<T> c[Est::kCandidates];
    for (int j = 0; j < Est::kCandidates; ++j) c[j] = math::mul(r, math::rotate(q_gyr_back(j), v));
    est.update(c, turning(), gains, settings_.latency);
  }

  Quat<T> quat9d() const {
    Quat<T> q = math::about_z(state_.heading_offset_rad) * quat6d();
    // The gyroscope's reading describes the motion gyro_latency_s ago (its decimation and
    // low-pass group delay), and integrating each reading over the period that ends at it
    // already puts the attitude half a period ahead: predict over the difference.
    if (settings_.gyro_latency_s > 0.0f && gyro_period_.known() && !state_.rest_hold) {
      const T lead_s = T(settings_.gyro_latency_s) - T(0.5) * gyro_period_.period_s();
      q = q * math::from_small_rotation_vector(lead_s * (last_gyro_ - state_.gyro_bias_rad_s));
    }
    return math::renormalized(q);  // a product of unit quaternions
  }

  void note_time(std::uint64_t t) {
    if (t > time_us_) time_us_ = t;
  }

  // Filter configuration runs in T too (float: a few microseconds per period change): a single
  // double operation here links the soft-double library and double libm into the image.
  void configure_gyro_filters(T dt) {
    rest_gyro_lp_.configure(T(settings_.rest_filter_tau_s), dt);
    // Rate-independent thresholds too: this runs once from reset() and keeps it small.
    hold_.rate_rad_s = deg(settings_.rest_rate_threshold_deg_s);
    hold_.bias_converged_rad_s = deg(settings_.bias_sigma_motion_deg_s) * T(1.5);
    hold_.departure_rad = deg(settings_.rest_departure_deg);
    hold_.motion_rad2 = square(deg(settings_.rest_hold_motion_deg));
    hold_.floor2 = square(deg(settings_.mag_heading_floor_deg));
    hold_.noise2 = square(deg(settings_.mag_heading_noise_deg));
    // Per-sample limits in T, converted here once instead of a multiplication (a library call on
    // the MCU) per use per sample; squared where they bound a squared norm.
    lim_.gyro_range = deg(settings_.gyro_range_deg_s);
    lim_.bias_clip = deg(settings_.bias_clip_deg_s);
    lim_.rest_gyro2 = square(deg(settings_.rest_gyro_threshold_deg_s));
    lim_.rest_acc2 = square(T(settings_.rest_acc_threshold_m_s2));
    lim_.drift_floor = deg(settings_.heading_drift_floor_deg_s);
    lim_.scale_error2 = square(T(settings_.gyro_scale_error));
    lim_.bias_p0 = square(deg(settings_.bias_sigma_init_deg_s));
    lim_.latency_min_rate2 = square(deg(settings_.latency_min_rate_deg_s));
    lim_.mag_new_min_gyro2 = square(deg(settings_.mag_new_min_gyro_deg_s));
    lim_.mag_noise = deg(settings_.mag_heading_noise_deg);
    lim_.mag_dip = deg(settings_.mag_dip_threshold_deg);
  }
  void configure_acc_filters(T dt) {
    acc_dt_s_ = dt;
    acc_inv_dt_ = T(1) / dt;
    configure_acc_lp();
    rest_acc_lp_.configure(T(settings_.rest_filter_tau_s), dt);
    // The motion measurement (R and R b low-passed, then the Kalman rows) every motion_every_-th
    // sample, ~36 ms apart: the low-pass's cutoff (0.075 Hz at tau_acc 3 s) is far below that rate,
    // and the measurement noise below is scaled so that the steady-state covariance is the same.
    // (Every sample, it costs a fifth of the MCU's instructions; BROAD's figures move by < 3e-4 deg.)
    const T every = T(kMotionPeriodS) / dt;
    motion_every_ = every >= T(kMotionEveryMax) ? kMotionEveryMax : (every >= T(1) ? int(every) : 1);
    motion_lp_.configure(T(settings_.tau_acc_s), T(motion_every_) * dt);
    // Bias Kalman filter, per accelerometer update. The process noise lets the bias uncertainty
    // grow by 0.1 °/s per forgetting time; the measurement noise is chosen so that the steady-state
    // covariance (predicted every sample, measured every n-th) equals the configured sigma:
    // W = p^2 / (n V) + p (n = 1 at rest, motion_every_ in motion).
    // Magnitudes (rad^2/s^2): V ~ 1e-10, W ~ 1e-6, W/forgetting ~ 1e-2: inside float's range.
    bias_v_ = square(deg(0.1f)) * dt / T(settings_.bias_forgetting_time_s);
    const T p_motion = square(deg(settings_.bias_sigma_motion_deg_s));
    bias_motion_w_ = square(p_motion) / (T(motion_every_) * bias_v_) + p_motion;
    bias_vertical_w_ = bias_motion_w_ / (settings_.bias_vertical_forgetting > 1e-10f
                                             ? T(settings_.bias_vertical_forgetting) : T(1e-10f));
    const T p_rest = square(deg(settings_.bias_sigma_rest_deg_s));
    bias_rest_w_ = square(p_rest) / bias_v_ + p_rest;
  }
  // Held, the inclination filter is the growing average (time constant rest_max_averaging_s).
  void configure_acc_lp() {
    acc_lp_.configure(T(state_.rest_hold ? settings_.rest_max_averaging_s : settings_.tau_acc_s), acc_dt_s_);
  }
  void configure_mag_filters(T dt) {
    mag_dt_s_ = dt;
    mag_norm_dip_lp_.configure(T(settings_.mag_current_tau_s), dt);
    k_mag_ = gain_for(T(settings_.tau_mag_s), dt);
    k_mag_ref_ = gain_for(T(settings_.mag_ref_tau_s), dt);
    hold_.k_az_lp = gain_for(T(2) * T(settings_.rest_filter_tau_s), dt);
    hold_.mag_n_max = T(settings_.rest_max_averaging_s) / dt;
    mag_latency_gains_ = LatencyEstimator<T, kHist>::gains(settings_.latency, dt);
  }
  // First-order filter gain for time constant tau at period dt.
  // 1 - exp(-dt/tau) via expm1: no cancellation when dt << tau (float keeps its precision).
  static T gain_for(T tau, T dt) {
    if (!(tau > T(0))) return T(1);
    return -math::expm1(-dt / tau);
  }

  // A bias-corrected mean rate beyond what the known bias explains: a slow, steady rotation.
  bool slow_rotation() const {
    const T sigma = state_.gyro_bias_sigma_rad_s;
    if (!(hold_.rate_rad_s > T(0)) || !(sigma < hold_.bias_converged_rad_s)) return false;
    const T th = T(3) * sigma > hold_.rate_rad_s ? T(3) * sigma : hold_.rate_rad_s;
    const Vec3<T> d = rest_gyro_lp_value_ - state_.gyro_bias_rad_s;
    return math::dot(d, d) >= th * th;
  }
  // Motion: rest, the hold and its averages restart.
  void end_rest() {
    state_.at_rest = false;
    hold_.vetoed = false;
    hold_.moved = true;
    end_hold();
  }
  // Motion too small for the rest detector, or a departure from the averages: the hold and its
  // averages restart (rest for the bias goes on). A hold ends with the motion seen since it
  // began, and the inclination filter restarts from the average.
  void end_hold() {
    rest_time_s_ = T(0);  // at_rest (for the bias) stays; the hold restarts after rest_min_time_s
    if (state_.rest_hold) {
      q_gyr_ = math::normalized(q_gyr_ * math::from_rotation_vector(hold_.rot));
      hold_.rot = Vec3<T>{};
      state_.rest_hold = false;
      configure_acc_lp();  // goes on from the average
    }
    hold_.mag_n = T(0);
  }

  void update_gyro(const SensorReading<T>& r) {
    note_time(r.time_us);
    const T dt = gyro_period_.step(r.time_us);
    if (gyro_period_.changed()) configure_gyro_filters(gyro_period_.period_s());
    const Vec3<T> g = r.value;
    if (settings_.gyro_range_deg_s > 0.0f) {
      const T range = lim_.gyro_range;
      gyro_saturated_ = std::fabs(g.x) >= range || std::fabs(g.y) >= range || std::fabs(g.z) >= range;
    }
    // Rest detection, gyroscope half: deviation from its own recent mean, and a mean small
    // enough to be a bias.
    const T gv[3] = {g.x, g.y, g.z};
    const T* lp = rest_gyro_lp_.step(gv);
    rest_gyro_lp_value_ = Vec3<T>{lp[0], lp[1], lp[2]};
    const T dev = square(g.x - lp[0]) + square(g.y - lp[1]) + square(g.z - lp[2]);
    const T clip = lim_.bias_clip;
    // Threshold tests as magnitude tests (dev >= threshold: dev is a sum of squares): integer
    // comparisons on the MCU instead of float library calls.
    if (!math::abs_below(dev, lim_.rest_gyro2) || math::abs_above(lp[0], clip) ||
        math::abs_above(lp[1], clip) || math::abs_above(lp[2], clip) || slow_rotation()) {
      end_rest();
    }
    // Strapdown integration (exact for a constant rate over the step).
    const Vec3<T> w = g - state_.gyro_bias_rad_s;
    last_gyro_ = g;
    if (math::positive(dt)) {
      if (state_.rest_hold) {
        // Held: the true rate is zero. Only the deviation from the rest mean is kept (bounded,
        // free of the bias), so the first instants of a motion are not lost when the hold ends.
        hold_.rot = hold_.rot + dt * (g - rest_gyro_lp_value_);
        if (math::dot(hold_.rot, hold_.rot) > hold_.motion_rad2) end_hold();
      } else {
        // One sample's rotation: series instead of sqrt, division and trig; the product of unit
        // quaternions renormalised without a square root.
        q_gyr_ = math::renormalized(q_gyr_ * math::from_small_rotation_vector(dt * w));
      }
      hist_q_[hist_head_] = q_gyr_;
      hist_head_ = (hist_head_ + 1) % kHist;
      if (hist_count_ < kHist) ++hist_count_;
      // Heading uncertainty grows with the vertical bias uncertainty while integrating.
      // Heading uncertainty while integrating: the vertical bias uncertainty drifts it linearly
      // (d sigma/dt = sigma_b), scale-factor and misalignment errors add a random walk that grows
      // with the rate.
      const T drift = state_.gyro_bias_sigma_rad_s + lim_.drift_floor;
      const T rot2 = lim_.scale_error2 * math::dot(w, w);  // (scale error x rate)^2: no square root
      heading_var_rad2_ += dt * (T(2) * math::sqrt(heading_var_rad2_) * drift +
                                    rot2 * T(settings_.gyro_scale_error_correlation_s));
      if (math::abs_above(heading_var_rad2_, kPi * kPi)) heading_var_rad2_ = kPi * kPi;
    }
  }

  void update_acc(const SensorReading<T>& r) {
    note_time(r.time_us);
    const Vec3<T> a = r.value;
    if (a.x == T(0) && a.y == T(0) && a.z == T(0)) return;
    acc_period_.step(r.time_us);
    if (acc_period_.changed()) configure_acc_filters(acc_period_.period_s());
    have_acc_ = true;

    // Rest detection, accelerometer half.
    if (settings_.rest_bias_estimation) {
      const T av[3] = {a.x, a.y, a.z};
      const T* lp = rest_acc_lp_.step(av);
      const T dev = square(a.x - lp[0]) + square(a.y - lp[1]) + square(a.z - lp[2]);
      if (!math::abs_below(dev, lim_.rest_acc2)) {
        end_rest();
      } else {
        rest_time_s_ += acc_dt_s_;
        if (rest_time_s_ >= T(settings_.rest_min_time_s)) {
          state_.at_rest = true;
          // Held only with the bias known: else a slow turn cannot be told from rest.
          if (settings_.rest_hold && !state_.rest_hold && !hold_.vetoed &&
              state_.gyro_bias_sigma_rad_s < hold_.bias_converged_rad_s) {
            // The inclination filter becomes a running mean (then a low-pass of the longest
            // averaging time), seeded with the rest detector's low-pass of the still samples
            // (not the inclination filter's, which still holds the errors of the last motion).
            state_.rest_hold = true;
            hold_.rot = Vec3<T>{};
            hold_.az_mean = hold_.az_lp = T(0);
            hold_.prior = state_.heading_offset_rad;
            hold_.p0 = heading_var_rad2_;
            hold_.mag_n = T(0);
            configure_acc_lp();
            const Vec3<T> still_i = math::rotate(q_gyr_, Vec3<T>{lp[0], lp[1], lp[2]});
            const T si[3] = {still_i.x, still_i.y, still_i.z};
            acc_lp_.restart_average(si, T(settings_.rest_filter_tau_s) / acc_dt_s_);
          }
        }
      }
    }

    // Low-pass the accelerometer in the almost-inertial frame, then bring it into E6 (held at
    // rest, I does not move: the low-pass is then the average since the hold began).
    const Vec3<T> acc_i = math::rotate(q_gyr_, a);
    const T ai[3] = {acc_i.x, acc_i.y, acc_i.z};
    const T* lp = acc_lp_.step(ai);
    const Vec3<T> acc_lp_i{lp[0], lp[1], lp[2]};
    Vec3<T> acc_e = math::rotate(q_acc_, acc_lp_i);
    const T n = math::norm(acc_e);
    if (!math::positive(n)) return;
    state_.acc_rejected = math::abs_above(n - T(9.81), T(settings_.acc_rejection_m_s2));
    acc_e = math::reciprocal(n) * acc_e;

    // Inclination correction: the smallest rotation that takes acc_e onto +z.
    if (!state_.acc_rejected) {
      // corr = (qw, cx, cy, 0) is unit; the product with its z = 0 written out (12 of the 16
      // multiplications), renormalised without a square root; one division for both components.
      const T qw = math::sqrt((acc_e.z + T(1)) * T(0.5));
      T cw = T(0), cx = T(1), cy = T(0);  // upside down: half a turn about x
      if (math::abs_above(qw, T(1e-6))) {
        const T half_inv = T(0.5) * math::reciprocal(qw);  // the same bits as 0.5 / qw
        cw = qw;
        cx = acc_e.y * half_inv;
        cy = -acc_e.x * half_inv;
      }
      const Quat<T>& q = q_acc_;
      q_acc_ = math::renormalized(Quat<T>{cw * q.w - cx * q.x - cy * q.y, cw * q.x + cx * q.w + cy * q.z,
                                          cw * q.y - cx * q.z + cy * q.w, cw * q.z + cx * q.y - cy * q.x});
    }

    update_bias(acc_e);
  }

  void update_bias(const Vec3<T>& acc_e) {
    if (!settings_.motion_bias_estimation && !settings_.rest_bias_estimation) return;
    const Vec3<T> b = bias_.bias();
    const T clip = lim_.bias_clip;
    const bool motion_step = ++motion_phase_ >= motion_every_;
    if (motion_step) motion_phase_ = 0;
    // Rotation matrix of body -> E6.
    T r[9]{};
    T rb[2]{};
    if (motion_step) {
      math::to_matrix(quat6d(), r);
      // The inclination correction sees the bias through the same low-pass as the accelerometer:
      // filter R and R b alike, so the bias measured in motion is consistent with the correction.
      // One filter of 11 channels (R, then R b's two horizontal rows): one start-up mean, one
      // coefficient set.
      T u[11];
      for (int i = 0; i < 9; ++i) u[i] = r[i];
      u[9] = r[0] * b.x + r[1] * b.y + r[2] * b.z;
      u[10] = r[3] * b.x + r[4] * b.y + r[5] * b.z;
      const T* lp = motion_lp_.step(u);
      for (int i = 0; i < 9; ++i) r[i] = lp[i];
      rb[0] = lp[9];
      rb[1] = lp[10];
    }

    T e[3]{};
    T w[3]{};
    const T* h = nullptr;  // none: H = I
    if (state_.at_rest && settings_.rest_bias_estimation) {
      const Vec3<T>& g = rest_gyro_lp_value_;
      e[0] = g.x - b.x;
      e[1] = g.y - b.y;
      e[2] = g.z - b.z;
      w[0] = w[1] = w[2] = bias_rest_w_;
    } else if (motion_step && settings_.motion_bias_estimation && !state_.acc_rejected) {
      const T inv_dt = acc_inv_dt_;
      e[0] = -acc_e.y * inv_dt + rb[0] - (r[0] * b.x + r[1] * b.y + r[2] * b.z);
      e[1] = acc_e.x * inv_dt + rb[1] - (r[3] * b.x + r[4] * b.y + r[5] * b.z);
      e[2] = -(r[6] * b.x + r[7] * b.y + r[8] * b.z);
      h = r;
      w[0] = w[1] = bias_motion_w_;
      w[2] = bias_vertical_w_;
    } else {
      w[0] = T(-1);
    }

    // Predict: the bias may wander (also when there is no measurement).
    bias_.predict(bias_v_, lim_.bias_p0);
    if (w[0] >= T(0)) bias_.update(e, h, w, clip);
    state_.gyro_bias_rad_s = bias_.bias();
    state_.gyro_bias_sigma_rad_s = bias_.sigma();
  }

  void update_mag(const SensorReading<T>& r) {
    note_time(r.time_us);
    const Vec3<T> m = r.value;
    if (m.x == T(0) && m.y == T(0) && m.z == T(0)) return;
    mag_period_.step(r.time_us);
    if (mag_period_.changed()) configure_mag_filters(mag_period_.period_s());
    have_mag_ = true;
    const T dt = mag_dt_s_;
    const Vec3<T> mag_e = math::rotate(q_acc_ * q_gyr_latency(mag_latency_.latency_samples()), m);

    if (settings_.mag_disturbance_rejection) update_mag_disturbance(mag_e, dt);
    if (!state_.mag_disturbed || !settings_.mag_disturbance_rejection) {
      learn_latency(mag_latency_, q_acc_, m, mag_latency_gains_);
      state_.mag_latency_s = mag_latency_.latency_samples() * gyro_period_.period_s();
    }

    // Disagreement between the field's azimuth in E6 and the current heading offset.
    const T azimuth = math::atan2(mag_e.x, mag_e.y);
    const T dis = math::wrap_pi(azimuth - state_.heading_offset_rad);
    // Held at rest with the field usable (undisturbed, or no reference to judge it by yet): a
    // field whose recent azimuth (over 2 rest_filter_tau_s) leaves its average since the hold
    // began is a rotation the gyro tests missed; else the heading combines the estimate at the
    // hold's start with the field's growing average.
    const bool usable = !heading_hold_ && (!settings_.mag_disturbance_rejection || !state_.mag_disturbed ||
                                           state_.mag_ref_norm_ut == T(0));
    bool held = false, departed = false;
    if (state_.rest_hold && usable) {
      if (hold_.mag_n == T(0)) hold_.az_ref = azimuth;
      const T rel = math::wrap_pi(azimuth - hold_.az_ref);
      if (hold_.mag_n < hold_.mag_n_max) hold_.mag_n += T(1);  // bounded window, bounded count
      const T k_mean = T(1) / hold_.mag_n;
      hold_.az_mean += k_mean * (rel - hold_.az_mean);
      // The recent azimuth starts as a running mean too (a first-order filter would remember
      // its first sample's noise for its whole time constant).
      // Each sample moves it by at most the departure angle: a turn is gradual, a jump is a
      // disturbance the norm/dip test flags a sample or two later.
      T step = rel - hold_.az_lp;
      const T cap = hold_.departure_rad;
      step = step > cap ? cap : (step < -cap ? -cap : step);
      hold_.az_lp += (k_mean > hold_.k_az_lp ? k_mean : hold_.k_az_lp) * step;
      // Judged once the average spans the recent window (else its own noise would end the hold).
      if (hold_.mag_n * hold_.k_az_lp > T(1) && std::fabs(hold_.az_lp - hold_.az_mean) > hold_.departure_rad) {
        // The compass turns slower than the gyro tests see (or the field moves): no more holds
        // until a motion the rest detector sees; tau_mag tracks the field meanwhile.
        end_hold();
        hold_.vetoed = true;
        departed = true;  // a field turning away at rest is suspect: this sample is not used
      } else {
        held = true;
      }
    }
    T k = k_mag_;
    if (settings_.mag_disturbance_rejection) {
      if (state_.mag_disturbed) {
        if (state_.mag_reject_time_s <= T(settings_.mag_max_rejection_time_s)) {
          state_.mag_reject_time_s += dt;
          k = T(0);
        } else {
          k /= T(settings_.mag_rejection_factor);
        }
      } else {
        state_.mag_reject_time_s -= T(settings_.mag_rejection_factor) * dt;
        if (state_.mag_reject_time_s < T(0)) state_.mag_reject_time_s = T(0);
      }
    }
    if (state_.rest_hold || departed || heading_hold_) {
      k = T(0);  // held and the field unusable: nothing moves the heading
    }
    // Fast initial convergence: gain at least 1/N for the N-th sample while N < tau/dt.
    if (k_mag_init_ != T(0) && !heading_hold_) {
      if (k < k_mag_init_) k = k_mag_init_;
      k_mag_init_ = k_mag_init_ / (k_mag_init_ + T(1));
      if (k_mag_init_ * T(settings_.tau_mag_s) < dt) k_mag_init_ = T(0);
    }
    if (held) {
      // Held: the estimate at the hold's start (variance p0) and the field's average (variance
      // floor^2 + noise^2 / n: its systematic part does not average out) combined by their
      // variances. A heading left uncertain by the motion goes to the field at once; a good one
      // is kept, and no longer drifts with the gyro.
      const T d = math::wrap_pi(hold_.az_ref + hold_.az_mean - hold_.prior);
      // The field's systematic error counts against a heading carried through a motion; one
      // never moved (switched on and left still) comes from this very field and shares it.
      const T var_field = (hold_.moved ? hold_.floor2 : T(0)) + hold_.noise2 / hold_.mag_n;
      const T w = hold_.p0 / (hold_.p0 + var_field);
      state_.heading_offset_rad = math::wrap_pi(hold_.prior + w * d);
      heading_var_rad2_ = (T(1) - w) * hold_.p0;
      return;
    }
    state_.heading_offset_rad = math::wrap_pi(state_.heading_offset_rad + k * dis);
    if (k > T(0)) {
      const T sm = lim_.mag_noise;
      heading_var_rad2_ = square(T(1) - k) * heading_var_rad2_ + square(k * sm);
    }
  }

  // Relative norm change tolerated: an anomaly that changes |B| by dB can turn the horizontal
  // field by up to dB / H, so the tolerance follows from the heading error accepted and the dip
  // (|B| = H / cos(dip)): strict where the horizontal field is weak, lenient near the equator.
  T norm_threshold(T dip_rad) const {
    if (settings_.mag_norm_threshold > 0.0f) return T(settings_.mag_norm_threshold);
    const T th = sin_anomaly_heading_ * math::cos(dip_rad);
    return th > T(settings_.mag_norm_threshold_floor) ? th : T(settings_.mag_norm_threshold_floor);
  }

  void update_mag_disturbance(const Vec3<T>& mag_e, T dt) {
    const T n = math::norm(mag_e);
    // Dip as atan2 (asin would link another 750 B of libm on the MCU).
    T nd[2] = {n, -math::atan2(mag_e.z, math::sqrt(mag_e.x * mag_e.x + mag_e.y * mag_e.y))};
    const T* lp = mag_norm_dip_lp_.step(nd);
    nd[0] = lp[0];
    nd[1] = lp[1];
    const T dip_th = lim_.mag_dip;
    const T norm_th = norm_threshold(state_.mag_ref_dip_rad);
    if (math::abs_below(nd[0] - state_.mag_ref_norm_ut, norm_th * state_.mag_ref_norm_ut) &&
        math::abs_below(nd[1] - state_.mag_ref_dip_rad, dip_th)) {
      mag_undisturbed_time_s_ += dt;
      if (mag_undisturbed_time_s_ >= T(settings_.mag_min_undisturbed_time_s)) {
        state_.mag_disturbed = false;
        state_.mag_ref_norm_ut += k_mag_ref_ * (nd[0] - state_.mag_ref_norm_ut);
        state_.mag_ref_dip_rad += k_mag_ref_ * (nd[1] - state_.mag_ref_dip_rad);
      }
    } else {
      mag_undisturbed_time_s_ = T(0);
      state_.mag_disturbed = true;
    }
    // A new field that stays steady while the compass turns is the new normal (e.g. after the
    // compass was mounted somewhere else): accept it as the reference.
    const T cand_th = norm_threshold(mag_candidate_dip_);
    if (math::abs_below(nd[0] - mag_candidate_norm_, cand_th * mag_candidate_norm_) &&
        math::abs_below(nd[1] - mag_candidate_dip_, dip_th)) {
      // Turning proves the field is not a magnet that moves with us; the very first reference is
      // taken even at rest (a compass switched on on a desk must not stay rejected until moved).
      if (state_.mag_ref_norm_ut == T(0) ||
          math::dot(rest_gyro_lp_value_, rest_gyro_lp_value_) >= lim_.mag_new_min_gyro2)
        mag_candidate_time_s_ += dt;
      mag_candidate_norm_ += k_mag_ref_ * (nd[0] - mag_candidate_norm_);
      mag_candidate_dip_ += k_mag_ref_ * (nd[1] - mag_candidate_dip_);
      if (state_.mag_disturbed &&
          (mag_candidate_time_s_ >= T(settings_.mag_new_time_s) ||
           (state_.mag_ref_norm_ut == T(0) && mag_candidate_time_s_ >= T(settings_.mag_new_first_time_s)))) {
        state_.mag_ref_norm_ut = mag_candidate_norm_;
        state_.mag_ref_dip_rad = mag_candidate_dip_;
        state_.mag_disturbed = false;
        mag_undisturbed_time_s_ = T(settings_.mag_min_undisturbed_time_s);
      }
    } else {
      mag_candidate_time_s_ = T(0);
      mag_candidate_norm_ = nd[0];
      mag_candidate_dip_ = nd[1];
    }
  }

  AhrsSettings settings_;
  AhrsState<T> state_{};
  Quat<T> q_gyr_{};  // body -> I
  Quat<T> q_acc_{};  // I -> E6
  SamplePeriod<T> gyro_period_, acc_period_, mag_period_;
  LowPass<T, 3> acc_lp_, rest_gyro_lp_, rest_acc_lp_;
  LowPass<T, 11> motion_lp_;  // R body -> E6 and R b (horizontal rows), for the motion bias
  LowPass<T, 2> mag_norm_dip_lp_;
  BiasKalman<T> bias_{};
  T bias_v_{}, bias_motion_w_{}, bias_vertical_w_{}, bias_rest_w_{};
  T k_mag_{}, k_mag_ref_{};
  T sin_anomaly_heading_{};
  T acc_dt_s_{}, mag_dt_s_{};  // set by reset()
  Vec3<T> rest_gyro_lp_value_{};
  T rest_time_s_{};
  T acc_inv_dt_{};  // 1 / acc_dt_s_
  // Settings converted to the per-sample form once (configure_gyro_filters).
  struct Limits {
    T gyro_range, bias_clip, rest_gyro2, rest_acc2, drift_floor, scale_error2, bias_p0;
    T latency_min_rate2, mag_new_min_gyro2, mag_noise, mag_dip;
  } lim_{};
  // Rest hold, in one trivially copyable block (the device constructs and copies the estimator:
  // one memset and one memcpy instead of a store per member).
  struct HoldState {
    Vec3<T> rot;                 // rotation seen beyond the rest mean while held (rad)
    T mag_n, mag_n_max;          // field samples in the average, its longest window
    T az_ref, az_mean, az_lp, k_az_lp;  // field azimuth: first, average and recent (rad), recent's gain
    T rate_rad_s, departure_rad, motion_rad2, bias_converged_rad_s;  // thresholds
    T prior, p0, floor2, noise2;  // heading at the hold's start, its variance; the field's (rad^2)
    bool vetoed;                  // the field departed: no hold until the next motion
    bool moved;                   // a motion was seen since reset()
  } hold_{};
  T mag_candidate_norm_{}, mag_candidate_dip_{}, mag_candidate_time_s_{}, mag_undisturbed_time_s_{};
  T k_mag_init_{};
  T heading_var_rad2_{};  // variance of the random heading error
  std::uint64_t time_us_{0};
  static constexpr float kMotionPeriodS = 0.036f;  // motion measurement period (8 samples at 224 Hz)
  static constexpr int kMotionEveryMax = 8;        // at most every 8th sample (the rate measured)
  int motion_every_{1}, motion_phase_{0};
  static constexpr int kHist = 8;  // gyro attitudes kept: the latency candidates
  Quat<T> hist_q_[kHist]{};
  int hist_head_{0}, hist_count_{0};
  LatencyEstimator<T, kHist> mag_latency_{};
  typename LatencyEstimator<T, kHist>::Gains mag_latency_gains_{};
  Vec3<T> last_gyro_{};
  bool have_acc_{false}, have_mag_{false}, gyro_saturated_{false};
  bool heading_hold_{false};  // hold_heading(): kept across reset(), it is the caller's decision
};

}  // namespace compass::core::ahrs
