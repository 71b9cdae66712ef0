#include "bridge/command_mapping.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>

#include "bridge/calibration_fields.hpp"
#include "bridge/rate_units.hpp"
#include "protocol/calibration_limits.hpp"
#include "protocol/profiles.hpp"

namespace compass::bridge {

namespace {

namespace lim = protocol::calibration_limits;

template <size_t N>
bool all_finite(const double (&v)[N]) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

template <size_t N>
bool all_zero(const double (&v)[N]) {
  for (double x : v)
    if (x != 0.0) return false;
  return true;
}

// Per-element distance from identity of a row-major 3x3 matrix.
bool near_identity(const double (&m)[9], double tolerance) {
  for (int i = 0; i < 9; ++i)
    if (!(std::fabs(m[i] - (i % 4 == 0 ? 1.0 : 0.0)) <= tolerance)) return false;
  return true;
}

}  // namespace

std::int32_t command_kind(const compass_msg_CommandRequest& request) {
  std::int32_t kind = 0;
  static_assert(sizeof kind == sizeof request.kind);
  std::memcpy(&kind, &request.kind, sizeof kind);
  return kind;
}

std::optional<protocol::Message> command_message(const compass_msg_CommandRequest& req, std::uint64_t host_time_us,
                                                 std::string* why) {
  auto fail = [why](std::string reason) -> std::optional<protocol::Message> {
    if (why) *why = std::move(reason);
    return std::nullopt;
  };
  const std::int32_t kind = command_kind(req);  // an unknown kind is refused below
  switch (kind) {
    case compass_msg_GET_INFO: return protocol::make_message(protocol::GetInfo{});
    case compass_msg_SET_RATES: {
      protocol::SetRates sr{};
      sr.rates = {centi_hz(req.imu_rate_hz),         centi_hz(req.mag_rate_hz),    centi_hz(req.attitude_rate_hz),
                  centi_hz(req.environment_rate_hz), centi_hz(req.status_rate_hz), protocol::kInfoPeriodMs};
      return protocol::make_message(sr);
    }
    case compass_msg_SET_ESTIMATOR: {
      if (req.estimator_id > static_cast<std::uint8_t>(protocol::EstimatorId::kAhrs))
        return fail("estimator_id must be 0 (none), 1 (thesis) or 2 (ahrs)");
      protocol::SetEstimator se{};
      se.estimator_id = static_cast<protocol::EstimatorId>(req.estimator_id);
      return protocol::make_message(se);
    }
    case compass_msg_CALIBRATION_START: {
      if (req.calibration_kind < static_cast<std::uint8_t>(protocol::CalibrationKind::kMagnetometer) ||
          req.calibration_kind > static_cast<std::uint8_t>(protocol::CalibrationKind::kAccelerometer))
        return fail("calibration_kind must be 1, 2 or 3");
      protocol::StartCalibration sc{};
      sc.kind = static_cast<protocol::CalibrationKind>(req.calibration_kind);
      sc.duration_s = req.calibration_duration_s;
      return protocol::make_message(sc);
    }
    case compass_msg_CALIBRATION_STORE: return protocol::make_message(protocol::SaveParams{});
    case compass_msg_SET_CALIBRATION: {
      std::string reason;
      auto model = calibration_from_request(req, &reason);
      if (!model) return fail("calibration model refused: " + reason);
      protocol::SetCalibration sc{};
      sc.model = *model;
      return protocol::make_message(sc);
    }
    case compass_msg_REBOOT: return protocol::make_message(protocol::Reboot{});
    case compass_msg_TIME_SYNC: {
      protocol::TimeSync ts{};
      ts.host_time_us = host_time_us;
      return protocol::make_message(ts);
    }
  }
  return fail("unknown command kind " + std::to_string(kind));
}

std::optional<protocol::CalibrationModel> calibration_from_request(const compass_msg_CommandRequest& r,
                                                                   std::string* why) {
  auto fail = [why](const char* reason) -> std::optional<protocol::CalibrationModel> {
    if (why) *why = reason;
    return std::nullopt;
  };
  if (r.kind != compass_msg_SET_CALIBRATION) return fail("not a SET_CALIBRATION request");
  if (!all_finite(r.hard_iron_ut) || !all_finite(r.soft_iron) || !all_finite(r.mag_to_imu_wxyz) ||
      !all_finite(r.gyro_bias_rad_s) || !all_finite(r.accel_bias_m_s2) || !all_finite(r.accel_scale))
    return fail("calibration model has a non-finite value");
  double n2 = 0;
  for (double q : r.mag_to_imu_wxyz) n2 += q * q;
  if (std::fabs(std::sqrt(n2) - 1.0) > 1e-3) return fail("mag_to_imu_wxyz is not a unit quaternion");
  if (!(r.coverage >= 0.0 && r.coverage <= 1.0)) return fail("coverage is not within 0..1");
  for (double s : r.accel_scale)
    if (!(s > 0.5 && s < 2.0)) return fail("accel_scale outside 0.5..2");
  // Protocol 1.1 terms. A client written before them leaves them zero: an all-zero matrix means
  // identity, and zero tempcos with reference 0 mean the default reference (nothing to apply).
  if (!all_finite(r.accel_misalignment) || !all_finite(r.gyro_matrix) || !all_finite(r.accel_bias_tempco_m_s2_per_c) ||
      !all_finite(r.gyro_bias_tempco_rad_s_per_c) || !std::isfinite(r.reference_temperature_c))
    return fail("calibration model has a non-finite value");
  const bool acc_m_unset = all_zero(r.accel_misalignment), gyro_m_unset = all_zero(r.gyro_matrix);
  if (!acc_m_unset && !near_identity(r.accel_misalignment, lim::kAccMisalignmentMax))
    return fail("accel_misalignment beyond 0.1 of identity");
  if (!gyro_m_unset && !near_identity(r.gyro_matrix, lim::kGyroMatrixMax)) return fail("gyro_matrix beyond 0.2 of identity");
  for (double k : r.accel_bias_tempco_m_s2_per_c)
    if (std::fabs(k) > lim::kAccBiasTempcoMax) return fail("accel_bias_tempco beyond 0.05 m/s^2/C");
  for (double k : r.gyro_bias_tempco_rad_s_per_c)
    if (std::fabs(k) > lim::kGyroBiasTempcoMax) return fail("gyro_bias_tempco beyond 0.01 rad/s/C");
  const bool tempco_unset = all_zero(r.accel_bias_tempco_m_s2_per_c) && all_zero(r.gyro_bias_tempco_rad_s_per_c);
  const bool reference_unset = tempco_unset && r.reference_temperature_c == 0.0;
  if (!reference_unset && !(r.reference_temperature_c >= lim::kReferenceTemperatureMin &&
                           r.reference_temperature_c <= lim::kReferenceTemperatureMax))
    return fail("reference_temperature_c outside -60..125");
  protocol::CalibrationModel m;
  m.calibration_id = r.calibration_id;
  for (int i = 0; i < 3; ++i) {
    m.hard_iron_ut[i] = static_cast<float>(r.hard_iron_ut[i]);
    m.gyro_bias_rad_s[i] = static_cast<float>(r.gyro_bias_rad_s[i]);
    m.acc_bias_m_s2[i] = static_cast<float>(r.accel_bias_m_s2[i]);
    m.acc_scale[i] = static_cast<float>(r.accel_scale[i]);
  }
  for (int i = 0; i < 9; ++i) {
    m.soft_iron[i] = static_cast<float>(r.soft_iron[i]);
    if (!acc_m_unset) m.acc_misalignment[i] = static_cast<float>(r.accel_misalignment[i]);
    if (!gyro_m_unset) m.gyro_matrix[i] = static_cast<float>(r.gyro_matrix[i]);
  }
  for (int i = 0; i < 3; ++i) {
    m.acc_bias_tempco_m_s2_per_c[i] = static_cast<float>(r.accel_bias_tempco_m_s2_per_c[i]);
    m.gyro_bias_tempco_rad_s_per_c[i] = static_cast<float>(r.gyro_bias_tempco_rad_s_per_c[i]);
  }
  if (!reference_unset) m.reference_temperature_c = static_cast<float>(r.reference_temperature_c);
  for (int i = 0; i < 4; ++i) m.mag_to_imu_wxyz[i] = static_cast<float>(r.mag_to_imu_wxyz[i]);
  m.fit_residual_ut = static_cast<float>(r.fit_residual_ut);  // NaN allowed: "not fitted"
  m.coverage = static_cast<float>(r.coverage);
  return m;
}

void set_calibration_request(const protocol::CalibrationModel& m, compass_msg_CommandRequest& r) {
  r.kind = compass_msg_SET_CALIBRATION;
  copy_calibration_model(m, r);
}

bool only_protocol10_terms(const protocol::CalibrationModel& m) {
  const protocol::CalibrationModel defaults{};
  for (int i = 0; i < 9; ++i)
    if (m.acc_misalignment[i] != defaults.acc_misalignment[i] || m.gyro_matrix[i] != defaults.gyro_matrix[i]) return false;
  for (int i = 0; i < 3; ++i)
    if (m.acc_bias_tempco_m_s2_per_c[i] != 0.0f || m.gyro_bias_tempco_rad_s_per_c[i] != 0.0f) return false;
  return true;  // the reference temperature alone changes nothing when the tempcos are zero
}

}  // namespace compass::bridge
