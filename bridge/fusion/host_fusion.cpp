#include "bridge/fusion/host_fusion.hpp"

#include <chrono>
#include <cmath>
#include <ctime>

#include "bridge/fusion/declination.hpp"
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

}  // namespace

struct HostFusion::Impl {
  HostFusionSettings settings;
  core::ahrs::Ahrs<double> ahrs{};
  core::thesis::ThesisEstimator<double> thesis{};  // identity min/max: our calibration goes first
  core::Estimator<double>* estimator{&ahrs};
  HostFusionCounters counters;
  Vec3d last_mag_cal{0, 0, 0};
  core::SensorReading<double> pending_mag{};
  std::uint64_t last_imu_us{0};
  std::uint64_t last_mag_us{0};
  bool have_imu{false}, have_mag{false};
  DeclinationResult declination{};

  void refresh_declination() {
    declination = resolve_declination(settings.location);
  }
};

HostFusion::HostFusion(const HostFusionSettings& settings) : impl_(std::make_unique<Impl>()) {
  impl_->settings.location = settings.location;
  impl_->settings.estimator = settings.estimator;
  impl_->settings.in_run_calibration = settings.in_run_calibration;
  if (settings.estimator == HostEstimator::kThesis) impl_->estimator = &impl_->thesis;
  if (!set_calibration(settings.calibration).empty()) impl_->settings.calibration = CalibrationModel{};
  impl_->refresh_declination();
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
  m.pending_mag.valid = false;  // each field sample is used once
  m.estimator->update(in);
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
  const double est_acc_deg = out.heading_accuracy_rad * kRadToDeg;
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
}

const HostFusionCounters& HostFusion::counters() const { return impl_->counters; }

// Not estimated yet: the state says so rather than claiming to learn.
InRunCalibrationStatus HostFusion::in_run_calibration() const { return InRunCalibrationStatus{}; }

Vec3d HostFusion::last_mag_calibrated_ut() const { return impl_->last_mag_cal; }

}  // namespace compass::fusion
