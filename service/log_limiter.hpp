// Log lines a peer can provoke, limited per kind: each kind may write `burst` lines at once and
// one more every `period`; a line that passes after some were held back says how many. A flood of
// bad requests (or Cyclone reporting failed handshakes a few times a second per stranger) then
// costs a handful of lines, not one per event, and nothing is lost silently: the count is there.
// Thread-safe (Cyclone's log sink calls it from its own threads).
#pragma once

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "service/bounded_map.hpp"

namespace compass::service {

struct LogLimits {
  double burst = 5.0;                     // lines a kind may write at once
  std::chrono::milliseconds period{10000};  // one more line per period afterwards
  std::size_t max_kinds = 512;            // kinds remembered (oldest forgotten beyond)
};

class LogLimiter {
 public:
  using Clock = std::chrono::steady_clock;
  explicit LogLimiter(LogLimits limits = {});

  // nullopt: hold this line back (counted). Otherwise the line may go out, and the value is how
  // many lines of its kind were held back since the last one that went out.
  std::optional<std::uint64_t> admit(std::string_view kind, Clock::time_point now = Clock::now());

  std::uint64_t held_back() const;  // lines held back in total
  // Kinds with lines held back whose budget allows a line again, each with its count (reset):
  // for a periodic summary, so a flood that stops still leaves its size in the log.
  std::vector<std::pair<std::string, std::uint64_t>> take_held(Clock::time_point now = Clock::now());

 private:
  struct Kind {
    double tokens = -1.0;  // < 0: not yet initialised
    Clock::time_point last;
    std::uint64_t held = 0;
  };
  LogLimits limits_;
  mutable std::mutex mutex_;
  BoundedMap<std::string, Kind> kinds_;
  std::uint64_t held_total_ = 0;
};

// The process's limiter for everything peers can provoke.
LogLimiter& peer_log_limiter();

// spdlog at `level` if the kind's budget allows; a held-back count is appended as
// " (N more like this held back)".
template <class... Args>
void limited_log(spdlog::level::level_enum level, std::string_view kind, fmt::format_string<Args...> format,
                 Args&&... args) {
  if (!spdlog::should_log(level)) return;
  const auto admitted = peer_log_limiter().admit(kind);
  if (!admitted) return;
  std::string line = fmt::format(format, std::forward<Args>(args)...);
  if (*admitted > 0) line += fmt::format(" ({} more like this held back)", *admitted);
  spdlog::log(level, "{}", line);
}

// Writes one line per kind with lines held back (call it periodically, e.g. once a second).
void log_held_back_summary();

}  // namespace compass::service
