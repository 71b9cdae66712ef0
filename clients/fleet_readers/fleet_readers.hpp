// The readers of every topic that describes a device, as a program that shows the fleet takes
// them: the state topics (status, info, calibration) with the state QoS, the telemetry with a
// queue deep enough for a reader that takes in batches. take_all() takes status first: a device
// whose status instance went away is gone, and its telemetry still queued belongs to instances
// that are no longer alive either.
#pragma once

#include "bridge/bridge_domain.hpp"
#include "bridge/dds/reader.hpp"

#include <array>

namespace compass::fleet {

// Samples are taken in batches or on a loop's own pace, so a telemetry reader holds more than the
// writers' keep-last: the raw IMU at 224 Hz brings 12 per 50 ms, and a burst between two takes
// must not be lost for a chart.
inline constexpr int kTelemetryDepth = 64;
dds::Qos telemetry_reader();

struct FleetReaders {
  explicit FleetReaders(const bridge::BridgeDomain& domain);

  // Every reader, for a waitset or a listener each.
  std::array<dds_entity_t, 7> handles() const;

  // Takes everything every reader holds, calling sink.on_sample(const T&, const dds_sample_info_t&)
  // for each sample (T: the topic's type), status first.
  template <class Sink>
  void take_all(Sink& sink) {
    take(status, sink);
    take(info, sink);
    take(calibration, sink);
    take(attitude, sink);
    take(environment, sink);
    take(imu, sink);
    take(mag, sink);
  }

  template <class T, class Sink>
  static void take(dds::Reader<T>& reader, Sink& sink) {
    reader.take_each([&](const T& s, const dds_sample_info_t& info) { sink.on_sample(s, info); });
  }

  dds::Reader<compass_msg_DeviceStatus> status;
  dds::Reader<compass_msg_DeviceInfo> info;
  dds::Reader<compass_msg_Calibration> calibration;
  dds::Reader<compass_msg_Attitude> attitude;
  dds::Reader<compass_msg_Environment> environment;
  dds::Reader<compass_msg_RawImu> imu;
  dds::Reader<compass_msg_RawMag> mag;
};

}  // namespace compass::fleet
