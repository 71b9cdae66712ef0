// Plausibility limits of the protocol 1.1 calibration terms, one set for every place that accepts
// a model from outside: the device's parameter check, compassd's SET_CALIBRATION mapping and host
// fusion's sanity check. A few percent of scale and a few degrees of axis error are real boards;
// beyond these is a failed fit or a mirrored axis.
#pragma once

namespace compass::protocol::calibration_limits {

inline constexpr float kAccMisalignmentMax = 0.1f;   // per element, from identity
inline constexpr float kGyroMatrixMax = 0.2f;        // per element, from identity (±3 % scale and more)
inline constexpr float kAccBiasTempcoMax = 0.05f;    // m/s²/°C: ten times any MEMS zero-g drift
inline constexpr float kGyroBiasTempcoMax = 0.01f;   // rad/s/°C: ten times the QMI8658C's ±0.05 °/s/°C
inline constexpr float kReferenceTemperatureMin = -60.f, kReferenceTemperatureMax = 125.f;  // °C

}  // namespace compass::protocol::calibration_limits
