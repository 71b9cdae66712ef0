// Receiver side: turns the header's 32-bit device time (µs since boot, wraps every 71.6 min) into
// 64-bit device µs since boot. Consecutive frames are assumed less than half a wrap (35.8 min)
// apart, in either direction: a frame may carry an older data-ready instant than the one before it
// (ATTITUDE may lag RAW_IMU), and such a frame does not move the reference back. STATUS frames
// carry the 64-bit uptime whose low 32 bits equal their t_dev_us: anchor() fixes the wrap count on
// it. A device boot (SEQ_RESTART) either restarts the count at the frame's time (restart(), the
// boot is known: anchored) or forgets the reference (reset(), the next frame is taken as in the
// first wrap period). Until the first anchor or restart the high bits are a guess: anchored() is
// false. One implementation for compassd, compass-decode, compass-eval and the bridge's mapper.
// Header-only, freestanding (also built for the Cortex-M3).
#pragma once

#include <cstdint>

namespace compass::protocol {

struct DeviceTimeState {
  bool anchored = false;
  std::uint64_t last_us = 0;    // newest unwrapped time seen (the reference)
  std::uint64_t wraps = 0;      // 2^32 boundaries crossed forward
  std::uint64_t reanchors = 0;  // STATUS anchors that changed the unwrapped value
  std::uint64_t restarts = 0;   // device boots seen through restart()
};

class DeviceTimeUnwrapper {
 public:
  // The 64-bit time of a frame stamped t32.
  std::uint64_t unwrap(std::uint32_t t32) {
    if (!have_) {
      // No reference yet: assume the first wrap period (boot less than 71.6 min ago).
      have_ = true;
      state_.last_us = t32;
      return t32;
    }
    const std::uint32_t last32 = static_cast<std::uint32_t>(state_.last_us);
    const std::int64_t delta = static_cast<std::int32_t>(t32 - last32);  // signed: ±2^31 µs
    // Older than boot cannot be: the reference was a guess.
    if (delta < 0 && state_.last_us < static_cast<std::uint64_t>(-delta)) return t32;
    const std::uint64_t value = state_.last_us + static_cast<std::uint64_t>(delta);
    if (delta > 0) {
      if ((value >> 32) != (state_.last_us >> 32)) ++state_.wraps;
      state_.last_us = value;
    }
    return value;
  }

  // A STATUS frame: uptime_us is the authoritative 64-bit time of this frame.
  void anchor(std::uint64_t uptime_us) {
    if (have_ && state_.last_us != uptime_us) {
      // An anchor that only moves time forward within the unwrapped sequence is the normal case;
      // count only real corrections (unknown high bits before, or a jump).
      const std::uint32_t last32 = static_cast<std::uint32_t>(state_.last_us);
      const std::int64_t delta = static_cast<std::int32_t>(static_cast<std::uint32_t>(uptime_us) - last32);
      if (state_.last_us + static_cast<std::uint64_t>(delta) != uptime_us) ++state_.reanchors;
    }
    have_ = true;
    state_.anchored = true;
    state_.last_us = uptime_us;
  }

  // A boot seen with its first frame (SEQ_RESTART): time starts again from t32 (the device's
  // clock starts at 0 at boot), so the wrap count is known.
  void restart(std::uint32_t t32) {
    have_ = true;
    state_.anchored = true;
    state_.last_us = t32;
    ++state_.restarts;
  }

  // The device rebooted and the receiver does not take the frame as the boot's first: forget the
  // reference (the counters stay).
  void reset() {
    have_ = false;
    state_.anchored = false;
  }

  const DeviceTimeState& state() const { return state_; }
  // True once a STATUS (or a restart) has fixed the wrap count.
  bool anchored() const { return state_.anchored; }

 private:
  DeviceTimeState state_;
  bool have_ = false;
};

}  // namespace compass::protocol
