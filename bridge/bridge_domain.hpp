// One DDS participant per process and the topics on it: the own topics (created up front) and the
// ROS 2 twins (created on first use, one set per namespace). DevicePublisher objects and clients
// create their writers and readers against it.
#pragma once

#include "bridge/dds/participant.hpp"
#include "bridge/dds/qos.hpp"
#include "bridge/dds/topic.hpp"
#include "bridge/dds/writer.hpp"

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace compass::bridge {

struct BridgeDomainSettings {
  dds_domainid_t domain_id = DDS_DOMAIN_DEFAULT;  // DDS_DOMAIN_DEFAULT: the id in the Cyclone config (0)
  // Cyclone configuration (a file:// URI or inline XML) for this domain; empty: $CYCLONEDDS_URI.
  std::string cyclone_config;
  // With cyclone_config (a domain of its own): writes wait in their writer until flush()
  // (Cyclone's WriteBatch, added to the configuration), so the samples of many devices written in
  // one burst of work leave in one packet per writer instead of one each. Whoever writes must make
  // sure flush() follows (see set_flush_scheduler); DevicePublisher notes its writes.
  bool batch_writes = false;
};

class BridgeDomain {
 public:
  explicit BridgeDomain(const BridgeDomainSettings& settings = {});
  BridgeDomain(const BridgeDomain&) = delete;
  BridgeDomain& operator=(const BridgeDomain&) = delete;

  const dds::Participant& participant() const { return participant_; }

  // The writer of `topic` with `qos` that every DevicePublisher of this domain shares (`qos_key`
  // names the QoS: devices with the same rates share one writer). Shared writers put the samples
  // of all devices into one history and, with batch_writes, into one packet. Alive while a
  // publisher holds it.
  template <class T>
  std::shared_ptr<dds::Writer<T>> shared_writer(const dds::Topic<T>& topic, const dds::Qos& qos,
                                                const std::string& qos_key) {
    std::lock_guard lock(writers_mutex_);
    auto& slot = writers_[topic.name() + "|" + qos_key];
    if (auto w = std::static_pointer_cast<dds::Writer<T>>(slot.lock())) return w;
    auto w = std::make_shared<dds::Writer<T>>(participant_, topic, qos);
    slot = w;
    return w;
  }

  // Batched writes: a writer was written to. The first note after a flush calls the flush
  // scheduler (or, without one, flushes at once). No-op without batch_writes.
  void note_write(dds_entity_t writer);
  // Sends what the noted writers hold.
  void flush();
  // How flush() gets called soon after a burst of writes, e.g. posted to the event loop that
  // does the writing, so every write of the burst goes first.
  void set_flush_scheduler(std::function<void()> schedule) { schedule_flush_ = std::move(schedule); }
  bool batch_writes() const { return batch_writes_; }

  const dds::Topic<compass_msg_Attitude>& attitude() const { return attitude_; }
  const dds::Topic<compass_msg_RawImu>& raw_imu() const { return raw_imu_; }
  const dds::Topic<compass_msg_RawMag>& raw_mag() const { return raw_mag_; }
  const dds::Topic<compass_msg_Environment>& environment() const { return environment_; }
  const dds::Topic<compass_msg_DeviceInfo>& device_info() const { return device_info_; }
  const dds::Topic<compass_msg_DeviceStatus>& device_status() const { return device_status_; }
  const dds::Topic<compass_msg_Calibration>& calibration() const { return calibration_; }
  const dds::Topic<compass_msg_CommandRequest>& command_request() const { return command_request_; }
  const dds::Topic<compass_msg_CommandReply>& command_reply() const { return command_reply_; }

  // The ROS 2 twin topics of one namespace, created on first request. Thread-safe.
  struct Ros2Topics {
    dds::Topic<sensor_msgs_msg_dds__Imu_> imu;
    dds::Topic<sensor_msgs_msg_dds__MagneticField_> mag;
    dds::Topic<sensor_msgs_msg_dds__FluidPressure_> pressure;
    dds::Topic<sensor_msgs_msg_dds__Temperature_> temperature;
  };
  const Ros2Topics& ros2_topics(const std::string& ns);
  // rt/diagnostics, made on first use (only devices with a ROS 2 namespace publish there).
  const dds::Topic<diagnostic_msgs_msg_dds__DiagnosticArray_>& ros2_diagnostics();

 private:
  // Member order is construction order: the domain (when configured explicitly) first.
  dds::Entity domain_;
  dds::Participant participant_;
  dds::Topic<compass_msg_Attitude> attitude_;
  dds::Topic<compass_msg_RawImu> raw_imu_;
  dds::Topic<compass_msg_RawMag> raw_mag_;
  dds::Topic<compass_msg_Environment> environment_;
  dds::Topic<compass_msg_DeviceInfo> device_info_;
  dds::Topic<compass_msg_DeviceStatus> device_status_;
  dds::Topic<compass_msg_Calibration> calibration_;
  dds::Topic<compass_msg_CommandRequest> command_request_;
  dds::Topic<compass_msg_CommandReply> command_reply_;
  bool batch_writes_ = false;
  std::function<void()> schedule_flush_;
  std::vector<dds_entity_t> unflushed_;  // noted since the last flush
  std::mutex writers_mutex_;
  std::map<std::string, std::weak_ptr<void>> writers_;  // shared_writer(), by topic and QoS key
  std::mutex ros2_mutex_;
  std::map<std::string, std::unique_ptr<Ros2Topics>> ros2_;
  std::unique_ptr<dds::Topic<diagnostic_msgs_msg_dds__DiagnosticArray_>> ros2_diagnostics_;
};

}  // namespace compass::bridge
