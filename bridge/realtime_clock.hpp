// CLOCK_REALTIME in ns since the Unix epoch: the host receive time every sample carries.
#pragma once

#include <time.h>

#include <cstdint>

namespace compass::bridge {

inline std::int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace compass::bridge
