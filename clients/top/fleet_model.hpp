// compass-top's picture of the fleet: the newest samples of every device seen on DDS, the rates at
// which its streams arrive and its error counters as rates. The DDS thread feeds it; the display
// takes a snapshot (a copy, under the lock for a moment) and draws from that, so a slow terminal
// never holds up the DDS side.
#pragma once

#include "compass.h"

#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace compass::top {

using Clock = std::chrono::steady_clock;

// Samples per second of one stream, from the publisher's receive times of the samples of the last
// kWindow (exact spacing, whatever batching happens between the daemon and here). A stream that
// brought nothing here for kWindow reads 0.
class RateMeter {
 public:
  static constexpr std::chrono::seconds kWindow{2};
  void add(int64_t publisher_time_ns, Clock::time_point arrived);
  double rate_hz(Clock::time_point now) const;

 private:
  std::deque<int64_t> times_ns_;
  Clock::time_point last_arrival_{};
};

// Per-second rates of the DeviceStatus counters, from the statuses of the last kWindow.
class CounterRates {
 public:
  static constexpr std::chrono::seconds kWindow{10};
  void add(Clock::time_point t, const compass_msg_DeviceStatus& s);
  // NaN until two statuses at least half a second apart are known.
  double crc_errors_per_s() const { return rate(&Point::crc_errors); }
  double sequence_gaps_per_s() const { return rate(&Point::sequence_gaps); }
  double frames_lost_per_s() const { return rate(&Point::frames_lost); }

 private:
  struct Point {
    Clock::time_point t;
    uint64_t crc_errors, sequence_gaps, frames_lost;
  };
  double rate(uint64_t Point::*counter) const;
  std::deque<Point> points_;
};

// The streams whose arrival rate is shown against the rate DeviceInfo says is configured.
enum class Stream { kImu, kMag, kAttitude, kEnvironment, kCount };

// One device as the display sees it: plain copies, no references into the model.
struct DeviceView {
  std::string device_id;
  bool has_status = false, has_info = false, has_attitude = false, has_environment = false, has_imu = false,
       has_mag = false;
  compass_msg_DeviceStatus status{};
  compass_msg_DeviceInfo info{};
  compass_msg_Attitude attitude{};  // the host's estimate while it is fresh, else the device's
  compass_msg_Environment environment{};
  compass_msg_RawImu imu{};
  compass_msg_RawMag mag{};
  double received_hz[static_cast<int>(Stream::kCount)] = {};    // measured here
  double configured_hz[static_cast<int>(Stream::kCount)] = {};  // DeviceInfo; NaN without it
  double crc_errors_per_s = 0, sequence_gaps_per_s = 0, frames_lost_per_s = 0;  // NaN: not yet known
  double sample_age_s = 0;  // since the newest telemetry sample arrived here; NaN: none yet
  bool stopped = false;     // no telemetry for kStoppedAfter
};

// A device with no telemetry for this long is shown as stopped (whatever its last status said).
inline constexpr std::chrono::milliseconds kStoppedAfter{2000};
// The host's attitude is preferred while its newest sample is younger than this.
inline constexpr std::chrono::milliseconds kHostFresh{1000};

class FleetModel {
 public:
  // Each call takes the lock; the DDS side calls lock() once around a batch with the *_locked forms.
  std::unique_lock<std::mutex> lock() { return std::unique_lock<std::mutex>(mutex_); }
  void on_status_locked(const compass_msg_DeviceStatus& s, Clock::time_point now);
  void on_info_locked(const compass_msg_DeviceInfo& s, Clock::time_point now);
  void on_attitude_locked(const compass_msg_Attitude& s, Clock::time_point now);
  void on_environment_locked(const compass_msg_Environment& s, Clock::time_point now);
  void on_imu_locked(const compass_msg_RawImu& s, Clock::time_point now);
  void on_mag_locked(const compass_msg_RawMag& s, Clock::time_point now);
  // The device's instance went away (its daemon stopped or died, or it was removed).
  void on_gone_locked(const std::string& device_id);

  // Every device, in device_id order.
  std::vector<DeviceView> snapshot(Clock::time_point now);
  size_t size();

 private:
  struct Device {
    DeviceView view;
    compass_msg_Attitude host_attitude{}, device_attitude{};
    bool has_host = false, has_device = false;
    Clock::time_point host_at{}, last_sample_at{};
    bool any_sample = false;
    RateMeter meters[static_cast<int>(Stream::kCount)];
    CounterRates counters;
  };
  Device& device(const char* id);
  void telemetry(Device& d, Stream s, int64_t publisher_time_ns, Clock::time_point now);

  std::mutex mutex_;
  std::map<std::string, Device, std::less<>> devices_;
};

}  // namespace compass::top
