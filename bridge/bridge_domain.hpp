// One DDS participant per process and the topics on it: the own topics (created up front) and the
// ROS 2 twins (created on first use, one set per namespace). DevicePublisher objects and clients
// create their writers and readers against it.
#pragma once

#include "bridge/dds/participant.hpp"
#include "bridge/dds/topic.hpp"

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

namespace compass::bridge {

struct BridgeDomainSettings {
  dds_domainid_t domain_id = DDS_DOMAIN_DEFAULT;  // DDS_DOMAIN_DEFAULT: the id in the Cyclone config (0)
  // Cyclone configuration (a file:// URI or inline XML) for this domain; empty: $CYCLONEDDS_URI.
  std::string cyclone_config;
};

class BridgeDomain {
 public:
  explicit BridgeDomain(const BridgeDomainSettings& settings = {});
  BridgeDomain(const BridgeDomain&) = delete;
  BridgeDomain& operator=(const BridgeDomain&) = delete;

  const dds::Participant& participant() const { return participant_; }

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
  std::mutex ros2_mutex_;
  std::map<std::string, std::unique_ptr<Ros2Topics>> ros2_;
  std::unique_ptr<dds::Topic<diagnostic_msgs_msg_dds__DiagnosticArray_>> ros2_diagnostics_;
};

}  // namespace compass::bridge
