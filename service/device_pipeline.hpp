// What compassd does with one device's decoded messages: map them to SI samples (bridge
// SampleMapper), apply the mounting rotation, run host fusion (bridge/fusion HostFusion) and the
// cross-check, and publish everything (bridge DevicePublisher); plus the DeviceStatus it publishes
// once a second and on every link state change. The session feeds it; it never touches the link.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bridge/device_publisher.hpp"
#include "bridge/fusion/host_fusion.hpp"
#include "bridge/sample_mapper.hpp"
#include "service/config.hpp"
#include "service/cross_check.hpp"
#include "service/device_session.hpp"
#include "service/in_run_calibration.hpp"
#include "service/mounting.hpp"

namespace compass::service {

struct PipelineSettings {
  DeviceConfig device;
  LocationConfig location;
  CrossCheckConfig cross_check;
  std::string hostname;
  std::string publisher;  // "<hostname>:<pid>"
  bool commands_accepted = false;  // the daemon executes DDS commands for this device
  // in_run_calibration = "device": at most one estimate per this interval goes to the device.
  std::chrono::steady_clock::duration in_run_push_interval = kInRunPushInterval;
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
  // Other writers seen on this device's instances (the daemon's ForeignWriterWatch counts them).
  void set_foreign_writers(std::uint32_t n) { foreign_writers_ = n; }
  // Unregisters every instance (clean stop or removal).
  void unregister_all() { publisher_.unregister_all(); }

  // Host fusion's in-run calibration as the daemon sees it (DeviceStatus, the push to the device).
  fusion::InRunCalibrationStatus in_run_status() const;
  // Replaces where that status comes from (host fusion by default), so a test can drive the
  // daemon's side with estimates of its choosing.
  void set_in_run_status_source(std::function<fusion::InRunCalibrationStatus()> f) { in_run_source_ = std::move(f); }
  // Host fusion starts afresh, in-run learning included (a calibration run was asked for).
  void restart_in_run_calibration(const std::string& why);
  // The stored model, when the device runs a pushed in-run estimate instead: what must be put back
  // before a CALIBRATION_STORE, so the estimate is never stored.
  std::optional<protocol::CalibrationModel> model_to_restore_before_store() const;
  const InRunPushCounters& in_run_push_counters() const { return in_run_push_.counters(); }
  // The stored model host fusion applies under its in-run estimate.
  const fusion::CalibrationModel& host_calibration() const { return fusion_.calibration(); }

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
  void check_in_run_calibration();
  std::vector<std::string> restart_fusion(const fusion::CalibrationModel& model);

  PipelineSettings settings_;
  bridge::SampleMapper mapper_;
  bridge::DevicePublisher publisher_;
  fusion::HostFusionSettings fusion_settings_;  // what a fresh host fusion starts from
  fusion::HostFusion fusion_;
  CrossCheck cross_check_;
  MountingRotation mounting_;
  std::shared_ptr<DeviceSession> session_;
  std::function<void(const compass_msg_Attitude&)> attitude_observer_;
  PipelineCounters counters_;
  std::uint64_t last_host_publish_us_ = 0;
  std::uint64_t host_period_us_ = 10'000;
  bool duplicate_ = false;
  std::uint32_t foreign_writers_ = 0;
  protocol::DecoderCounters logged_{};  // counters at the last error log
  std::uint32_t logged_kinds_ = 0;      // error kinds already logged at warning level
  bool retrying_ = false;  // reopen attempts are under way: log them quietly
  // The in-run calibration: the model the device stores (the last CALIBRATION that was not the echo
  // of a pushed estimate), the state last logged, and the push to the device.
  protocol::CalibrationModel stored_calibration_{};
  bool have_stored_calibration_ = false;
  fusion::InRunCalibrationState logged_in_run_state_ = fusion::InRunCalibrationState::kOff;
  std::function<fusion::InRunCalibrationStatus()> in_run_source_;
  InRunCalibrationPush in_run_push_;
  bool in_run_failure_logged_ = false;  // the first refused push is a warning, later ones debug
  bool unknown_model_logged_ = false;   // a push held back for want of the device's CALIBRATION
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);  // outlived by command callbacks
};

}  // namespace compass::service
