// The device names other daemons publish (from their DeviceInfo), so that a command addressed by a
// name that is not unique on the domain can be refused by every daemon that has it instead of
// acting on several devices at once. Bounded: at most `capacity` (name, publisher) pairs, oldest
// forgotten; a claim lapses after `lifetime` without a DeviceInfo (they come every few seconds).
#pragma once

#include <chrono>
#include <string>

#include "service/bounded_map.hpp"

namespace compass::service {

class PeerDeviceNames {
 public:
  using Clock = std::chrono::steady_clock;
  explicit PeerDeviceNames(std::size_t capacity = 1024, std::chrono::seconds lifetime = std::chrono::seconds(15))
      : lifetime_(lifetime), names_(capacity) {}

  // Another publisher (not this daemon) announced a device of this name.
  void seen(const std::string& name, const std::string& publisher, Clock::time_point now = Clock::now());
  // Does another live publisher have a device of this name?
  bool taken_elsewhere(const std::string& name, Clock::time_point now = Clock::now()) const;
  std::uint64_t forgotten() const { return names_.evicted(); }
  std::size_t size() const { return names_.size(); }

 private:
  std::chrono::seconds lifetime_;
  BoundedMap<std::string, Clock::time_point> names_;  // name + '\n' + publisher -> last seen
};

}  // namespace compass::service
