// DDS topic names: the own topics and the ROS 2 twins (rt/<ns>/..., the ROS 2 topic prefix).
#pragma once

#include <string>

namespace compass::bridge::topic_names {

inline constexpr const char* kAttitude = "compass/attitude";
inline constexpr const char* kRawImu = "compass/raw_imu";
inline constexpr const char* kRawMag = "compass/raw_mag";
inline constexpr const char* kEnvironment = "compass/environment";
inline constexpr const char* kDeviceInfo = "compass/device_info";
inline constexpr const char* kDeviceStatus = "compass/device_status";
inline constexpr const char* kCalibration = "compass/calibration";
inline constexpr const char* kCommandRequest = "compass/command_request";
inline constexpr const char* kCommandReply = "compass/command_reply";

// ROS 2 diagnostics of every device with a namespace (ROS 2's /diagnostics, not namespaced).
inline constexpr const char* kRos2Diagnostics = "rt/diagnostics";

// ns: the device's ROS 2 namespace without leading or trailing '/' ("compass/sim0" or "sim0").
inline std::string ros2_imu(const std::string& ns) { return "rt/" + ns + "/imu/data"; }
inline std::string ros2_mag(const std::string& ns) { return "rt/" + ns + "/imu/mag"; }
inline std::string ros2_pressure(const std::string& ns) { return "rt/" + ns + "/pressure"; }
inline std::string ros2_temperature(const std::string& ns) { return "rt/" + ns + "/temperature"; }

}  // namespace compass::bridge::topic_names
