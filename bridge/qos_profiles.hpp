// The QoS of every topic, in one place. Per topic:
//
// | topic                              | writer                                                  | reader          |
// |------------------------------------|---------------------------------------------------------|-----------------|
// | attitude, raw_imu, raw_mag,        | reliable, max_blocking_time 0, keep-last 8, volatile,   | reliable,       |
// |   environment (telemetry)          | deadline = 3 periods + 20 ms at the configured rate,    | keep-last 8     |
// |                                    | liveliness AUTOMATIC (lease kLivelinessLease)           |                 |
// | device_info, device_status,        | reliable, max_blocking_time 0, TRANSIENT_LOCAL,         | reliable,       |
// |   calibration (state)              | keep-last 1, liveliness AUTOMATIC                       | TRANSIENT_LOCAL,|
// |                                    |                                                         | keep-last 1     |
// | command_request, command_reply     | reliable (100 ms blocking), volatile, keep-last 16      | same            |
// | ROS 2 twins rt/<ns>/...            | reliable, max_blocking_time 0, volatile, keep-last 10   | (ROS defaults)  |
//
// max_blocking_time 0: a stuck subscriber never blocks an Asio thread; a write that would have to
// wait fails with DDS_RETCODE_TIMEOUT and is counted (dds::WriterCounters::timed_out).
// Keep-last 1 with TRANSIENT_LOCAL: a late subscriber gets the newest state of every device at once.
// Liveliness: when a daemon dies or stays paused past the lease, its writers lose liveliness and
// their instances become NOT_ALIVE_NO_WRITERS (the device may be fine, its daemon is not); a pause
// shorter than the lease changes nothing. A clean stop or a removed device disposes every instance
// and then unregisters it (DevicePublisher::unregister_all): NOT_ALIVE_DISPOSED, gone on purpose.
// Writers do not autodispose: Cyclone applies autodispose to the unregistration it implies when a
// writer is lost, which would make a crashed daemon look like removed devices.
#pragma once

#include "bridge/dds/qos.hpp"

#include <chrono>

namespace compass::bridge::qos_profiles {

inline constexpr int kTelemetryDepth = 8;
inline constexpr int kCommandDepth = 16;
inline constexpr int kRos2Depth = 10;  // the ROS 2 default profile's depth
inline constexpr std::chrono::milliseconds kLivelinessLease{3000};
inline constexpr std::chrono::milliseconds kDeadlineSlack{20};  // serial and USB batching jitter
inline constexpr std::chrono::milliseconds kCommandBlocking{100};

// 3 periods + kDeadlineSlack; nanoseconds::max() (no deadline) for rate_hz <= 0.
std::chrono::nanoseconds deadline_for_rate(double rate_hz);

dds::Qos telemetry_writer(double rate_hz);
dds::Qos telemetry_reader();
dds::Qos state_writer();
dds::Qos state_reader();
dds::Qos command_writer();
dds::Qos command_reader();
dds::Qos ros2_writer();
dds::Qos ros2_reader();
// USER_DATA "enclave=/;": what ROS 2 participants carry (ros2 node list / security enclaves).
dds::Qos participant();

inline constexpr const char* kRos2UserData = "enclave=/;";

}  // namespace compass::bridge::qos_profiles
