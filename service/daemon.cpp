// The daemon's lifecycle, reload, commands and duplicate detection.
#include "service/daemon.hpp"

#include <spdlog/spdlog.h>
#include <time.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <thread>

#include "bridge/command_mapping.hpp"
#include "bridge/qos_profiles.hpp"
#include "core/estimator.hpp"

namespace compass::service {

namespace asio = boost::asio;
namespace qp = bridge::qos_profiles;

const char* linger_fragment() {
  // A deleted writer waits for its readers' acks up to WriterLingerDuration (1 s by default), one
  // writer after the other: a single stopped subscriber would stretch a clean stop to seconds
  // per writer. The instances are unregistered before, so 50 ms is plenty for live readers.
  return "<Internal><WriterLingerDuration>50 ms</WriterLingerDuration></Internal>";
}

namespace {

template <std::size_t N>
void copy_string(char (&dst)[N], const std::string& src) {
  const std::size_t n = std::min(src.size(), N - 1);
  std::memcpy(dst, src.data(), n);
  dst[n] = '\0';
}

std::uint16_t centi_hz(double hz) {
  return static_cast<std::uint16_t>(std::clamp(std::lround(hz * 100.0), 0L, 65535L));
}

const char* outcome_text(CommandOutcome o) {
  switch (o) {
    case CommandOutcome::kAck: return "ACK";
    case CommandOutcome::kNack: return "NACK";
    case CommandOutcome::kTimeout: return "no answer from the device";
    case CommandOutcome::kLinkDown: return "the link to the device is down";
  }
  return "?";
}

std::string utc_stamp() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%dT%H%M%SZ", &tm);
  return buf;
}
}  // namespace

Daemon::Daemon(asio::io_context& io, Config config, DaemonOptions options)
    : io_(io), config_(std::move(config)), options_(std::move(options)), signals_(io), status_timer_(io),
      watchdog_(io, notifier_) {
  if (options_.hostname.empty()) options_.hostname = local_hostname();
  publisher_id_ = options_.hostname + ":" + std::to_string(getpid());
}

Daemon::~Daemon() { stop(); }

bool Daemon::start() {
  try {
    bridge::BridgeDomainSettings ds;
    ds.domain_id = static_cast<dds_domainid_t>(config_.dds.domain);
    // An explicit profile gets the process its own domain; otherwise the participant reads
    // $CYCLONEDDS_URI (main() adds the linger bound there, see linger_fragment()).
    const std::string base = !config_.dds.profile_uri.empty() ? config_.dds.profile_uri : options_.cyclone_uri;
    if (!base.empty()) ds.cyclone_config = base + "," + linger_fragment();
    domain_ = std::make_unique<bridge::BridgeDomain>(ds);
    command_reader_ = std::make_unique<dds::Reader<compass_msg_CommandRequest>>(
        domain_->participant(), domain_->command_request(), qp::command_reader());
    command_writer_ = std::make_unique<dds::Writer<compass_msg_CommandReply>>(
        domain_->participant(), domain_->command_reply(), qp::command_writer());
    command_listener_ = std::make_unique<dds::AsioReaderListener>(command_reader_->handle(), io_.get_executor(),
                                                                  [this] { on_command_requests(); });
    // Deeper than the state readers' keep-last 1: two daemons writing one device_id write one
    // instance, and the other daemon's sample must not be replaced by ours before we look.
    dds::Qos info_qos = qp::state_reader();
    info_qos.keep_last(16);
    info_reader_ = std::make_unique<dds::Reader<compass_msg_DeviceInfo>>(domain_->participant(),
                                                                         domain_->device_info(), info_qos);
    info_listener_ = std::make_unique<dds::AsioReaderListener>(info_reader_->handle(), io_.get_executor(),
                                                               [this] { on_device_infos(); });
  } catch (const std::exception& e) {
    spdlog::critical("DDS cannot start: {}", e.what());
    return false;
  }
  for (const auto& d : config_.devices) start_device(d);
  for (const auto& d : extra_devices_) start_device(d);
  start_hotplug();
  if (options_.handle_signals) arm_signals();
  arm_status_timer();
  const bool watchdog = watchdog_.start();
  notifier_.ready(status_text());
  spdlog::info("compassd ready: {} device(s), commands {}, publisher {}{}", devices_.size(),
               config_.commands_enabled ? "enabled" : "disabled", publisher_id_,
               watchdog ? ", watchdog every " + std::to_string(watchdog_.interval().count() / 2000) + " ms" : "");
  return true;
}

void Daemon::stop() {
  if (stopped_) return;
  stopped_ = true;
  notifier_.stopping();
  watchdog_.stop();
  status_timer_.cancel();
  boost::system::error_code ec;
  signals_.cancel(ec);
  command_listener_.reset();
  info_listener_.reset();
  hotplug_.reset();
  for (auto& [name, dev] : devices_) {
    dev.session->stop();
    dev.pipeline->unregister_all();
  }
  // The unregistrations are on their way; give retransmissions to live readers a moment before the
  // writers go (their linger is bounded at 50 ms so a stopped reader cannot hold us up).
  if (!devices_.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(200));
  devices_.clear();
  command_reader_.reset();
  command_writer_.reset();
  info_reader_.reset();
  domain_.reset();
  spdlog::info("compassd stopped");
}

void Daemon::add_extra_device(const DeviceConfig& device) {
  // compass-sim announces a device again after each simulated replug: same port, nothing to do
  // (the session reopens by itself); a new port replaces the device.
  for (auto& known : extra_devices_) {
    if (known.name != device.name) continue;
    if (known.port == device.port) {
      spdlog::debug("device {} announced again on {}", device.name, device.port);
      return;
    }
    spdlog::info("device {} moved from {} to {}", device.name, known.port, device.port);
    known = device;
    if (domain_ && !stopped_) {
      stop_device(device.name);
      start_device(device);
    }
    return;
  }
  extra_devices_.push_back(device);
  if (domain_ && !stopped_) start_device(device);
}

std::string Daemon::capture_path(const DeviceConfig& d) const {
  if (!d.capture) return {};
  std::error_code ec;
  std::filesystem::create_directories(config_.capture_dir, ec);
  return config_.capture_dir + "/" + d.name + "-" + utc_stamp() + ".ccap";
}

void Daemon::start_device(const DeviceConfig& config) {
  if (devices_.count(config.name)) {
    spdlog::error("device {}: a device of that name is already running; the new one is ignored", config.name);
    return;
  }
  PipelineSettings ps;
  ps.device = config;
  ps.location = config_.location;
  ps.cross_check = config_.cross_check;
  ps.hostname = options_.hostname;
  ps.publisher = publisher_id_;
  ps.commands_accepted = config_.commands_enabled;
  Device dev;
  try {
    dev.pipeline = std::make_unique<DevicePipeline>(*domain_, ps);
  } catch (const std::exception& e) {
    spdlog::error("device {}: cannot create its DDS writers: {}", config.name, e.what());
    return;
  }
  SessionSettings ss;
  ss.device = config;
  ss.capture_path = capture_path(config);
  dev.session = DeviceSession::create(io_, ss, *dev.pipeline);
  dev.pipeline->attach(dev.session);
  if (config.nmea.enabled) {
    dev.nmea = std::make_unique<NmeaOutput>(io_, config.name, config.nmea);
    dev.pipeline->set_attitude_observer([nmea = dev.nmea.get()](const compass_msg_Attitude& a) { nmea->on_attitude(a); });
  }
  spdlog::info("device {} ({}) on {}{}", config.name, config.device_id, config.port,
               ss.capture_path.empty() ? "" : ", capturing to " + ss.capture_path);
  dev.session->start();
  devices_.emplace(config.name, std::move(dev));
}

void Daemon::stop_device(const std::string& name) {
  auto it = devices_.find(name);
  if (it == devices_.end()) return;
  it->second.session->stop();
  it->second.pipeline->unregister_all();
  devices_.erase(it);
  spdlog::info("device {} removed", name);
}

void Daemon::apply(const Config& next) {
  if (next.dds.domain != config_.dds.domain || next.dds.profile_uri != config_.dds.profile_uri) {
    spdlog::warn("reload: [dds] changes take effect only after a restart");
  }
  std::map<std::string, const DeviceConfig*> wanted;
  for (const auto& d : next.devices) wanted[d.name] = &d;
  for (const auto& d : extra_devices_) wanted.emplace(d.name, &d);
  for (const auto& d : hotplug_devices_) wanted.emplace(d.name, &d);
  const bool shared_changed = next.location.kind != config_.location.kind ||
                              next.location.latitude_deg != config_.location.latitude_deg ||
                              next.location.longitude_deg != config_.location.longitude_deg ||
                              next.location.declination_deg != config_.location.declination_deg ||
                              next.cross_check.threshold_deg != config_.cross_check.threshold_deg ||
                              next.cross_check.hold_s != config_.cross_check.hold_s ||
                              next.commands_enabled != config_.commands_enabled;
  std::vector<std::string> to_stop;
  for (const auto& [name, dev] : devices_) {
    auto w = wanted.find(name);
    if (w == wanted.end() || !(*w->second == dev.session->config()) || shared_changed) to_stop.push_back(name);
  }
  const std::string dds_profile = config_.dds.profile_uri;
  const std::uint32_t dds_domain = config_.dds.domain;
  config_ = next;
  config_.dds.profile_uri = dds_profile;  // the participant keeps its domain
  config_.dds.domain = dds_domain;
  for (const auto& name : to_stop) stop_device(name);
  for (const auto& [name, d] : wanted) {
    if (!devices_.count(name)) start_device(*d);
  }
  if (next.hotplug.enabled != (hotplug_ != nullptr) || (hotplug_ && next.hotplug.directory != hotplug_->directory())) {
    spdlog::warn("reload: [hotplug] changes take effect only after a restart");
  }
  apply_hotplug();  // configured devices may now take (or leave) a hot-plugged compass
  if (spdlog::get_level() != spdlog::level::from_str(config_.logging.level)) {
    spdlog::set_level(spdlog::level::from_str(config_.logging.level));
  }
}

void Daemon::reload() {
  notifier_.reloading();
  ++reloads_;
  if (options_.config_path.empty()) {
    spdlog::info("reload: no configuration file (nothing to reread)");
    notifier_.reloaded(status_text());
    return;
  }
  const ConfigResult r = load_config_file(options_.config_path, options_.hostname);
  if (!r.config) {
    for (const auto& e : r.errors) spdlog::error("reload: {}", e);
    spdlog::error("reload: {} error(s); the running configuration stays in force", r.errors.size());
    notifier_.reloaded("reload failed (" + std::to_string(r.errors.size()) + " errors); " + status_text());
    return;
  }
  spdlog::info("reload: {}", options_.config_path);
  apply(*r.config);
  notifier_.reloaded(status_text());
}

void Daemon::arm_signals() {
  signals_.add(SIGHUP);
  signals_.add(SIGTERM);
  signals_.add(SIGINT);
  signals_.async_wait([this](const boost::system::error_code& ec, int signo) { on_signal(ec, signo); });
}

void Daemon::on_signal(const boost::system::error_code& ec, int signo) {
  if (ec || stopped_) return;
  if (signo == SIGHUP) {
    reload();
    signals_.async_wait([this](const boost::system::error_code& e, int s) { on_signal(e, s); });
    return;
  }
  spdlog::info("signal {}: stopping", signo == SIGTERM ? "SIGTERM" : "SIGINT");
  stop();
  io_.stop();
}

void Daemon::arm_status_timer() {
  status_timer_.expires_after(std::chrono::seconds(1));
  status_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (ec || stopped_) return;
    on_status_tick();
    arm_status_timer();
  });
}

void Daemon::on_status_tick() {
  on_device_infos();  // also catches history that arrived before the listener was attached
  for (auto& [name, dev] : devices_) dev.pipeline->publish_status();
  const std::string text = status_text();
  if (text != last_status_text_) {
    notifier_.status(text);
    last_status_text_ = text;
  }
}

std::string Daemon::status_text() const {
  std::map<std::string, int> by_state;
  for (const auto& [name, dev] : devices_) ++by_state[link_state_name(dev.session->state())];
  std::string text = std::to_string(devices_.size()) + " device(s)";
  for (const auto& [state, n] : by_state) text += ", " + std::to_string(n) + " " + state;
  return text;
}

const DevicePipeline* Daemon::device(const std::string& name) const {
  auto it = devices_.find(name);
  return it == devices_.end() ? nullptr : it->second.pipeline.get();
}

Daemon::Device* Daemon::find_device(const std::string& id_or_name) {
  if (auto it = devices_.find(id_or_name); it != devices_.end()) return &it->second;
  for (auto& [name, dev] : devices_) {
    if (dev.session->device_id() == id_or_name) return &dev;
  }
  return nullptr;
}

// Another daemon publishing DeviceInfo under one of our device_ids: reported, never merged.
void Daemon::on_device_infos() {
  if (!info_reader_) return;
  info_reader_->take_each([&](const compass_msg_DeviceInfo& info, const dds_sample_info_t& si) {
    if (!si.valid_data) return;
    if (publisher_id_ == info.publisher) return;
    for (auto& [name, dev] : devices_) {
      if (dev.session->device_id() != info.device_id) continue;
      if (!dev.pipeline->duplicate()) {
        spdlog::error("device {}: device_id {} is also published by {} (port {}); set a unique device_id in the "
                      "configuration",
                      name, info.device_id, info.publisher, info.port);
      }
      dev.pipeline->set_duplicate(true);
      dev.pipeline->publish_status();
    }
  });
}

void Daemon::answer(const compass_msg_CommandRequest& request, const std::string& device_id,
                    compass_msg_CommandResult result, std::uint8_t device_code, const std::string& message) {
  if (!command_writer_) return;
  compass_msg_CommandReply reply{};
  copy_string(reply.device_id, device_id);
  std::memcpy(reply.client_id, request.client_id, sizeof reply.client_id);
  reply.client_id[sizeof reply.client_id - 1] = '\0';
  reply.request_id = request.request_id;
  reply.kind = request.kind;
  reply.result = result;
  reply.device_code = device_code;
  copy_string(reply.message, message);
  (void)command_writer_->write(reply);
}

void Daemon::on_command_requests() {
  if (!command_reader_) return;
  std::vector<compass_msg_CommandRequest> requests;
  command_reader_->take_each([&](const compass_msg_CommandRequest& r, const dds_sample_info_t& si) {
    if (si.valid_data) requests.push_back(r);
  });
  for (const auto& req : requests) {
    Device* dev = find_device(req.device_id);
    if (dev == nullptr) continue;  // another daemon's device (or nobody's): not ours to answer
    const std::string device_id = dev->session->device_id();
    if (!config_.commands_enabled) {
      spdlog::warn("command from {} for {} refused: commands are disabled ([commands] enabled = false)", req.client_id,
                   device_id);
      answer(req, device_id, compass_msg_COMMANDS_DISABLED, 0, "commands are disabled in compassd's configuration");
      continue;
    }
    protocol::Message m{};
    std::string invalid;
    switch (req.kind) {
      case compass_msg_GET_INFO: m = protocol::make_message(protocol::GetInfo{}); break;
      case compass_msg_SET_RATES: {
        for (double hz : {req.imu_rate_hz, req.mag_rate_hz, req.attitude_rate_hz, req.environment_rate_hz, req.status_rate_hz}) {
          if (!std::isfinite(hz) || hz < 0.0 || hz > 655.35) invalid = "rates must be 0..655.35 Hz";
        }
        protocol::SetRates sr{};
        sr.rates = {centi_hz(req.imu_rate_hz), centi_hz(req.mag_rate_hz), centi_hz(req.attitude_rate_hz),
                    centi_hz(req.environment_rate_hz), centi_hz(req.status_rate_hz), 5000};
        m = protocol::make_message(sr);
        break;
      }
      case compass_msg_SET_ESTIMATOR: {
        if (req.estimator_id > 2) invalid = "estimator_id must be 0 (none), 1 (thesis) or 2 (ahrs)";
        protocol::SetEstimator se{};
        se.estimator_id = static_cast<core::EstimatorId>(req.estimator_id);
        m = protocol::make_message(se);
        break;
      }
      case compass_msg_CALIBRATION_START: {
        if (req.calibration_kind < 1 || req.calibration_kind > 3) invalid = "calibration_kind must be 1, 2 or 3";
        protocol::StartCalibration sc{};
        sc.kind = static_cast<protocol::CalibrationKind>(req.calibration_kind);
        sc.duration_s = req.calibration_duration_s;
        m = protocol::make_message(sc);
        break;
      }
      case compass_msg_CALIBRATION_STORE: m = protocol::make_message(protocol::SaveParams{}); break;
      case compass_msg_SET_CALIBRATION: {
        std::string why;
        if (auto model = bridge::calibration_from_request(req, &why)) {
          protocol::SetCalibration sc{};
          sc.model = *model;
          m = protocol::make_message(sc);
          // A 1.0 device ignores the 1.1 terms (trailing bytes to it) and applies the diagonal part;
          // its CALIBRATION echo then carries the defaults, so host fusion stays consistent with it.
          const auto& info = dev->session->device_info();
          if (info && info->proto_minor < 1 && !bridge::only_protocol10_terms(*model))
            spdlog::warn("{}: device speaks protocol {}.{}: it will ignore calibration {:08x}'s misalignment, gyro "
                         "matrix and tempcos", device_id, info->proto_major, info->proto_minor, model->calibration_id);
        } else {
          invalid = "calibration model refused: " + why;
        }
        break;
      }
      case compass_msg_REBOOT: m = protocol::make_message(protocol::Reboot{}); break;
      case compass_msg_TIME_SYNC: {
        protocol::TimeSync ts{};
        timespec now{};
        clock_gettime(CLOCK_REALTIME, &now);
        ts.host_time_us = static_cast<std::uint64_t>(now.tv_sec) * 1000000u + static_cast<std::uint64_t>(now.tv_nsec) / 1000u;
        m = protocol::make_message(ts);
        break;
      }
      default: invalid = "unknown command kind " + std::to_string(static_cast<int>(req.kind));
    }
    if (!invalid.empty()) {
      spdlog::warn("command from {} for {} refused: {}", req.client_id, device_id, invalid);
      answer(req, device_id, compass_msg_INVALID_REQUEST, 0, invalid);
      continue;
    }
    spdlog::info("command {} from {} for {}", protocol::message_type_name(m.type()), req.client_id, device_id);
    dev->session->send_command(m, [this, req, device_id](const CommandResult& r) {
      const compass_msg_CommandResult result = r.outcome == CommandOutcome::kAck    ? compass_msg_ACK
                                               : r.outcome == CommandOutcome::kNack ? compass_msg_NACK
                                               : r.outcome == CommandOutcome::kTimeout ? compass_msg_TIMEOUT
                                                                                     : compass_msg_LINK_DOWN;
      const std::uint8_t code = r.outcome == CommandOutcome::kNack ? static_cast<std::uint8_t>(r.device_code) : 0;
      std::string text = outcome_text(r.outcome);
      if (r.outcome == CommandOutcome::kNack) text += " (device result code " + std::to_string(code) + ")";
      answer(req, device_id, result, code, text);
    });
  }
}

}  // namespace compass::service
