// compassd itself: one DDS participant, one session + pipeline per configured device, the command
// topics, duplicate device_id detection, the 1 Hz status publication, SIGHUP reload (devices added,
// removed or changed one by one, the others untouched), SIGTERM clean stop, and sd_notify.
// Everything runs on one io_context thread: no handler blocks, so a device in trouble cannot stall
// another, and the watchdog timer on the same loop stops pinging if the loop ever wedges.
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "bridge/bridge_domain.hpp"
#include "bridge/dds/asio_listener.hpp"
#include "bridge/dds/reader.hpp"
#include "bridge/dds/writer.hpp"
#include "bridge/duplicate_watch.hpp"
#include "service/capped_reader.hpp"
#include "service/command_guard.hpp"
#include "service/command_replies.hpp"
#include "service/config.hpp"
#include "service/device_pipeline.hpp"
#include "service/device_session.hpp"
#include "service/hotplug_watch.hpp"
#include "service/nmea_output.hpp"
#include "service/foreign_writer_watch.hpp"
#include "service/peer_device_names.hpp"
#include "service/systemd_notify.hpp"

namespace compass::service {

// Cyclone configuration fragment compassd appends to its profile (bounded writer linger).
const char* linger_fragment();

struct DaemonOptions {
  std::string config_path;      // reloaded on SIGHUP; empty: nothing to reload from
  std::string cyclone_uri;      // DDS profile (file://...) to use; empty: $CYCLONEDDS_URI
  std::string hostname;
  bool handle_signals = true;
};

class Daemon {
 public:
  Daemon(boost::asio::io_context& io, Config config, DaemonOptions options);
  ~Daemon();

  // Creates the DDS entities and starts every device; false (logged) when DDS cannot start.
  bool start();
  // Clean stop: STOPPING=1, sessions closed, every instance unregistered, the loop released.
  void stop();
  // SIGHUP: reread the configuration file and apply it; errors keep the running configuration.
  void reload();
  // Applies a new configuration: devices removed, added or changed; the others keep streaming.
  void apply(const Config& config);

  // Devices added at run time (compassd --simulate); kept across reloads.
  void add_extra_device(const DeviceConfig& device);

  std::size_t device_count() const { return devices_.size(); }
  const DevicePipeline* device(const std::string& name) const;
  DevicePipeline* device(const std::string& name);
  std::string status_text() const;
  std::uint64_t reloads() const { return reloads_; }
  // Executes commands at all: enabled, and the domain secured or loopback-only or explicitly allowed.
  bool commands_executed() const { return config_.commands_enabled && commands_trusted(); }
  bool commands_trusted() const {
    return domain_secured_ || domain_loopback_only_ || config_.commands_allow_unauthenticated;
  }
  // What peers made the daemon forget to stay bounded, and commands refused for their budget.
  struct PeerCounters {
    std::uint64_t request_instances_forgotten = 0;
    std::uint64_t info_instances_forgotten = 0;
    std::uint64_t reply_instances_unregistered = 0;
    std::uint64_t foreign_instances_forgotten = 0;
    CommandGuardCounters commands;
  };
  PeerCounters peer_counters() const;

 private:
  struct Device {
    std::unique_ptr<NmeaOutput> nmea;  // first: outlives the pipeline that feeds it
    std::unique_ptr<DevicePipeline> pipeline;
    std::shared_ptr<DeviceSession> session;
  };
  void start_device(const DeviceConfig& config);
  void stop_device(const std::string& name);
  void on_signal(const boost::system::error_code& ec, int signo);
  void arm_signals();
  void arm_status_timer();
  void on_status_tick();
  void on_command_requests();
  void on_device_infos();
  void poll_foreign_writers();
  void note_own_devices();  // the device_ids the duplicate watch looks for
  void handle_command(const compass_msg_CommandRequest& req, dds_instance_handle_t writer);
  void store_after_putting_back(Device& dev, const protocol::CalibrationModel& stored,
                                const compass_msg_CommandRequest& req, protocol::Message save,
                                std::function<void(const CommandResult&)> done);
  void assess_exposure(const std::string& cyclone_config);
  void refuse(const compass_msg_CommandRequest& request, const std::string& device_id,
              compass_msg_CommandResult result, const std::string& message);
  void answer(const compass_msg_CommandRequest& request, const std::string& device_id,
              compass_msg_CommandResult result, std::uint8_t device_code, const std::string& message);
  Device* find_device(const std::string& id_or_name);
  std::string capture_path(const DeviceConfig& d) const;
  // Hotplug (daemon_hotplug.cpp): the watch on [hotplug] directory, and the devices it made.
  void start_hotplug();
  void apply_hotplug();

  boost::asio::io_context& io_;
  Config config_;
  DaemonOptions options_;
  std::string publisher_id_;  // "<hostname>:<pid>"
  std::vector<DeviceConfig> extra_devices_;
  std::unique_ptr<HotplugWatch> hotplug_;
  std::vector<DeviceConfig> hotplug_devices_;
  std::unique_ptr<bridge::BridgeDomain> domain_;
  // Bounded against peers inventing keys (see capped_reader.hpp, command_replies.hpp).
  std::unique_ptr<CappedReader<compass_msg_CommandRequest>> command_reader_;
  std::unique_ptr<CommandReplies> command_writer_;
  std::unique_ptr<CappedReader<compass_msg_DeviceInfo>> info_reader_;
  std::unique_ptr<ForeignWriterWatch> foreign_;
  CommandGuard command_guard_;
  PeerDeviceNames peer_names_;
  bridge::DuplicateIdWatch duplicates_{std::string{}};  // fed by info_reader_; own publisher set at construction
  bool domain_secured_ = false;    // the profile has a DDS Security section
  bool domain_loopback_only_ = false;  // every interface in the profile is loopback
  std::map<std::string, Device> devices_;  // by name
  boost::asio::signal_set signals_;
  boost::asio::steady_timer status_timer_;
  SystemdNotifier notifier_;
  Watchdog watchdog_;
  std::string last_status_text_;
  std::uint64_t reloads_ = 0;
  bool stopped_ = false;
};

}  // namespace compass::service
