#include "core/device/device.hpp"

#include "core/device/calibration_apply.hpp"

#include "protocol/profiles.hpp"

namespace compass::core::device {

namespace {
constexpr float kGravity = 9.80665f;
constexpr float kDegToRad = 3.14159265358979f / 180.f;
constexpr std::uint32_t kAbsentRetryUs = 2000000;  // look for a missing chip every 2 s

std::uint32_t period_us_of(float hz) { return hz > 0.f ? static_cast<std::uint32_t>(1e6f / hz) : 0; }
}  // namespace

Device::Device(bus::I2cBus& i2c, bus::Clock& clock, bus::ByteTransport& link, ParamStorage& storage,
               const DeviceIdentity& identity, Preset defaults)
    : i2c_(i2c), clock_(clock), link_(link), storage_(storage), identity_(identity), preset_(defaults),
      bus_(i2c), imu_(bus_, clock), mag_(bus_, clock), baro_(bus_, clock) {}

void Device::load_params() {
  params_ = default_params(preset_);
  params_.rates = protocol::line_profile(identity_.uart_baud);  // the richest profile the line carries
  std::uint8_t record[kParamsRecordSize + 16];
  std::size_t size = 0;
  const LoadResult r = storage_.load(record, sizeof record, size);
  counters_.params_from_storage = false;
  counters_.params_storage_corrupt = false;
  if (r == LoadResult::kOk && deserialize_params(record, size, params_)) {
    counters_.params_from_storage = true;
  } else if (r != LoadResult::kEmpty) {
    counters_.params_storage_corrupt = true;  // defaults in force; STATUS and a TEXT say so
  }
  // Stored rates made for a faster line than this one fall back to this line's profile.
  if (!protocol::fits_line(params_.rates, identity_.uart_baud)) params_.rates = protocol::line_profile(identity_.uart_baud);
  calibration_state_ = params_.calibration.calibration_id != 0 ? protocol::CalibrationState::kLoaded
                                                                : protocol::CalibrationState::kNone;
}

void Device::init() {
  reboot_requested_ = false;
  load_params();
  ++params_.boot_count;
  const bool from_storage = counters_.params_from_storage;
  save_params();  // the boot counter lives with the parameters
  counters_.params_from_storage = from_storage;
  i2c_.set_clock_hz(params_.i2c_hz);
  const std::uint64_t now = clock_.now_us();
  init_sensors(now);
  select_estimator();
  configure_streams();
  load_window_start_us_ = clock_.now_us();
  send_device_info(0);  // first frame: seq 0 with SEQ_RESTART, preceded by the 0x00 delimiter
  send_calibration();
  if (counters_.params_storage_corrupt) {
    protocol::Text t{};
    t.severity = protocol::TextSeverity::kWarning;
    static const char msg[] = "parameter storage corrupt: defaults in force";
    for (std::size_t i = 0; i + 1 < sizeof msg; ++i) t.text[i] = msg[i];
    t.length = sizeof msg - 1;
    send(t, clock_.now_us());
  }
  send_status(clock_.now_us());
}

void Device::init_imu(bool self_test) {
  const drivers::DriverResult r = imu_.init(params_.imu, self_test);
  const std::uint64_t now = clock_.now_us();
  if (r == drivers::DriverResult::kOk) {
    const std::uint32_t period = period_us_of(imu_.odr_hz());
    imu_slot_.started(now, period, period / 16);
    have_imu_counter_ = false;
    if (imu_.self_test().run) {
      using protocol::SelfTest;
      const auto bits = [](bool pass) { return static_cast<std::uint8_t>(pass ? SelfTest::kPass : SelfTest::kFail); };
      counters_.self_test = static_cast<std::uint8_t>(
          (counters_.self_test & 0xF0) | bits(imu_.self_test().acc_passed) << protocol::kSelfTestAccShift |
          bits(imu_.self_test().gyro_passed) << protocol::kSelfTestGyroShift);
    }
  } else {
    imu_slot_.failed(now);
    if (r == drivers::DriverResult::kAbsent || r == drivers::DriverResult::kWrongChip) imu_slot_.retry_at_us = now + kAbsentRetryUs;
  }
}

void Device::init_mag() {
  const drivers::DriverResult r = mag_.init(params_.mag);
  const std::uint64_t now = clock_.now_us();
  if (r == drivers::DriverResult::kOk) {
    const std::uint32_t period = period_us_of(mag_.odr_hz());
    mag_slot_.started(now, period, period / 16);
    mag_first_sample_ = true;
  } else {
    mag_slot_.failed(now);
    if (r == drivers::DriverResult::kAbsent || r == drivers::DriverResult::kWrongChip) mag_slot_.retry_at_us = now + kAbsentRetryUs;
  }
}

void Device::init_baro() {
  const drivers::DriverResult r = baro_.init(params_.baro);
  const std::uint64_t now = clock_.now_us();
  if (r == drivers::DriverResult::kOk) {
    // P and T results interleave; poll at four times the pressure rate.
    const std::uint32_t period = period_us_of(baro_.pressure_rate_hz());
    baro_slot_.started(now, period, period / 4);
  } else {
    baro_slot_.failed(now);
    if (r == drivers::DriverResult::kAbsent || r == drivers::DriverResult::kWrongChip) baro_slot_.retry_at_us = now + kAbsentRetryUs;
  }
}

void Device::init_sensors(std::uint64_t now_us) {
  (void)now_us;
  // The barometer's 40 ms start-up first, the magnetometer last, so no sensor has data waiting
  // unread while another one initialises.
  init_baro();
  init_imu(true);  // self-test once at start-up
  init_mag();
  update_health(clock_.now_us());
}

void Device::configure_streams() {
  const protocol::Rates& r = params_.rates;
  const std::uint32_t imu_period = period_us_of(drivers::qmi8658c::odr_hz(params_.imu.odr_code));
  const std::uint32_t mag_period = period_us_of(drivers::qmc5883l::odr_hz(params_.mag.odr_code));
  const std::uint32_t baro_period = period_us_of(drivers::hp5806::rate_hz(params_.baro.pressure_rate_code));
  imu_gate_.configure(r.imu_rate_chz, imu_period);
  mag_gate_.configure(r.mag_rate_chz, mag_period);
  attitude_gate_.configure(r.attitude_rate_chz, imu_period);
  env_gate_.configure(r.environment_rate_chz, baro_period);
  status_gate_.configure(r.status_rate_chz, 0);
  info_gate_.configure_period_us(static_cast<std::uint32_t>(r.info_period_ms) * 1000u);
  // The gates start "due now"; the periodic messages were just sent by init(), so start them later.
  const std::uint64_t now = clock_.now_us();
  status_gate_.due(now);
  info_gate_.due(now);
}

void Device::select_estimator() {
  ahrs::AhrsSettings s{};
  s.gyro_range_deg_s = drivers::qmi8658c::gyro_full_scale_dps(params_.imu.gyro_range_code) * 0.98f;
  s.gyro_latency_s = drivers::qmi8658c::gyro_delay_s(params_.imu.ctrl5_lpf, params_.imu.odr_code);
  ahrs_ = ahrs::Ahrs<float>(s);
  thesis_.reset();
  last_output_ = EstimatorOutput<float>{};
  pending_mag_ = SensorReading<float>{};
}

Estimator<float>* Device::estimator() {
  switch (params_.estimator) {
    case EstimatorId::kThesis: return &thesis_;
    case EstimatorId::kAhrs: return &ahrs_;
    default: return nullptr;
  }
}
const Estimator<float>* Device::estimator() const { return const_cast<Device*>(this)->estimator(); }

EstimatorOutput<float> Device::attitude() const { return last_output_; }

void Device::bus_error(SensorSlot& slot, std::uint32_t& counter, std::uint64_t now_us) {
  saturating_increment(counter);
  if (++slot.consecutive_errors >= SensorSlot::kErrorsBeforeReinit) {
    // Repeated failures: free a possibly stuck bus, then re-initialise the chip after a back-off.
    if (i2c_.recover()) saturating_increment(counters_.i2c_recoveries);
    slot.failed(now_us);
  } else {
    slot.not_ready(now_us);
  }
}

void Device::service_imu(std::uint64_t now_us) {
  if (!imu_slot_.ok) {
    if (now_us >= imu_slot_.retry_at_us) {
      saturating_increment(counters_.sensor_reinits);
      init_imu(false);
    }
    return;
  }
  if (now_us < imu_slot_.next_poll_us) return;
  drivers::ImuSample s;
  const drivers::DriverResult r = imu_.read_if_ready(s);
  if (r == drivers::DriverResult::kNoNewData) {
    imu_slot_.not_ready(now_us);
    return;
  }
  if (r != drivers::DriverResult::kOk) {
    bus_error(imu_slot_, counters_.i2c_errors_imu, now_us);
    return;
  }
  imu_slot_.sample(now_us);
  saturating_increment(counters_.imu_samples);
  if (have_imu_counter_) {
    const std::uint32_t delta = (s.sample_counter - last_imu_counter_) & 0xFFFFFFu;
    if (delta > 1) saturating_increment(counters_.imu_samples_skipped, delta - 1);
  }
  last_imu_counter_ = s.sample_counter;
  have_imu_counter_ = true;
  const bool saturated = s.acc_saturated || s.gyro_saturated;
  if (saturated) saturating_increment(counters_.imu_saturated);
  last_imu_temp_c_ = static_cast<float>(s.temp_counts) / drivers::qmi8658c::kTempCountsPerC;

  const std::uint32_t t32 = static_cast<std::uint32_t>(now_us);
  if (imu_gate_.due(now_us)) {
    protocol::RawImu m{};
    for (int i = 0; i < 3; ++i) {
      m.acc_counts[i] = s.acc_counts[i];
      m.gyro_counts[i] = s.gyro_counts[i];
      if (s.acc_counts[i] == 32767 || s.acc_counts[i] == -32768) m.saturation |= static_cast<std::uint8_t>(1u << i);
      if (s.gyro_counts[i] == 32767 || s.gyro_counts[i] == -32768) m.saturation |= static_cast<std::uint8_t>(1u << (3 + i));
    }
    m.temp_counts = s.temp_counts;
    send(m, t32);
  }

  // SI, calibrated (at the IMU's own temperature, for the bias tempcos), into the estimator.
  const protocol::CalibrationModel& c = params_.calibration;
  const float acc_scale = kGravity / imu_.acc_counts_per_g();
  const float gyro_scale = kDegToRad / imu_.gyro_counts_per_dps();
  float gyro_raw[3], acc_raw[3];
  EstimatorInput<float> in{};
  float acc[3], gyro[3];
  for (int i = 0; i < 3; ++i) {
    gyro_raw[i] = static_cast<float>(s.gyro_counts[i]) * gyro_scale;
    acc_raw[i] = static_cast<float>(s.acc_counts[i]) * acc_scale;
  }
  apply_gyro_calibration(c, gyro_raw, last_imu_temp_c_, gyro);
  apply_acc_calibration(c, acc_raw, last_imu_temp_c_, acc);
  in.gyro_rad_s = {now_us, {gyro[0], gyro[1], gyro[2]}, !s.gyro_saturated};
  in.acc_m_s2 = {now_us, {acc[0], acc[1], acc[2]}, !s.acc_saturated};
  in.mag_ut = pending_mag_;
  pending_mag_.valid = false;  // each field sample is used once
  if (calibration_state_ == protocol::CalibrationState::kCollecting) calibration_sample_gyro(gyro_raw);
  if (Estimator<float>* e = estimator()) {
    e->update(in);
    last_output_ = e->output();
    if (attitude_gate_.due(now_us)) {
      protocol::Attitude a{};
      const Quat<float>& q = last_output_.q_body_to_enu;
      const float qv[4] = {q.w, q.x, q.y, q.z};
      for (int i = 0; i < 4; ++i) {
        float v = qv[i] * protocol::kQuatCountsPerUnit;
        v = v > 32767.f ? 32767.f : (v < -32768.f ? -32768.f : v);
        a.q_counts[i] = static_cast<std::int16_t>(v >= 0 ? v + 0.5f : v - 0.5f);
      }
      a.estimator_id = e->id();
      a.flags = last_output_.flags;
      if (s.gyro_saturated) a.flags |= kFlagGyroSaturated;
      const float acc_counts = last_output_.heading_accuracy_rad / protocol::kHeadingAccuracyRadPerCount;
      a.heading_accuracy_counts = (acc_counts >= 0.f && acc_counts < 65535.f) ? static_cast<std::uint16_t>(acc_counts)
                                                                             : protocol::kHeadingAccuracyUnknown;
      send(a, static_cast<std::uint32_t>(last_output_.time_us ? last_output_.time_us : now_us));
    }
  }
}

void Device::service_mag(std::uint64_t now_us) {
  if (!mag_slot_.ok) {
    if (now_us >= mag_slot_.retry_at_us) {
      saturating_increment(counters_.sensor_reinits);
      init_mag();
    }
    return;
  }
  if (now_us < mag_slot_.next_poll_us) return;
  drivers::MagSample s;
  const drivers::DriverResult r = mag_.read_if_ready(s);
  if (r == drivers::DriverResult::kNoNewData) {
    mag_slot_.not_ready(now_us);
    return;
  }
  if (r != drivers::DriverResult::kOk) {
    bus_error(mag_slot_, counters_.i2c_errors_mag, now_us);
    return;
  }
  mag_slot_.sample(now_us);
  saturating_increment(counters_.mag_samples);
  if (mag_first_sample_) s.overrun = false;
  mag_first_sample_ = false;
  if (s.overrun) saturating_increment(counters_.mag_overruns);
  if (s.saturated) saturating_increment(counters_.mag_saturated);
  if (mag_gate_.due(now_us)) {
    protocol::RawMag m{};
    for (int i = 0; i < 3; ++i) m.mag_counts[i] = s.counts[i];
    m.temp_counts = s.temp_counts;
    m.status = static_cast<std::uint8_t>(protocol::kMagStatusDataReady | (s.saturated ? protocol::kMagStatusOverflow : 0) |
                                         (s.overrun ? protocol::kMagStatusDataSkipped : 0));
    send(m, static_cast<std::uint32_t>(now_us));
  }
  const float scale = 1.f / mag_.counts_per_ut();
  float raw[3];
  for (int i = 0; i < 3; ++i) raw[i] = static_cast<float>(s.counts[i]) * scale;
  if (calibration_state_ == protocol::CalibrationState::kCollecting) calibration_sample_mag(raw);
  float cal[3];
  apply_mag_calibration(params_.calibration, raw, cal);
  pending_mag_ = {now_us, {cal[0], cal[1], cal[2]}, !s.saturated};
}

void Device::service_baro(std::uint64_t now_us) {
  if (!baro_slot_.ok) {
    if (now_us >= baro_slot_.retry_at_us) {
      saturating_increment(counters_.sensor_reinits);
      init_baro();
    }
    return;
  }
  if (now_us < baro_slot_.next_poll_us) return;
  drivers::BaroSample s;
  const drivers::DriverResult r = baro_.read_if_ready(s);
  if (r == drivers::DriverResult::kNoNewData) {
    baro_slot_.not_ready(now_us);
    return;
  }
  if (r != drivers::DriverResult::kOk) {
    bus_error(baro_slot_, counters_.i2c_errors_baro, now_us);
    return;
  }
  baro_slot_.consecutive_errors = 0;
  baro_slot_.not_ready(now_us);  // keep polling at the interleave rate
  if (!s.new_pressure) return;
  baro_slot_.last_sample_us = now_us;
  saturating_increment(counters_.baro_samples);
  if (env_gate_.due(now_us)) {
    protocol::Environment m{};
    const float p_counts = s.pressure_pa * 64.f;  // pressure_pa_per_count = 1/64
    const float t_counts = s.temperature_c * 100.f;
    m.pressure_counts = static_cast<std::int32_t>(p_counts + 0.5f);
    m.temp_counts = static_cast<std::int16_t>(t_counts >= 0 ? t_counts + 0.5f : t_counts - 0.5f);
    m.valid = protocol::kEnvPressureValid | protocol::kEnvTemperatureValid;
    send(m, static_cast<std::uint32_t>(now_us));
  }
}

void Device::update_health(std::uint64_t now_us) {
  std::uint8_t h = 0;
  if (imu_slot_.ok) h |= protocol::kHealthImuOk;
  if (mag_slot_.ok) h |= protocol::kHealthMagOk;
  if (baro_slot_.ok) h |= protocol::kHealthBaroOk;
  if (imu_slot_.stale(now_us)) h |= protocol::kHealthImuStale;
  if (mag_slot_.stale(now_us)) h |= protocol::kHealthMagStale;
  if (baro_slot_.stale(now_us)) h |= protocol::kHealthBaroStale;
  counters_.sensor_health = h;
}

void Device::service_timers(std::uint64_t now_us) {
  if (calibration_state_ == protocol::CalibrationState::kCollecting && now_us >= calibration_run_.end_us) {
    finish_calibration(now_us);
  }
  if (status_gate_.due(now_us)) {
    update_health(now_us);
    const std::uint64_t window = now_us - load_window_start_us_;
    counters_.loop_load_permyriad = window ? static_cast<std::uint16_t>(busy_us_ * 10000u / window > 10000u
                                                                            ? 10000u : busy_us_ * 10000u / window)
                                           : 0;
    busy_us_ = 0;
    load_window_start_us_ = now_us;
    send_status(now_us);
  }
  if (info_gate_.due(now_us)) send_device_info(0);
}

void Device::poll() {
  const std::uint64_t start = clock_.now_us();
  service_rx(start);
  service_imu(clock_.now_us());
  service_mag(clock_.now_us());
  service_baro(clock_.now_us());
  service_timers(clock_.now_us());
  busy_us_ += clock_.now_us() - start;
  counters_.i2c_retries = bus_.retries();
}

std::uint64_t Device::next_due_us() const {
  std::uint64_t t = imu_slot_.next_due_us();
  const std::uint64_t candidates[] = {mag_slot_.next_due_us(), baro_slot_.next_due_us(), status_gate_.next_us(),
                                      info_gate_.next_us(),
                                      calibration_state_ == protocol::CalibrationState::kCollecting
                                          ? calibration_run_.end_us : UINT64_MAX};
  for (std::uint64_t c : candidates) t = c < t ? c : t;
  return t;
}

}  // namespace compass::core::device
