#include "core/device/params.hpp"

#include <cmath>
#include <cstring>

#include "protocol/calibration_limits.hpp"

namespace compass::core::device {

namespace lim = protocol::calibration_limits;

Params default_params(Preset preset) {
  Params p;
  p.rates.imu_rate_chz = 22420;        // every IMU sample
  p.rates.mag_rate_chz = 10000;        // every magnetometer sample
  p.rates.attitude_rate_chz = 10000;
  p.rates.environment_rate_chz = 1000;
  p.rates.status_rate_chz = 100;
  p.rates.info_period_ms = 5000;
  if (preset == Preset::kThesis) {
    // Thesis: 50 kHz I2C; CTRL2 0x84 / CTRL3 0xC4 without the self-test bits (±2 g, ±256 dps by the
    // datasheet mapping, 448.4 Hz), CTRL5 0x11; QMC5883L CR1 0xC1 (OSR 64, ±2 G, 10 Hz); HP5806 1/s
    // single oversampling for P and T; gyro integration estimator.
    p.i2c_hz = 50000;
    p.imu = drivers::ImuSettings{0, 4, 4, 0x11};
    p.mag = drivers::MagSettings{3, 0, 0};
    p.baro = drivers::BaroSettings{0, 0, 0, 0};
    p.estimator = EstimatorId::kThesis;
    p.rates.imu_rate_chz = 44840;
    p.rates.mag_rate_chz = 1000;
    p.rates.environment_rate_chz = 100;
  }
  return p;
}

namespace {
class Writer {
 public:
  explicit Writer(std::uint8_t* p) : p_(p) {}
  void u8(std::uint8_t v) { *p_++ = v; }
  void u16(std::uint16_t v) { u8(static_cast<std::uint8_t>(v)); u8(static_cast<std::uint8_t>(v >> 8)); }
  void u32(std::uint32_t v) { u16(static_cast<std::uint16_t>(v)); u16(static_cast<std::uint16_t>(v >> 16)); }
  void f32(float v) {
    std::uint32_t u;
    std::memcpy(&u, &v, 4);
    u32(u);
  }
  void floats(const float* v, int n) { for (int i = 0; i < n; ++i) f32(v[i]); }

 private:
  std::uint8_t* p_;
};

class Reader {
 public:
  explicit Reader(const std::uint8_t* p) : p_(p) {}
  std::uint8_t u8() { return *p_++; }
  std::uint16_t u16() { const std::uint16_t lo = u8(); return static_cast<std::uint16_t>(lo | u8() << 8); }
  std::uint32_t u32() { const std::uint32_t lo = u16(); return lo | static_cast<std::uint32_t>(u16()) << 16; }
  float f32() {
    const std::uint32_t u = u32();
    float v;
    std::memcpy(&v, &u, 4);
    return v;
  }
  void floats(float* v, int n) { for (int i = 0; i < n; ++i) v[i] = f32(); }

 private:
  const std::uint8_t* p_;
};
}  // namespace

void serialize_params(const Params& p, std::uint8_t* out) {
  Writer w(out);
  w.u8(kParamsLayoutVersion);
  w.u16(p.rates.imu_rate_chz);
  w.u16(p.rates.mag_rate_chz);
  w.u16(p.rates.attitude_rate_chz);
  w.u16(p.rates.environment_rate_chz);
  w.u16(p.rates.status_rate_chz);
  w.u16(p.rates.info_period_ms);
  w.u8(static_cast<std::uint8_t>(p.estimator));
  w.u32(p.i2c_hz);
  w.u8(p.imu.acc_range_code);
  w.u8(p.imu.gyro_range_code);
  w.u8(p.imu.odr_code);
  w.u8(p.imu.ctrl5_lpf);
  w.u8(p.mag.osr_code);
  w.u8(p.mag.range_code);
  w.u8(p.mag.odr_code);
  w.u8(p.baro.pressure_rate_code);
  w.u8(p.baro.pressure_prc_code);
  w.u8(p.baro.temp_rate_code);
  w.u8(p.baro.temp_prc_code);
  const protocol::CalibrationModel& c = p.calibration;
  w.u32(c.calibration_id);
  w.floats(c.hard_iron_ut, 3);
  w.floats(c.soft_iron, 9);
  w.floats(c.mag_to_imu_wxyz, 4);
  w.floats(c.gyro_bias_rad_s, 3);
  w.floats(c.acc_bias_m_s2, 3);
  w.floats(c.acc_scale, 3);
  w.f32(c.fit_residual_ut);
  w.f32(c.coverage);
  w.u32(p.boot_count);
  // Layout 2: after layout 1's last field, so a layout 1 record is this one's prefix.
  w.floats(c.acc_misalignment, 9);
  w.floats(c.gyro_matrix, 9);
  w.floats(c.acc_bias_tempco_m_s2_per_c, 3);
  w.floats(c.gyro_bias_tempco_rad_s_per_c, 3);
  w.f32(c.reference_temperature_c);
}

bool deserialize_params(const std::uint8_t* data, std::size_t size, Params& out) {
  if (size < 1) return false;
  const bool v2 = data[0] == kParamsLayoutVersion && size == kParamsRecordSize;
  const bool v1 = data[0] == 1 && size == kParamsRecordSizeV1;
  if (!v1 && !v2) return false;
  Reader r(data + 1);
  Params p;
  p.rates.imu_rate_chz = r.u16();
  p.rates.mag_rate_chz = r.u16();
  p.rates.attitude_rate_chz = r.u16();
  p.rates.environment_rate_chz = r.u16();
  p.rates.status_rate_chz = r.u16();
  p.rates.info_period_ms = r.u16();
  p.estimator = static_cast<EstimatorId>(r.u8());
  p.i2c_hz = r.u32();
  p.imu.acc_range_code = r.u8();
  p.imu.gyro_range_code = r.u8();
  p.imu.odr_code = r.u8();
  p.imu.ctrl5_lpf = r.u8();
  p.mag.osr_code = r.u8();
  p.mag.range_code = r.u8();
  p.mag.odr_code = r.u8();
  p.baro.pressure_rate_code = r.u8();
  p.baro.pressure_prc_code = r.u8();
  p.baro.temp_rate_code = r.u8();
  p.baro.temp_prc_code = r.u8();
  protocol::CalibrationModel& c = p.calibration;
  c.calibration_id = r.u32();
  r.floats(c.hard_iron_ut, 3);
  r.floats(c.soft_iron, 9);
  r.floats(c.mag_to_imu_wxyz, 4);
  r.floats(c.gyro_bias_rad_s, 3);
  r.floats(c.acc_bias_m_s2, 3);
  r.floats(c.acc_scale, 3);
  c.fit_residual_ut = r.f32();
  c.coverage = r.f32();
  p.boot_count = r.u32();
  if (v2) {  // a layout 1 record keeps the defaults (identity, no tempco): the model it was made with
    r.floats(c.acc_misalignment, 9);
    r.floats(c.gyro_matrix, 9);
    r.floats(c.acc_bias_tempco_m_s2_per_c, 3);
    r.floats(c.gyro_bias_tempco_rad_s_per_c, 3);
    c.reference_temperature_c = r.f32();
  }
  if (!params_valid(p)) return false;
  out = p;
  return true;
}

bool calibration_valid(const protocol::CalibrationModel& c) {
  const auto finite = [](const float* v, int n, float limit) {
    for (int i = 0; i < n; ++i) {
      if (!std::isfinite(v[i]) || std::fabs(v[i]) > limit) return false;
    }
    return true;
  };
  if (!finite(c.hard_iron_ut, 3, 2000.f) || !finite(c.soft_iron, 9, 10.f) || !finite(c.mag_to_imu_wxyz, 4, 1.01f) ||
      !finite(c.gyro_bias_rad_s, 3, 1.f) || !finite(c.acc_bias_m_s2, 3, 20.f) || !finite(c.acc_scale, 3, 2.f)) {
    return false;
  }
  const float* q = c.mag_to_imu_wxyz;
  const float n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
  if (n2 < 0.98f || n2 > 1.02f) return false;
  for (float s : c.acc_scale) {
    if (s < 0.5f || s > 1.5f) return false;
  }
  // 1.1 fields: a few percent and degrees are real boards; more is a failed fit or a mirrored axis.
  const auto near_identity = [](const float* m, float tolerance) {
    for (int i = 0; i < 9; ++i) {
      const float d = m[i] - (i % 4 == 0 ? 1.f : 0.f);
      if (!std::isfinite(m[i]) || std::fabs(d) > tolerance) return false;
    }
    return true;
  };
  if (!near_identity(c.acc_misalignment, lim::kAccMisalignmentMax) || !near_identity(c.gyro_matrix, lim::kGyroMatrixMax)) return false;
  if (!finite(c.acc_bias_tempco_m_s2_per_c, 3, lim::kAccBiasTempcoMax) ||
      !finite(c.gyro_bias_tempco_rad_s_per_c, 3, lim::kGyroBiasTempcoMax))
    return false;
  if (!(c.reference_temperature_c >= lim::kReferenceTemperatureMin && c.reference_temperature_c <= lim::kReferenceTemperatureMax))
    return false;
  // fit_residual may be NaN ("not fitted"); coverage is a share.
  return !(c.coverage < 0.f || c.coverage > 1.f);
}

bool params_valid(const Params& p) {
  const auto e = static_cast<std::uint8_t>(p.estimator);
  if (e > static_cast<std::uint8_t>(EstimatorId::kAhrs)) return false;
  if (p.i2c_hz < 10000 || p.i2c_hz > 400000) return false;
  if (p.imu.acc_range_code > 3 || p.imu.gyro_range_code > 7 || p.imu.odr_code < 3 || p.imu.odr_code > 8) return false;
  if ((p.imu.ctrl5_lpf & 0x88) != 0) return false;
  if (p.mag.osr_code > 3 || p.mag.range_code > 1 || p.mag.odr_code > 3) return false;
  if (p.baro.pressure_rate_code > 7 || p.baro.pressure_prc_code > 7 || p.baro.temp_rate_code > 7 ||
      p.baro.temp_prc_code > 7 || !drivers::hp5806::fits_budget(p.baro)) {
    return false;
  }
  if (p.rates.info_period_ms != 0 && p.rates.info_period_ms < 500) return false;
  return calibration_valid(p.calibration);
}

}  // namespace compass::core::device
