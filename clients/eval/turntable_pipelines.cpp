#include "turntable_pipelines.hpp"

#include <cmath>

#include "bridge/fusion/calibration_wire.hpp"
#include "bridge/fusion/host_fusion.hpp"
#include "core/ahrs/ahrs.hpp"
#include "core/device/calibration_apply.hpp"
#include "core/wmm/wmm.hpp"
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstringop-overflow"  // GCC 12 false positive, see host_fusion.cpp
#include "core/thesis/thesis_estimator.hpp"
#pragma GCC diagnostic pop

namespace compass::eval {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

// q_true = Rz(-declination) ⊗ q_magnetic
template <typename T>
void to_true_north(const core::Quat<T>& qm, double declination_deg, double q[4]) {
  const double half = -declination_deg * kDegToRad / 2;
  const double c = std::cos(half), s = std::sin(half);
  q[0] = c * double(qm.w) - s * double(qm.z);
  q[1] = c * double(qm.x) - s * double(qm.y);
  q[2] = c * double(qm.y) + s * double(qm.x);
  q[3] = c * double(qm.z) + s * double(qm.w);
}

template <typename T>
core::Vec3<T> v3(const fusion::Vec3d& v) {
  return {T(v[0]), T(v[1]), T(v[2])};
}

class ThesisPipeline final : public TurntablePipeline {
 public:
  ThesisPipeline(const PipelineCalibration& c, ThesisFlavour f) : decl_(c.declination_deg) {
    settings_.mode = f == ThesisFlavour::kStatic ? core::thesis::ThesisMode::kStatic
                                                 : core::thesis::ThesisMode::kGyroIntegration;
    settings_.mag_calibration.offset_ut = v3<double>(c.minmax_offset_ut);
    settings_.mag_calibration.scale = v3<double>(c.minmax_scale);
    est_ = core::thesis::ThesisEstimator<double>(settings_);
  }
  const char* name() const override { return "thesis"; }
  void imu(const SimImu& s) override {
    core::EstimatorInput<double> in{};
    in.gyro_rad_s = {s.t_dev_us, v3<double>(s.gyro_rad_s), true};
    in.acc_m_s2 = {s.t_dev_us, v3<double>(s.acc_m_s2), true};
    in.mag_ut = pending_;
    pending_.valid = false;
    est_.update(in);
  }
  void mag(const SimMag& s) override { pending_ = {s.t_dev_us, v3<double>(s.mag_ut), !s.overflow}; }
  bool attitude(double q[4]) const override {
    const auto o = est_.output();
    if (o.flags & core::kFlagInitialising) return false;
    to_true_north(o.q_body_to_enu, decl_, q);
    return true;
  }
  void reset() override { est_.reset(); }

 private:
  core::thesis::ThesisSettings<double> settings_{};
  core::thesis::ThesisEstimator<double> est_{};
  core::SensorReading<double> pending_{};
  double decl_;
};

// The device: float everywhere, the calibration as the protocol carries it, applied by the
// firmware's own code (core/device/calibration_apply.hpp) at the IMU temperature RAW_IMU carries.
class DevicePipeline final : public TurntablePipeline {
 public:
  explicit DevicePipeline(const PipelineCalibration& c) : cal_(fusion::to_protocol(c.ellipsoid)) {
    core::wmm::MagneticElements<float> e{};
    if (core::wmm::compute<float>(float(c.latitude_deg), float(c.longitude_deg), float(c.height_m / 1000.0),
                                  float(c.decimal_year), e) == core::wmm::WmmStatus::kOk) {
      decl_ = e.declination_deg;
    }
  }
  const char* name() const override { return "device"; }
  void imu(const SimImu& s) override {
    core::EstimatorInput<float> in{};
    const float g_raw[3] = {float(s.gyro_rad_s[0]), float(s.gyro_rad_s[1]), float(s.gyro_rad_s[2])};
    const float a_raw[3] = {float(s.acc_m_s2[0]), float(s.acc_m_s2[1]), float(s.acc_m_s2[2])};
    float g[3], a[3];
    core::device::apply_gyro_calibration(cal_, g_raw, float(s.temperature_c), g);
    core::device::apply_acc_calibration(cal_, a_raw, float(s.temperature_c), a);
    in.gyro_rad_s = {s.t_dev_us, {g[0], g[1], g[2]}, true};
    in.acc_m_s2 = {s.t_dev_us, {a[0], a[1], a[2]}, true};
    in.mag_ut = pending_;
    pending_.valid = false;
    est_.update(in);
  }
  void mag(const SimMag& s) override {
    const float raw[3] = {float(s.mag_ut[0]), float(s.mag_ut[1]), float(s.mag_ut[2])};
    float out[3];
    core::device::apply_mag_calibration(cal_, raw, out);
    pending_ = {s.t_dev_us, {out[0], out[1], out[2]}, !s.overflow};
  }
  bool attitude(double q[4]) const override {
    const auto o = est_.output();
    if (o.flags & core::kFlagInitialising) return false;
    to_true_north(o.q_body_to_enu, double(decl_), q);
    return true;
  }
  void reset() override { est_.reset(); }

 private:
  protocol::CalibrationModel cal_;
  float decl_{0};
  core::ahrs::Ahrs<float> est_{};
  core::SensorReading<float> pending_{};
};

class HostPipeline final : public TurntablePipeline {
 public:
  explicit HostPipeline(const PipelineCalibration& c) {
    fusion::HostFusionSettings s;
    s.calibration = c.ellipsoid;
    s.location.source = fusion::DeclinationSource::kWmm;
    s.location.latitude_deg = c.latitude_deg;
    s.location.longitude_deg = c.longitude_deg;
    s.location.height_m = c.height_m;
    s.location.decimal_year = c.decimal_year;
    fusion_ = fusion::HostFusion(s);
  }
  const char* name() const override { return "host"; }
  void imu(const SimImu& s) override {
    fusion_.feed_imu(s.t_dev_us, s.acc_m_s2, s.gyro_rad_s, !s.saturated, s.temperature_c);
  }
  void mag(const SimMag& s) override { fusion_.feed_mag(s.t_dev_us, s.mag_ut, !s.overflow); }
  bool attitude(double q[4]) const override {
    const fusion::HostAttitude a = fusion_.attitude();
    for (int i = 0; i < 4; ++i) q[i] = a.q_body_to_enu[i];
    return a.valid;
  }
  void reset() override { fusion_.reset(); }

 private:
  fusion::HostFusion fusion_{};
};

}  // namespace

std::unique_ptr<TurntablePipeline> make_thesis_pipeline(const PipelineCalibration& c, ThesisFlavour f) {
  return std::make_unique<ThesisPipeline>(c, f);
}
std::unique_ptr<TurntablePipeline> make_device_pipeline(const PipelineCalibration& c) {
  return std::make_unique<DevicePipeline>(c);
}
std::unique_ptr<TurntablePipeline> make_host_pipeline(const PipelineCalibration& c) {
  return std::make_unique<HostPipeline>(c);
}

}  // namespace compass::eval
