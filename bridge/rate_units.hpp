// A rate in Hz as the protocol carries it: centi-Hz in 16 bits (22420 = 224.2 Hz), rounded,
// clamped to 0..655.35 Hz.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace compass::bridge {

inline std::uint16_t centi_hz(double hz) {
  return static_cast<std::uint16_t>(std::clamp(std::lround(hz * 100.0), 0L, 65535L));
}

}  // namespace compass::bridge
