// The device's parameters: what SET_RATES, SET_ESTIMATOR, SET_CALIBRATION change and SAVE_PARAMS
// stores. Two presets: `kMoving` (the defaults, chosen for a handheld compass: fast-mode I2C, IMU
// ±8 g / ±1024 dps at 224.2 Hz, magnetometer OSR 512 at 100 Hz, barometer 16/s) and `kThesis` (the
// thesis's sensor settings, for the baseline; its self-test trigger bits are not kept, since output
// with them set is undefined). Serialised little-endian with a layout version: a record of another
// layout is recognised and replaced by defaults rather than misread.
#pragma once

#include <cstddef>
#include <cstdint>

#include "core/drivers/hp5806.hpp"
#include "core/drivers/qmc5883l.hpp"
#include "core/drivers/qmi8658c.hpp"
#include "core/estimator.hpp"
#include "protocol/messages.hpp"

namespace compass::core::device {

enum class Preset : std::uint8_t { kMoving = 0, kThesis = 1 };

struct Params {
  protocol::Rates rates{};                  // centi-Hz per stream, DEVICE_INFO period in ms
  EstimatorId estimator{EstimatorId::kAhrs};
  std::uint32_t i2c_hz{400000};             // SCL
  drivers::ImuSettings imu{};
  drivers::MagSettings mag{};
  drivers::BaroSettings baro{};
  protocol::CalibrationModel calibration{};
  std::uint32_t boot_count{0};              // incremented and stored at every init()
};

Params default_params(Preset preset = Preset::kMoving);

// Layout 2 (protocol 1.1) appends the calibration fields 1.1 added after boot_count; a layout 1
// record (written by older firmware) still loads, with those fields at their defaults.
inline constexpr std::uint8_t kParamsLayoutVersion = 2;
inline constexpr std::size_t kParamsRecordSizeV1 = 1 + 12 + 1 + 4 + 4 + 3 + 4 + 112 + 4;  // 145
inline constexpr std::size_t kParamsRecordSize = kParamsRecordSizeV1 + 9 * 4 + 9 * 4 + 3 * 4 + 3 * 4 + 4;  // 245
// Serialise into `out` (kParamsRecordSize bytes, the current layout).
void serialize_params(const Params& params, std::uint8_t* out);
// Parse a stored record of layout 2 or 1. False (and `out` untouched) on a size that does not
// match its layout, an unknown layout or an invalid field.
bool deserialize_params(const std::uint8_t* data, std::size_t size, Params& out);
// Every field within what the hardware and the protocol accept (finite calibration, known codes).
bool params_valid(const Params& params);
// Finite, within the sensors' ranges; the 1.1 matrices near identity (acc 0.1, gyro 0.2 per
// element), tempcos bounded (acc 0.05 m/s²/°C, gyro 0.01 rad/s/°C), reference −60..125 °C: the
// limits of the host's fusion::sanity_problems().
bool calibration_valid(const protocol::CalibrationModel& model);

}  // namespace compass::core::device
