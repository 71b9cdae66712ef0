// Per-kind token buckets for log lines.
#include "service/log_limiter.hpp"

#include <algorithm>

namespace compass::service {

LogLimiter::LogLimiter(LogLimits limits) : limits_(limits), kinds_(limits.max_kinds) {}

std::optional<std::uint64_t> LogLimiter::admit(std::string_view kind, Clock::time_point now) {
  std::lock_guard lock(mutex_);
  Kind& k = kinds_.touch(std::string(kind));
  if (k.tokens < 0.0) {
    k.tokens = limits_.burst;
    k.last = now;
  }
  const double period_s = std::chrono::duration<double>(limits_.period).count();
  if (period_s > 0.0) {
    k.tokens = std::min(limits_.burst,
                        k.tokens + std::max(0.0, std::chrono::duration<double>(now - k.last).count()) / period_s);
  }
  k.last = std::max(k.last, now);
  if (k.tokens < 1.0) {
    ++k.held;
    ++held_total_;
    return std::nullopt;
  }
  k.tokens -= 1.0;
  const std::uint64_t held = k.held;
  k.held = 0;
  return held;
}

std::uint64_t LogLimiter::held_back() const {
  std::lock_guard lock(mutex_);
  return held_total_;
}

std::vector<std::pair<std::string, std::uint64_t>> LogLimiter::take_held(Clock::time_point now) {
  std::vector<std::string> kinds;
  {
    std::lock_guard lock(mutex_);
    kinds_.for_each([&](const std::string& name, const Kind& k) {
      if (k.held > 0) kinds.push_back(name);
    });
  }
  std::vector<std::pair<std::string, std::uint64_t>> out;
  for (const auto& name : kinds) {
    std::lock_guard lock(mutex_);
    Kind* k = kinds_.find(name);
    if (k == nullptr || k->held == 0) continue;
    const double period_s = std::chrono::duration<double>(limits_.period).count();
    const double tokens =
        period_s > 0.0 ? std::min(limits_.burst, k->tokens + std::chrono::duration<double>(now - k->last).count() / period_s)
                       : limits_.burst;
    if (tokens < 1.0) continue;
    k->tokens = tokens - 1.0;
    k->last = now;
    out.emplace_back(name, k->held);
    k->held = 0;
  }
  return out;
}

void log_held_back_summary() {
  for (const auto& [kind, n] : peer_log_limiter().take_held()) {
    spdlog::warn("{} more line(s) of kind \"{}\" held back", n, kind);
  }
}

LogLimiter& peer_log_limiter() {
  static LogLimiter limiter;
  return limiter;
}

}  // namespace compass::service
