// What compassd does with one device's decoded messages: map them to SI samples (bridge
// SampleMapper), apply the mounting rotation, run host fusion (bridge/fusion HostFusion) and the
// cross-check, and publish everything (bridge DevicePublisher); plus the DeviceStatus it publishes
// once a second and on every link state change. The session feeds it; it never touches the link.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "bridge/device_publisher.hpp"
#include "bridge/fusion/host_fusion.hpp"
#include "bridge/sample_mapper.hpp"
#include "service/config.hpp"
#include "service/cross_check.hpp"
#include "service/device_session.hpp"
#include "service/mounting.hpp"

namespace compass::service {

struct PipelineSettings {
  DeviceConfig device;
  LocationConfig location;
  CrossCheckConfig cross_check;
  std::string hostname;
  std::string publisher;  // "<hostname>:<pid>"
  bool commands_accepted = false;  // the daemon executes DDS commands for this device
};

struct PipelineCounters {
  std::uint64_t published = 0;          // samples handed to the publisher
  std::uint64_t host_attitudes = 0;     // host fusion outputs published
  std::uint64_t device_texts = 0;       // TEXT diagnostics logged
  std::uint64_t calibrations_refused = 0;
  std::uint64_t statuses = 0;
};

class DevicePipeline : public SessionSink {
 public:
  DevicePipeline(bridge::BridgeDomain& domain, PipelineSettings settings);
  ~DevicePipeline() override;

  void attach(std::shared_ptr<DeviceSession> session) { session_ = std::move(session); }
  // Called with every attitude (HOST and DEVICE) right after it is published; must not block.
  void set_attitude_observer(std::function<void(const compass_msg_Attitude&)> f) { attitude_observer_ = std::move(f); }
  const std::shared_ptr<DeviceSession>& session() const { return session_; }

  void on_message(DeviceSession& session, const protocol::Message& message, const FrameTimes& times) override;
  void on_state(DeviceSession& session, LinkState from, LinkState to, const std::string& why) override;

  // Builds and publishes DeviceStatus now.
  void publish_status();
  compass_msg_DeviceStatus build_status() const;
  void set_duplicate(bool duplicate) { duplicate_ = duplicate; }
  bool duplicate() const { return duplicate_; }
  // Unregisters every instance (clean stop or removal).
  void unregister_all() { publisher_.unregister_all(); }

  const PipelineSettings& settings() const { return settings_; }
  const CrossCheckState& cross_check() const { return cross_check_.state(); }
  const PipelineCounters& counters() const { return counters_; }
  const bridge::SampleMapper& mapper() const { return mapper_; }
  const bridge::DevicePublisher& publisher() const { return publisher_; }

 private:
  void on_imu(compass_msg_RawImu& s, std::int64_t host_ns);
  void on_mag(compass_msg_RawMag& s);
  void on_device_attitude(compass_msg_Attitude& s);
  void on_calibration(const compass_msg_Calibration& s);
  void publish_host_attitude(const compass_msg_RawImu& imu, std::int64_t host_ns);
  void log_new_errors();

  PipelineSettings settings_;
  bridge::SampleMapper mapper_;
  bridge::DevicePublisher publisher_;
  fusion::HostFusion fusion_;
  CrossCheck cross_check_;
  MountingRotation mounting_;
  std::shared_ptr<DeviceSession> session_;
  std::function<void(const compass_msg_Attitude&)> attitude_observer_;
  PipelineCounters counters_;
  std::uint64_t last_host_publish_us_ = 0;
  std::uint64_t host_period_us_ = 10'000;
  bool duplicate_ = false;
  protocol::DecoderCounters logged_{};  // counters at the last error log
  std::uint32_t logged_kinds_ = 0;      // error kinds already logged at warning level
  bool retrying_ = false;  // reopen attempts are under way: log them quietly
};

}  // namespace compass::service
