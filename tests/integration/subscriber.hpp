// An in-process DDS subscriber on loopback for the integration tests: keeps what compassd
// publishes per device_id (samples, newest status and info, instances that went away).
#pragma once

#include <time.h>

#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "bridge/bridge_domain.hpp"
#include "bridge/dds/reader.hpp"
#include "bridge/dds/writer.hpp"
#include "bridge/qos_profiles.hpp"

namespace compass::test {

inline std::int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

struct Received {
  compass_msg_RawImu sample;
  std::int64_t received_ns;  // CLOCK_REALTIME when this process took it
};

// The telemetry readers keep a deep history: a test process descheduled for a while on a loaded
// machine must not lose samples on its own side and blame the daemon for the gap.
inline dds::Qos deep_telemetry_reader() {
  dds::Qos q = bridge::qos_profiles::telemetry_reader();
  q.keep_last(2048);
  return q;
}

// A command addressed to `device` from `client`, nothing else set.
inline compass_msg_CommandRequest command_to(const std::string& device, const std::string& client) {
  compass_msg_CommandRequest r{};
  std::snprintf(r.device_id, sizeof r.device_id, "%s", device.c_str());
  std::snprintf(r.client_id, sizeof r.client_id, "%s", client.c_str());
  return r;
}

// Such a command with the rates every command test asks for (attitude 50 Hz, status 1 Hz, raw IMU
// 100 Hz, magnetometer 50 Hz); the test sets what else its kind needs.
inline compass_msg_CommandRequest command_request(const std::string& device, const std::string& client, std::uint32_t id,
                                                  compass_msg_CommandKind kind) {
  compass_msg_CommandRequest r = command_to(device, client);
  r.request_id = id;
  r.kind = kind;
  r.attitude_rate_hz = 50;
  r.status_rate_hz = 1;
  r.imu_rate_hz = 100;
  r.mag_rate_hz = 50;
  return r;
}

class Subscriber {
 public:
  // `domain`: a domain of the test's own (DDS_DOMAIN_DEFAULT: the profile's, 0).
  explicit Subscriber(dds_domainid_t domain = DDS_DOMAIN_DEFAULT)
      : domain_(bridge::BridgeDomainSettings{.domain_id = domain, .cyclone_config = {}}),
        imu_(domain_.participant(), domain_.raw_imu(), deep_telemetry_reader()),
        attitude_(domain_.participant(), domain_.attitude(), deep_telemetry_reader()),
        status_(domain_.participant(), domain_.device_status(), bridge::qos_profiles::state_reader()),
        info_(domain_.participant(), domain_.device_info(), bridge::qos_profiles::state_reader()) {}

  void poll() {
    const std::int64_t now = realtime_ns();
    for (auto& s : imu_.take()) {
      if (s.info.valid_data) imus[s.data.device_id].push_back({s.data, now});
    }
    for (auto& s : attitude_.take()) {
      if (s.info.valid_data) (s.data.source == compass_msg_HOST ? host : device)[s.data.device_id].push_back(s.data);
    }
    for (auto& s : status_.take()) {
      if (s.info.valid_data) {
        status[s.data.device_id] = s.data;
        states[s.data.device_id].push_back(s.data.link_state);
      }
      // A sample still unread when its writer unregisters carries the new instance state itself:
      // the reader (keep-last 1) then makes no separate invalid sample for the unregistration.
      if (s.info.instance_state == DDS_IST_ALIVE) gone.erase(s.data.device_id);
      else gone.insert(s.data.device_id);
      instance_state[s.data.device_id] = s.info.instance_state;
    }
    for (auto& s : info_.take()) {
      if (s.info.valid_data) info[s.data.device_id] = s.data;
    }
  }
  bool streaming(const std::string& id) {
    poll();
    auto it = status.find(id);
    return it != status.end() && it->second.link_state == compass_msg_STREAMING;
  }

  std::map<std::string, std::vector<Received>> imus;
  std::map<std::string, std::vector<compass_msg_Attitude>> host, device;
  std::map<std::string, compass_msg_DeviceStatus> status;
  std::map<std::string, std::vector<compass_msg_LinkState>> states;
  std::map<std::string, compass_msg_DeviceInfo> info;
  std::set<std::string> gone;
  std::map<std::string, dds_instance_state_t> instance_state;  // of the device_status instance

  // For a test's further readers and writers on the same participant.
  const bridge::BridgeDomain& domain() const { return domain_; }

 private:
  bridge::BridgeDomain domain_;
  dds::Reader<compass_msg_RawImu> imu_;
  dds::Reader<compass_msg_Attitude> attitude_;
  dds::Reader<compass_msg_DeviceStatus> status_;
  dds::Reader<compass_msg_DeviceInfo> info_;
};

}  // namespace compass::test
