// Writes one device's samples to DDS: the own topics (instances keyed by device_id, and by source
// for attitude) and, when a ROS 2 namespace is set, the ROS 2 twins. One object per device; the
// own-topic writers are shared by the devices of the domain that have the same rates (so the
// deadlines follow the configured rates, and one burst of many devices' samples fills one packet
// per writer when the domain batches writes), and removing a device (destroying its publisher)
// unregisters exactly its instances. Knows nothing about serial ports; the mapping from
// protocol messages to these samples is SampleMapper's job (bridge/sample_mapper.hpp).
//
// Not thread-safe: call it from the device session's strand. Writes never block (QoS
// max_blocking_time 0) and never throw; failures are counted in counters().
#pragma once

#include "bridge/bridge_domain.hpp"
#include "bridge/dds/writer.hpp"
#include "bridge/ros2_twins.hpp"

#include <memory>
#include <optional>
#include <string>

namespace compass::bridge {

// Configured stream rates, used for the telemetry deadlines (0 = stream off, no deadline).
struct StreamRates {
  double imu_hz = 224.2;
  double mag_hz = 100.0;
  double attitude_hz = 100.0;       // the device's ATTITUDE stream
  double host_attitude_hz = 100.0;  // the daemon's host fusion output
  double environment_hz = 10.0;
};

// The estimate the ROS 2 Imu twin's orientation comes from: that one only, so rt/<ns>/imu/data
// never switches between the device's and the host's with whichever arrived last.
enum class Ros2OrientationSource : uint8_t { kHost, kDevice };

struct DevicePublisherSettings {
  std::string device_id;            // unique on the LAN, "<hostname>/<name>" by default
  std::string ros2_namespace;       // empty: no ROS 2 twins
  StreamRates rates;
  ros2::Ros2Settings ros2;
  // Until that source has an estimate, the Imu's orientation is "not provided" (covariance[0] = -1).
  Ros2OrientationSource ros2_orientation_source = Ros2OrientationSource::kHost;
};

struct PublisherCounters {
  uint64_t samples_written = 0;  // own topics and twins, successful writes
  uint64_t write_timeouts = 0;   // a reader's history was full (max_blocking_time 0)
  uint64_t write_errors = 0;
  dds_return_t last_error = DDS_RETCODE_OK;
};

class DevicePublisher {
 public:
  // Throws dds::Error when a writer cannot be created (a broken DDS set-up, not a device problem).
  DevicePublisher(BridgeDomain& domain, DevicePublisherSettings settings);
  ~DevicePublisher();  // disposes and unregisters every instance this publisher wrote
  DevicePublisher(const DevicePublisher&) = delete;
  DevicePublisher& operator=(const DevicePublisher&) = delete;

  // Each sets device_id to the configured one, writes with source timestamp = host_receive_time_ns
  // (or now when 0), and returns the Cyclone return code of the own-topic write.
  dds_return_t publish(compass_msg_Attitude sample);     // source DEVICE or HOST as set in sample
  dds_return_t publish(compass_msg_RawImu sample);       // + rt/<ns>/imu/data with the newest attitude
  dds_return_t publish(compass_msg_RawMag sample);       // + rt/<ns>/imu/mag
  dds_return_t publish(compass_msg_Environment sample);  // + rt/<ns>/pressure, rt/<ns>/temperature
  dds_return_t publish(compass_msg_DeviceInfo sample);
  dds_return_t publish(compass_msg_DeviceStatus sample);
  dds_return_t publish(compass_msg_Calibration sample);

  // Dispose and unregister all instances now (clean shutdown or device removal): readers see the
  // device removed (NOT_ALIVE_DISPOSED), not lost. The destructor does it too.
  void unregister_all();

  PublisherCounters counters() const;
  const DevicePublisherSettings& settings() const { return settings_; }
  bool ros2_enabled() const { return ros2_ != nullptr; }

  // Readers matched on the own telemetry topics (for tests and status).
  uint32_t matched_readers_raw_imu() const { return raw_imu_->matched_readers(); }

 private:
  struct Ros2Writers;

  template <class T>
  void stamp(T& sample) const;
  template <class T>
  dds_return_t write(dds::Writer<T>& writer, const T& sample, dds::WriterCounters& counters);
  template <class T>
  void note(dds::Writer<T>& writer);

  BridgeDomain& domain_;
  DevicePublisherSettings settings_;
  std::string frame_id_;
  std::shared_ptr<dds::Writer<compass_msg_Attitude>> attitude_;
  std::shared_ptr<dds::Writer<compass_msg_RawImu>> raw_imu_;
  std::shared_ptr<dds::Writer<compass_msg_RawMag>> raw_mag_;
  std::shared_ptr<dds::Writer<compass_msg_Environment>> environment_;
  std::shared_ptr<dds::Writer<compass_msg_DeviceInfo>> device_info_;
  std::shared_ptr<dds::Writer<compass_msg_DeviceStatus>> device_status_;
  std::shared_ptr<dds::Writer<compass_msg_Calibration>> calibration_;
  // This device's share of the shared writers' counts (own topics; the twins count in their writers).
  dds::WriterCounters counted_[7] = {};
  std::unique_ptr<Ros2Writers> ros2_;

  std::optional<compass_msg_Attitude> last_device_attitude_;
  std::optional<compass_msg_Attitude> last_host_attitude_;
  bool wrote_[6] = {};  // which own topics have an instance to unregister (attitude: per source)
  bool wrote_attitude_source_[2] = {};
};

}  // namespace compass::bridge
