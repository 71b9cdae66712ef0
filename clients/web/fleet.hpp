// What compass-web knows about every device on the domain: the newest sample of each topic, kept
// on the Asio loop (Cyclone's listener threads only post there). Devices appear with their first
// sample and go when their status instance is disposed or loses its writers. For the devices a
// browser watches, the telemetry is also kept decimated to a display rate until the next tick.
#pragma once

#include "bridge/bridge_domain.hpp"
#include "bridge/dds/asio_listener.hpp"
#include "bridge/dds/reader.hpp"
#include "clients/fleet_readers/fleet_readers.hpp"

#include <boost/asio/io_context.hpp>

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace compass::web {

using SteadyTime = std::chrono::steady_clock::time_point;

// Telemetry kept for a watched device between two ticks, at most one sample per stream (and
// attitude source) per series period.
struct SeriesBuffer {
  std::vector<compass_msg_Attitude> attitude;
  std::vector<compass_msg_RawImu> imu;
  std::vector<compass_msg_RawMag> mag;
  std::vector<compass_msg_Environment> env;
  bool empty() const { return attitude.empty() && imu.empty() && mag.empty() && env.empty(); }
};

struct DeviceView {
  std::string device_id;
  std::optional<compass_msg_DeviceStatus> status;
  std::optional<compass_msg_DeviceInfo> info;
  std::optional<compass_msg_Calibration> calibration;
  std::optional<compass_msg_Attitude> host, device;  // newest attitude per source
  std::optional<compass_msg_Environment> env;
  std::optional<compass_msg_RawImu> imu;
  std::optional<compass_msg_RawMag> mag;
  SteadyTime first_seen{};
  SteadyTime last_sample{};  // any telemetry topic
  bool has_sample = false;
  uint64_t state_version = 0;  // bumped on every status, info or calibration sample

  // Decimation: the newest device time emitted per stream (attitude: per source).
  uint64_t series_last_us[5] = {0, 0, 0, 0, 0};
  SeriesBuffer series;
};

struct FleetSettings {
  double series_rate_hz = 50;  // per stream, for watched devices
  std::chrono::seconds forget_after{10};  // a device with no status and no sample for this long goes
};

class Fleet {
 public:
  Fleet(bridge::BridgeDomain& domain, boost::asio::io_context& io, FleetSettings settings = {});
  ~Fleet();
  Fleet(const Fleet&) = delete;
  Fleet& operator=(const Fleet&) = delete;

  const std::map<std::string, DeviceView>& devices() const { return devices_; }
  const DeviceView* find(const std::string& id) const;

  // Watch counts: a device's series is buffered while at least one browser watches it.
  void watch(const std::string& id);
  void unwatch(const std::string& id);
  // Hands out and clears the series buffered since the last call, for every watched device.
  std::map<std::string, SeriesBuffer> take_series();

  // Devices removed since the last call (their status went away, or they were forgotten).
  std::vector<std::string> take_gone();
  // Forgets devices that have had no status and no sample for settings.forget_after.
  void expire(SteadyTime now);

 private:
  DeviceView& view(const char* id);
  template <class T, class Place>
  void drain_telemetry(dds::Reader<T>& reader, std::vector<T> SeriesBuffer::*series, Place place);
  void drain_attitude();
  void drain_imu();
  void drain_mag();
  void drain_env();
  template <class T>
  void drain_state(dds::Reader<T>& reader, std::optional<T> DeviceView::*newest);
  void drain_status();
  void drain_info();
  void drain_calibration();
  void remove(const std::string& id);
  bool due(DeviceView& v, int stream, uint64_t device_time_us);

  bridge::BridgeDomain& domain_;
  FleetSettings settings_;
  fleet::FleetReaders readers_;
  std::map<std::string, DeviceView> devices_;
  std::map<std::string, int> watched_;
  std::vector<std::string> gone_;
  std::vector<std::unique_ptr<dds::AsioReaderListener>> listeners_;  // last: removed first
};

}  // namespace compass::web
