// Stream profiles per line rate (PROTOCOL.md §6) and the byte budget they use. The firmware
// starts with line_profile(baud); compassd can check a SET_RATES against the budget before sending.
#pragma once

#include <cstdint>

#include "protocol/messages.hpp"

namespace compass::protocol {

// Largest share of the line (baud / 10 bytes/s for 8N1) the periodic streams may use; the rest is
// for command replies, CALIBRATION and TEXT.
inline constexpr double kMaxLineShare = 0.75;

// DEVICE_INFO's period in every profile, and what compassd asks for with the rates.
inline constexpr std::uint16_t kInfoPeriodMs = 5000;

inline constexpr Rates kProfile230400{22420, 10000, 10000, 1000, 100, kInfoPeriodMs};  // the default
inline constexpr Rates kProfile115200{11210, 5000, 5000, 1000, 100, kInfoPeriodMs};
inline constexpr Rates kProfile9600{0, 1000, 1000, 100, 100, kInfoPeriodMs};  // no raw IMU

// The profile for a line rate: the richest one that fits.
constexpr Rates line_profile(std::uint32_t baud) {
  return baud >= 230400 ? kProfile230400 : baud >= 115200 ? kProfile115200 : kProfile9600;
}

template <typename T>
constexpr double frame_bytes() {
  return static_cast<double>(MessageTraits<T>::payload_size + kWireOverhead);
}

// Bytes per second on the wire (header, CRC, COBS byte and both delimiters counted).
constexpr double stream_bytes_per_s(const Rates& r) {
  return frame_bytes<RawImu>() * r.imu_rate_chz / 100.0 + frame_bytes<RawMag>() * r.mag_rate_chz / 100.0 +
         frame_bytes<Attitude>() * r.attitude_rate_chz / 100.0 +
         frame_bytes<Environment>() * r.environment_rate_chz / 100.0 +
         frame_bytes<Status>() * r.status_rate_chz / 100.0 +
         (r.info_period_ms ? frame_bytes<DeviceInfo>() * 1000.0 / r.info_period_ms : 0.0);
}

constexpr double line_bytes_per_s(std::uint32_t baud) { return baud / 10.0; }

// stream_bytes_per_s(r) <= kMaxLineShare * line_bytes_per_s(baud), multiplied out by
// 4000 info_period_ms into integers: exact, and the firmware (which checks every SET_RATES)
// links no soft-double library for it.
constexpr bool fits_line(const Rates& r, std::uint32_t baud) {
  static_assert(kMaxLineShare == 0.75, "the integer form below is written for 3/4 of the line");
  using U = std::uint64_t;
  const U per_100_s = U(MessageTraits<RawImu>::payload_size + kWireOverhead) * r.imu_rate_chz +
                      U(MessageTraits<RawMag>::payload_size + kWireOverhead) * r.mag_rate_chz +
                      U(MessageTraits<Attitude>::payload_size + kWireOverhead) * r.attitude_rate_chz +
                      U(MessageTraits<Environment>::payload_size + kWireOverhead) * r.environment_rate_chz +
                      U(MessageTraits<Status>::payload_size + kWireOverhead) * r.status_rate_chz;
  const U period_ms = r.info_period_ms ? r.info_period_ms : 1;
  const U info = r.info_period_ms ? U(MessageTraits<DeviceInfo>::payload_size + kWireOverhead) * 4000000u : 0;
  return 40 * per_100_s * period_ms + info <= 300 * U(baud) * period_ms;
}

}  // namespace compass::protocol
