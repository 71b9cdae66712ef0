#include "bridge/fusion/host_fusion.hpp"

#include <chrono>
#include <cmath>
#include <ctime>

#include "bridge/fusion/declination.hpp"
#include "bridge/fusion/in_run_calibration.hpp"
#include "core/ahrs/ahrs.hpp"
// GCC 12 at -O3 reports a false -Wstringop-overflow inside ThesisEstimator::reset() when it is
// inlined here (a known GCC 12 false positive with arrays of small structs); the code is correct.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstringop-overflow"
#include "core/thesis/thesis_estimator.hpp"
#pragma GCC diagnostic pop

namespace compass::fusion {
namespace {

constexpr double kRadToDeg = 57.29577951308232;

bool finite3(const Vec3d& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

core::Vec3<double> cv(const Vec3d& v) { return {v[0], v[1], v[2]}; }

bool is_identity(const CalibrationModel& c) { return c.id == 0; }

// Heading accuracy model (1-sigma, degrees where named so).
// Without any calibration and before the in-run estimate converges, the hard iron is unknown and
// can turn the heading by anything: the claim stays wide.
constexpr double kUncalibratedHeadingSigmaDeg = 45.0;
// A stored calibration whose fit residual is unknown is taken at the residual a fit may have to
// pass (MagFitSettings::max_residual_ut).
constexpr double kStoredResidualUnknownUt = 1.0;
// A min/max (diagonal) calibration leaves the soft iron's cross terms: it counts double.
constexpr double kMinMaxResidualFactor = 2.0;

// The heading error a field misfit of r µT leaves, as a fraction of r / H: the heading follows the
// field over many attitudes (tau_mag), and only the misfit across the horizontal field turns it.
// Frozen at 0.3 by leave-one-out on BROAD's stated-1-sigma coverage (0.3 in six of ten folds,
// 0.4 in three; each fold chose without its own trial).
constexpr double kResidualToHeading = 0.3;

// An in-run estimate with no stored calibration under it has no soft iron: the misfit the hard-iron
// fit leaves understates the heading error of the soft iron it cannot model. Frozen at 3 on the
// uncalibrated simulator scenarios (3 seeds each: converged 1-sigma coverage 0.67..0.80; 2 gave
// 0.44..0.69, 5 gave 0.89..1.00).
constexpr double kInRunAloneFactor = 3.0;

// A min/max fit: per-axis scales only (a diagonal soft iron that is not the identity; identity
// parameters come from a calibration applied upstream).
bool minmax_soft_iron(const CalibrationModel& c) {
  bool scaled = false;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) {
      if (r != k && c.mag_soft_iron[r][k] != 0.0) return false;
      if (r == k && c.mag_soft_iron[r][k] != 1.0) scaled = true;
    }
  return scaled;
}

}  // namespace

struct HostFusion::Impl {
  HostFusionSettings settings;
  core::ahrs::Ahrs<double> ahrs{};
  InRunCalibration in_run{};
  bool in_run_active{false};  // in-run calibration runs (mode not off, the ahrs estimator)
  bool in_run_holding{false};
  core::thesis::ThesisEstimator<double> thesis{};  // identity min/max: our calibration goes first
  core::Estimator<double>* estimator{&ahrs};
  HostFusionCounters counters;
  Vec3d last_mag_cal{0, 0, 0};
  core::SensorReading<double> pending_mag{};
  Vec3d pending_stored_cal{0, 0, 0};  // the pending field with the stored calibration alone
  std::uint64_t last_imu_us{0};
  std::uint64_t last_mag_us{0};
  bool have_imu{false}, have_mag{false};
  DeclinationResult declination{};

  void refresh_declination() {
    declination = resolve_declination(settings.location);
  }
  void restart_in_run() {
    in_run_active = settings.in_run_calibration != InRunCalibrationMode::kOff && estimator == &ahrs;
    in_run.reset(!is_identity(settings.calibration),
                 in_run_active ? settings.in_run_calibration : InRunCalibrationMode::kOff);
    in_run_holding = false;
    ahrs.hold_heading(false);
  }
  // Horizontal field strength the heading is measured with (µT; 0 = unknown yet).
  double horizontal_ut() const {
    const auto& st = ahrs.state();
    if (st.mag_ref_norm_ut > 0) return st.mag_ref_norm_ut * std::cos(st.mag_ref_dip_rad);
    return 0.0;
  }
  double heading_sigma_deg(const core::EstimatorOutput<double>& out) const;
};

double HostFusion::Impl::heading_sigma_deg(const core::EstimatorOutput<double>& out) const {
  const double est_deg = out.heading_accuracy_rad * kRadToDeg;
  if (estimator != &ahrs) return est_deg;
  // The estimator's own figure: the random part it integrates (gyro bias uncertainty, time since
  // the last field update it used, field noise) plus its fixed systematic floor, which the
  // calibration's quality replaces here.
  const double floor_deg = settings.ahrs.mag_heading_floor_deg;
  const double random2 = std::max(0.0, est_deg * est_deg - (have_mag ? floor_deg * floor_deg : 0.0));
  const double h = horizontal_ut();
  double cal_deg = floor_deg;
  if (!have_mag) {
    cal_deg = 0.0;
  } else if (in_run.state() == InRunCalibrationState::kConverged && h > 0) {
    const double k = is_identity(settings.calibration) ? kResidualToHeading * kInRunAloneFactor : kResidualToHeading;
    cal_deg = std::max(floor_deg, k * in_run.heading_sigma_rad(h) * kRadToDeg);
  } else if (is_identity(settings.calibration)) {
    cal_deg = kUncalibratedHeadingSigmaDeg;
  } else if (h > 0) {
    double r = settings.calibration.fit_residual_ut > 0 ? settings.calibration.fit_residual_ut : kStoredResidualUnknownUt;
    if (minmax_soft_iron(settings.calibration)) r *= kMinMaxResidualFactor;
    cal_deg = std::max(floor_deg, std::atan2(kResidualToHeading * r, h) * kRadToDeg);
  }
  double sigma = std::sqrt(random2 + cal_deg * cal_deg);
  return std::min(sigma, 180.0);
}

HostFusion::HostFusion(const HostFusionSettings& settings) : impl_(std::make_unique<Impl>()) {
  impl_->settings.location = settings.location;
  impl_->settings.estimator = settings.estimator;
  impl_->settings.in_run_calibration = settings.in_run_calibration;
  if (settings.estimator == HostEstimator::kThesis) impl_->estimator = &impl_->thesis;
  impl_->settings.ahrs = settings.ahrs;
  impl_->ahrs = core::ahrs::Ahrs<double>(settings.ahrs);
  impl_->settings.in_run = settings.in_run;
  impl_->in_run = InRunCalibration(settings.in_run);
  if (!set_calibration(settings.calibration).empty()) impl_->settings.calibration = CalibrationModel{};
  impl_->refresh_declination();
  impl_->restart_in_run();
}

HostFusion::~HostFusion() = default;
HostFusion::HostFusion(HostFusion&& other) noexcept = default;
HostFusion& HostFusion::operator=(HostFusion&& other) noexcept = default;

void HostFusion::feed_mag(std::uint64_t time_us, const Vec3d& mag_ut, bool valid) {
  Impl& m = *impl_;
  if (!finite3(mag_ut) || (m.have_mag && time_us < m.last_mag_us)) {
    ++m.counters.rejected_samples;
    return;
  }
  ++m.counters.mag_samples;
  m.have_mag = true;
  m.last_mag_us = time_us;
  m.last_mag_cal = apply_mag(m.settings.calibration, mag_ut);
  m.pending_mag.time_us = time_us;
  m.pending_mag.value = cv(m.last_mag_cal);
  m.pending_stored_cal = m.last_mag_cal;
  if (m.in_run_active) {  // the estimate in use (zero when there is none)
    const Vec3d& h = m.in_run.hard_iron_ut();
    m.last_mag_cal = {m.last_mag_cal[0] - h[0], m.last_mag_cal[1] - h[1], m.last_mag_cal[2] - h[2]};
    m.pending_mag.value = cv(m.last_mag_cal);
  }
  m.pending_mag.valid = valid;
}

void HostFusion::feed_imu(std::uint64_t time_us, const Vec3d& acc_m_s2, const Vec3d& gyro_rad_s, bool valid,
                          double temperature_c) {
  Impl& m = *impl_;
  if (!finite3(acc_m_s2) || !finite3(gyro_rad_s) || (m.have_imu && time_us < m.last_imu_us)) {
    ++m.counters.rejected_samples;
    return;
  }
  ++m.counters.imu_samples;
  m.have_imu = true;
  m.last_imu_us = time_us;
  core::EstimatorInput<double> in{};
  in.gyro_rad_s = {time_us, cv(apply_gyro(m.settings.calibration, gyro_rad_s, temperature_c)), valid};
  in.acc_m_s2 = {time_us, cv(apply_acc(m.settings.calibration, acc_m_s2, temperature_c)), valid};
  in.mag_ut = m.pending_mag;
  const bool mag_now = m.pending_mag.valid;
  m.pending_mag.valid = false;  // each field sample is used once
  m.estimator->update(in);
  if (mag_now && m.in_run_active && (m.ahrs.output().flags & core::kFlagInitialising) == 0) {
    // The field sample meets the gyro's attitude of its instant (the learned latency back).
    core::Quat<double> q = m.ahrs.quat6d();
    const auto& st = m.ahrs.state();
    const core::Vec3<double> w = {in.gyro_rad_s.value.x - st.gyro_bias_rad_s.x, in.gyro_rad_s.value.y - st.gyro_bias_rad_s.y,
                                  in.gyro_rad_s.value.z - st.gyro_bias_rad_s.z};
    const double lag_s = st.mag_latency_s + (double(time_us) - double(m.pending_mag.time_us)) * 1e-6;
    using core::math::operator*;
    q = core::math::normalized(q * core::math::from_rotation_vector(core::Vec3<double>{-lag_s * w.x, -lag_s * w.y, -lag_s * w.z}));
    const double qa[4] = {q.w, q.x, q.y, q.z};
    const InRunCalibrationOutput r = m.in_run.update(m.pending_mag.time_us, m.pending_stored_cal, qa);
    if (r.new_estimate) {
      // A changed correction: the estimator learns the field's norm and dip again; a large
      // change also restarts its heading (it came from the wrongly corrected field).
      const double h = m.horizontal_ut() > 0 ? m.horizontal_ut() : m.in_run.field_ut() * 0.5;
      m.ahrs.forget_field_reference(r.change_ut > 0.1 * h);
    }
    if (r.hold_heading != m.in_run_holding) {
      m.in_run_holding = r.hold_heading;
      m.ahrs.hold_heading(r.hold_heading);
    }
  }
}

HostAttitude HostFusion::attitude() const {
  const Impl& m = *impl_;
  const core::EstimatorOutput<double> out = m.estimator->output();
  HostAttitude a{};
  a.time_us = out.time_us;
  double* qm = a.q_body_to_magnetic_enu;
  qm[0] = out.q_body_to_enu.w;
  qm[1] = out.q_body_to_enu.x;
  qm[2] = out.q_body_to_enu.y;
  qm[3] = out.q_body_to_enu.z;
  a.estimator_flags = out.flags;
  a.valid = (out.flags & core::kFlagInitialising) == 0;
  const EulerDeg e = euler_from_quaternion(qm);
  a.roll_deg = e.roll_deg;
  a.pitch_deg = e.pitch_deg;
  a.heading_magnetic_deg = e.heading_deg;
  if (!e.heading_defined) a.host_flags |= kHostHeadingUndefined;
  if (is_identity(m.settings.calibration)) a.host_flags |= kHostUncalibrated;
  if (m.declination.available) {
    a.declination_deg = m.declination.declination_deg;
    a.declination_uncertainty_deg = m.declination.uncertainty_deg;
    if (m.declination.warning) a.host_flags |= kHostDeclinationWarning;
  } else {
    a.host_flags |= kHostNoTrueHeading;
  }
  a.heading_true_deg = core::math::wrap_360(a.heading_magnetic_deg + a.declination_deg);
  // True ENU: turn the magnetic frame about up by -declination (heading grows clockwise).
  const double half = -a.declination_deg / kRadToDeg / 2;
  const double cz = std::cos(half), sz = std::sin(half);
  a.q_body_to_enu[0] = cz * qm[0] - sz * qm[3];
  a.q_body_to_enu[1] = cz * qm[1] - sz * qm[2];
  a.q_body_to_enu[2] = cz * qm[2] + sz * qm[1];
  a.q_body_to_enu[3] = cz * qm[3] + sz * qm[0];
  if (m.in_run_holding) a.host_flags |= kHostHeadingHeld;
  const double est_acc_deg = m.heading_sigma_deg(out);
  a.heading_accuracy_deg = std::sqrt(est_acc_deg * est_acc_deg +
                                     a.declination_uncertainty_deg * a.declination_uncertainty_deg);
  return a;
}

std::vector<std::string> HostFusion::set_calibration(const CalibrationModel& model) {
  std::vector<std::string> why = sanity_problems(model);
  if (!why.empty()) {
    ++impl_->counters.calibrations_refused;
    return why;
  }
  impl_->settings.calibration = model;
  impl_->restart_in_run();  // the estimate was on top of the old calibration
  return why;
}

const CalibrationModel& HostFusion::calibration() const { return impl_->settings.calibration; }

void HostFusion::set_location(const LocationSettings& location) {
  impl_->settings.location = location;
  impl_->refresh_declination();
}

const LocationSettings& HostFusion::location() const { return impl_->settings.location; }

void HostFusion::reset() {
  impl_->estimator->reset();
  impl_->pending_mag = {};
  impl_->have_imu = impl_->have_mag = false;
  impl_->restart_in_run();
}

const HostFusionCounters& HostFusion::counters() const { return impl_->counters; }

InRunCalibrationStatus HostFusion::in_run_calibration() const {
  InRunCalibrationStatus s{};
  s.state = impl_->in_run.state();
  s.generation = impl_->in_run.generation();
  s.estimate = impl_->settings.calibration;
  if (s.state == InRunCalibrationState::kConverged)
    s.estimate = InRunCalibration::compose(impl_->settings.calibration, impl_->in_run.hard_iron_ut());
  return s;
}

Vec3d HostFusion::last_mag_calibrated_ut() const { return impl_->last_mag_cal; }

}  // namespace compass::fusion
