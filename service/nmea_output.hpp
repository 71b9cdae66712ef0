// One device's NMEA 0183 output: keeps the latest HOST and DEVICE attitude the pipeline hands it
// (a copy, nothing more, so the pipeline never waits), and at rate_hz turns the current one into
// HDG/HDT/XDR/ROT sentences for its sinks (UDP, TCP, pty). HOST is used while it is fresh, DEVICE
// when there is no host attitude.
#pragma once

#include <boost/asio/io_context.hpp>
#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "compass.h"
#include "service/config.hpp"
#include "service/nmea_sentence.hpp"
#include "service/nmea_sinks.hpp"

namespace compass::service {

struct NmeaOutputCounters {
  std::uint64_t sets = 0;           // output instants with a fresh attitude
  std::uint64_t no_attitude = 0;    // output instants without one (nothing sent)
  std::uint64_t untrustworthy = 0;  // sets from an untrustworthy attitude
  NmeaSinkCounters sinks;           // summed over the sinks
};

// An attitude older than this (by the host's clock) is not sent: the device has gone quiet.
constexpr std::chrono::milliseconds kNmeaFreshness{1000};
// Heading from the gyroscope alone is trusted for this long, then sentences say it is not.
constexpr std::chrono::seconds kNmeaMagUnavailableTrusted{10};
// Rate of turn is the heading change over about this long (a steadier figure than one step).
constexpr double kNmeaRotWindowS = 1.0;

// The part with no I/O: which attitude, what it means as a HeadingSample. Unit-tested on its own.
class NmeaSampler {
 public:
  using Clock = std::chrono::steady_clock;
  void on_attitude(const compass_msg_Attitude& a, Clock::time_point now);
  // The sample to send now; nullopt when neither source is fresh.
  std::optional<nmea::HeadingSample> sample(Clock::time_point now);
  // The source of the last sample() (compass_msg_HOST or compass_msg_DEVICE).
  compass_msg_Source source() const { return source_; }

 private:
  struct Held {
    compass_msg_Attitude attitude{};
    Clock::time_point received{};
    std::optional<Clock::time_point> mag_unavailable_since;
    bool present = false;
  };
  struct HistoryPoint {
    double t_s;
    double heading_deg;
  };
  Held host_, device_;
  compass_msg_Source source_ = compass_msg_HOST;
  std::vector<HistoryPoint> history_;  // of the current source, oldest first, about one window
};

class NmeaOutput {
 public:
  // Opens every configured sink; one that cannot be opened is logged and left out (the device
  // itself still runs).
  NmeaOutput(boost::asio::io_context& io, const std::string& device_name, const NmeaConfig& config);
  ~NmeaOutput();
  NmeaOutput(const NmeaOutput&) = delete;
  NmeaOutput& operator=(const NmeaOutput&) = delete;

  void on_attitude(const compass_msg_Attitude& a);
  NmeaOutputCounters counters() const;

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;  // shared with the timer's handler
};

}  // namespace compass::service
