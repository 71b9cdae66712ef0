// The daemon's lifecycle, reload, commands and duplicate detection.
#include "service/daemon.hpp"

#include <spdlog/spdlog.h>
#include <time.h>
#include <unistd.h>

#include <boost/asio/post.hpp>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <thread>

#include "bridge/command_mapping.hpp"
#include "bridge/fixed_string.hpp"
#include "bridge/qos_profiles.hpp"
#include "bridge/realtime_clock.hpp"
#include "service/dds_profile_check.hpp"
#include "service/log_limiter.hpp"
#include "service/logging.hpp"

namespace compass::service {

namespace asio = boost::asio;
namespace qp = bridge::qos_profiles;
using bridge::copy_string;

const char* linger_fragment() {
  // A deleted writer waits for its readers' acks up to WriterLingerDuration (1 s by default), one
  // writer after the other: a single stopped subscriber would stretch a clean stop to seconds
  // per writer. The instances are unregistered before, so 50 ms is plenty for live readers.
  return "<Internal><WriterLingerDuration>50 ms</WriterLingerDuration></Internal>";
}

namespace {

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
// Requests a sender writes faster than this daemon takes them wait in the reader: a reliable
// reader with no limit holds them all (a flood of 50,000 grew compassd by 50 MB), and a reliable
// reader with a limit makes Cyclone's receive thread retry in a sleep loop, stalling every topic.
// Best effort with a limit drops the excess instead (counted by Cyclone as rejected samples); on a
// working network a legitimate request is not lost, and a client retries one that is.
dds::Qos request_reader_qos() {
  dds::Qos q = qp::command_reader();
  q.best_effort();
  dds_qset_resource_limits(q.get(), 2048, DDS_LENGTH_UNLIMITED, qp::kCommandDepth);
  // The default partition (plain and loopback domains) and every identity's own partition "id.NAME"
  // (secured domains: an operator may write commands only there, so it names the sender).
  const char* partitions[] = {"", "id.*"};
  dds_qset_partition(q.get(), 2, partitions);
  return q;
}
}  // namespace

Daemon::Daemon(asio::io_context& io, Config config, DaemonOptions options)
    : io_(io), config_(std::move(config)), options_(std::move(options)), signals_(io), status_timer_(io),
      watchdog_(io, notifier_) {
  if (options_.hostname.empty()) options_.hostname = local_hostname();
  publisher_id_ = options_.hostname + ":" + std::to_string(getpid());
  duplicates_ = bridge::DuplicateIdWatch(publisher_id_);
}

Daemon::~Daemon() { stop(); }

bool Daemon::start() {
  try {
    bridge::BridgeDomainSettings ds;
    ds.domain_id = static_cast<dds_domainid_t>(config_.dds.domain);
    // An explicit profile gets the process its own domain; otherwise the participant reads
    // $CYCLONEDDS_URI (main() adds the linger bound there, see linger_fragment()).
    std::string base = !config_.dds.profile_uri.empty() ? config_.dds.profile_uri : options_.cyclone_uri;
    if (!config_.dds.security_dir.empty()) base = security_profile_uri(config_.dds.security_dir);
    if (!base.empty()) ds.cyclone_config = base + "," + linger_fragment();
    // The samples of every device written while one batch of ready links is handled leave
    // together: one packet per writer and burst instead of one per sample (the flush is posted,
    // so it runs after the reads that were ready with it).
    ds.batch_writes = true;
    const char* env = std::getenv("CYCLONEDDS_URI");
    assess_exposure(!base.empty() ? base : (env != nullptr ? env : ""));
    domain_ = std::make_unique<bridge::BridgeDomain>(ds);
    domain_->set_flush_scheduler([this] {
      asio::post(io_, [this] {
        if (domain_) domain_->flush();
      });
    });
    // Instance caps: what a peer inventing keys can make this daemon hold (see capped_reader.hpp).
    command_reader_ = std::make_unique<CappedReader<compass_msg_CommandRequest>>(
        domain_->participant(), domain_->command_request(), request_reader_qos(), 1024, io_.get_executor(),
        [this] { on_command_requests(); });
    command_writer_ = std::make_unique<CommandReplies>(*domain_);
    // Deeper than the state readers' keep-last 1: two daemons writing one device_id write one
    // instance, and the other daemon's sample must not be replaced by ours before we look.
    dds::Qos info_qos = qp::state_reader();
    info_qos.keep_last(16);
    info_reader_ = std::make_unique<CappedReader<compass_msg_DeviceInfo>>(
        domain_->participant(), domain_->device_info(), info_qos, 1024, io_.get_executor(),
        [this] { on_device_infos(); });
    foreign_ = std::make_unique<ForeignWriterWatch>(*domain_);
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
               !config_.commands_enabled ? "disabled" : commands_trusted() ? "enabled" : "refused (unsecured LAN domain)",
               publisher_id_,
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
  command_reader_.reset();
  info_reader_.reset();
  foreign_.reset();
  hotplug_.reset();
  for (auto& [name, dev] : devices_) {
    dev.session->stop();
    dev.pipeline->unregister_all();
  }
  // The unregistrations are on their way; give retransmissions to live readers a moment before the
  // writers go (their linger is bounded at 50 ms so a stopped reader cannot hold us up).
  if (!devices_.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(200));
  devices_.clear();
  command_writer_.reset();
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
  ps.commands_accepted = commands_executed();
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
  note_own_devices();
}

void Daemon::stop_device(const std::string& name) {
  auto it = devices_.find(name);
  if (it == devices_.end()) return;
  it->second.session->stop();
  it->second.pipeline->unregister_all();
  devices_.erase(it);
  note_own_devices();
  spdlog::info("device {} removed", name);
}

void Daemon::apply(const Config& next) {
  if (next.dds.domain != config_.dds.domain || next.dds.profile_uri != config_.dds.profile_uri ||
      next.dds.security_dir != config_.dds.security_dir) {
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
                              next.commands_enabled != config_.commands_enabled ||
                              next.commands_allow_unauthenticated != config_.commands_allow_unauthenticated;
  std::vector<std::string> to_stop;
  for (const auto& [name, dev] : devices_) {
    auto w = wanted.find(name);
    if (w == wanted.end() || !(*w->second == dev.session->config()) || shared_changed) to_stop.push_back(name);
  }
  const DdsConfig dds_config = config_.dds;
  config_ = next;
  config_.dds = dds_config;  // the participant keeps its domain
  if (config_.commands_enabled && !domain_secured_ && !domain_loopback_only_ && config_.commands_allow_unauthenticated)
    spdlog::warn("reload: commands.allow_unauthenticated = true: anybody on this unsecured domain may command devices");
  for (const auto& name : to_stop) stop_device(name);
  for (const auto& [name, d] : wanted) {
    if (!devices_.count(name)) start_device(*d);
  }
  if (next.hotplug.enabled != (hotplug_ != nullptr) || (hotplug_ && next.hotplug.directory != hotplug_->directory())) {
    spdlog::warn("reload: [hotplug] changes take effect only after a restart");
  }
  apply_hotplug();  // configured devices may now take (or leave) a hot-plugged compass
  const auto level = parse_log_level(config_.logging.level).value_or(spdlog::level::info);
  if (spdlog::get_level() != level) spdlog::set_level(level);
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
  poll_foreign_writers();
  log_held_back_summary();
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

DevicePipeline* Daemon::device(const std::string& name) {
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

// Another daemon publishing DeviceInfo under one of our device_ids: reported, never merged; the
// report ends when that daemon leaves.
void Daemon::on_device_infos() {
  if (!info_reader_) return;
  const std::int64_t now_ns = bridge::realtime_ns();
  info_reader_->take_each([&](const compass_msg_DeviceInfo& info, const dds_sample_info_t& si) {
    if (!si.valid_data) return;
    if (publisher_id_ == info.publisher) return;
    peer_names_.seen(info.device_name, info.publisher);
    const auto claim = duplicates_.observe(info, si.publication_handle, now_ns);
    if (!claim) return;
    for (const auto& [name, dev] : devices_) {
      if (dev.session->device_id() != claim->device_id) continue;
      spdlog::error("device {}: device_id {} is also published by {} (port {}); set a unique device_id in the "
                    "configuration",
                    name, claim->device_id, claim->other_publisher, claim->other_port);
    }
  });
  duplicates_.forget_unmatched(info_reader_->handle());
  for (auto& [name, dev] : devices_) {
    const bool duplicate = duplicates_.claimed_elsewhere(dev.session->device_id(), now_ns);
    if (duplicate == dev.pipeline->duplicate()) continue;
    if (!duplicate)
      spdlog::info("device {}: device_id {} is no longer published by another daemon", name, dev.session->device_id());
    dev.pipeline->set_duplicate(duplicate);
    dev.pipeline->publish_status();
  }
}

void Daemon::note_own_devices() {
  std::set<std::string> ids;
  for (const auto& [name, dev] : devices_) ids.insert(dev.session->device_id());
  duplicates_.set_own_devices(std::move(ids));
}

// A refusal costs a reply instance and a sample on the wire: a flood of bad requests would make
// this daemon write as much as it receives. Refusals beyond the device's reply budget go
// unanswered (the sender learns nothing it could not learn from the first ones), counted.
void Daemon::refuse(const compass_msg_CommandRequest& request, const std::string& device_id,
                    compass_msg_CommandResult result, const std::string& message) {
  if (!command_guard_.admit_refusal_reply(device_id)) return;
  answer(request, device_id, result, 0, message);
}

void Daemon::answer(const compass_msg_CommandRequest& request, const std::string& device_id,
                    compass_msg_CommandResult result, std::uint8_t device_code, const std::string& message) {
  if (!command_writer_) return;
  compass_msg_CommandReply reply{};
  copy_string(reply.device_id, device_id);
  std::memcpy(reply.client_id, request.client_id, sizeof reply.client_id);
  reply.client_id[sizeof reply.client_id - 1] = '\0';
  reply.request_id = request.request_id;
  std::memcpy(&reply.kind, &request.kind, sizeof reply.kind);  // echoed as sent, known or not
  reply.result = result;
  reply.device_code = device_code;
  copy_string(reply.message, message);
  (void)command_writer_->write(reply);
}

// Another writer on one of our instances: counted in its DeviceStatus and logged once per writer;
// nothing else (a foreign dispose is not ours to undo, nor its samples ours to correct).
void Daemon::poll_foreign_writers() {
  if (!foreign_) return;
  auto own = [this](const std::string& id) {
    for (const auto& [name, dev] : devices_) {
      if (dev.session->device_id() == id) return true;
    }
    return false;
  };
  for (const auto& f : foreign_->poll(own)) {
    limited_log(spdlog::level::warn, "foreign writer",
                "device_id {}: a foreign writer {} on {} (writer {}, participant {}); compassd goes on publishing "
                "its own samples and changes nothing on the other writer's word",
                f.device_id, f.disposed ? "disposed or unregistered the instance" : "published samples", f.topic,
                f.writer_guid.empty() ? "gone" : f.writer_guid, f.participant_guid);
  }
  for (auto& [name, dev] : devices_) dev.pipeline->set_foreign_writers(foreign_->count(dev.session->device_id()));
}

void Daemon::assess_exposure(const std::string& cyclone_config) {
  const DdsExposure e = assess_cyclone_config(cyclone_config);
  domain_secured_ = e.secured;
  domain_loopback_only_ = e.loopback_only;
  for (const auto& u : e.unreadable) spdlog::warn("DDS profile {} cannot be read to check its interfaces", u);
  if (!config_.commands_enabled) return;
  if (e.secured) {
    spdlog::info("commands: DDS Security is on; every accepted command is logged with the identity that sent it");
  } else if (e.loopback_only) {
    spdlog::info("commands: the DDS domain is loopback-only; only programs on this machine can send them");
  } else if (config_.commands_allow_unauthenticated) {
    spdlog::warn("commands: executed on a LAN domain without DDS Security (commands.allow_unauthenticated = true): "
                 "anybody on the network may reboot or reconfigure the devices");
  } else {
    spdlog::warn("commands: refused, the DDS domain reaches the LAN without DDS Security; set [dds] security to a "
                 "compass-pki identity, or commands.allow_unauthenticated = true to accept anybody's");
  }
}

Daemon::PeerCounters Daemon::peer_counters() const {
  PeerCounters c;
  if (command_reader_) c.request_instances_forgotten = command_reader_->forgotten_instances();
  if (info_reader_) c.info_instances_forgotten = info_reader_->forgotten_instances();
  if (command_writer_) c.reply_instances_unregistered = command_writer_->unregistered();
  if (foreign_) c.foreign_instances_forgotten = foreign_->forgotten_instances();
  c.commands = command_guard_.counters();
  return c;
}

void Daemon::on_command_requests() {
  if (!command_reader_) return;
  std::vector<std::pair<compass_msg_CommandRequest, dds_instance_handle_t>> requests;
  const std::uint64_t forgotten = command_reader_->forgotten_instances();
  command_reader_->take_each([&](const compass_msg_CommandRequest& r, const dds_sample_info_t& si) {
    if (si.valid_data) requests.emplace_back(r, si.publication_handle);
  });
  if (command_reader_->forgotten_instances() != forgotten) {
    limited_log(spdlog::level::warn, "request instances forgotten",
                "command requests: {} instances (device_id, client_id) tracked, the reader was renewed to stay "
                "bounded; {} forgotten so far",
                command_reader_->forgotten_instances() - forgotten, command_reader_->forgotten_instances());
  }
  for (const auto& [req, writer] : requests) handle_command(req, writer);
}

void Daemon::handle_command(const compass_msg_CommandRequest& req, dds_instance_handle_t writer) {
  {
    Device* dev = find_device(req.device_id);
    if (dev == nullptr) return;  // another daemon's device (or nobody's): not ours to answer
    const std::string device_id = dev->session->device_id();
    // A name is only unique within one daemon's configuration; a device_id is unique on the LAN.
    if (device_id != req.device_id && peer_names_.taken_elsewhere(req.device_id)) {
      limited_log(spdlog::level::warn, "command ambiguous name",
                  "command from {} for the name {} refused: another daemon has a device of that name",
                  req.client_id, req.device_id);
      refuse(req, device_id, compass_msg_INVALID_REQUEST, "ambiguous name; use the device_id");
      return;
    }
    if (!config_.commands_enabled) {
      limited_log(spdlog::level::warn, "command disabled",
                  "command from {} for {} refused: commands are disabled ([commands] enabled = false)", req.client_id,
                  device_id);
      refuse(req, device_id, compass_msg_COMMANDS_DISABLED, "commands are disabled in compassd's configuration");
      return;
    }
    if (!commands_trusted()) {
      limited_log(spdlog::level::warn, "command unauthenticated",
                  "command from {} for {} refused: the domain reaches the LAN without DDS Security", req.client_id,
                  device_id);
      refuse(req, device_id, compass_msg_COMMANDS_DISABLED,
             "commands need DDS Security on a LAN domain ([dds] security, or commands.allow_unauthenticated)");
      return;
    }
    const CommandVerdict verdict = command_guard_.admit(req.client_id, device_id);
    if (verdict != CommandVerdict::kAccept) {
      const bool by_client = verdict == CommandVerdict::kClientOverBudget;
      const auto& l = command_guard_.limits();
      const std::string why =
          by_client ? fmt::format("rate limited: at most {} commands/s per client (burst {})", l.per_client_hz,
                                  l.per_client_burst)
                    : fmt::format("rate limited: at most {} commands/s per device from all clients (burst {})",
                                  l.per_device_hz, l.per_device_burst);
      limited_log(spdlog::level::warn, by_client ? "command client budget" : "command device budget",
                  "command from {} for {} refused: {}", req.client_id, device_id, why);
      refuse(req, device_id, compass_msg_INVALID_REQUEST, why);
      return;
    }
    // Policy first (rates that would silence the device), then the mapping's own checks.
    std::string invalid;
    if (bridge::command_kind(req) == compass_msg_SET_RATES)
      invalid = rates_refusal(req.imu_rate_hz, req.mag_rate_hz, req.attitude_rate_hz, req.environment_rate_hz,
                              req.status_rate_hz);
    std::string why;
    const auto mapped = bridge::command_message(req, static_cast<std::uint64_t>(bridge::realtime_ns() / 1000), &why);
    if (invalid.empty() && !mapped) invalid = why;
    if (invalid.empty()) {
      if (const auto* sc = mapped->get<protocol::SetCalibration>()) {
        // A 1.0 device ignores the 1.1 terms (trailing bytes to it) and applies the diagonal part;
        // its CALIBRATION echo then carries the defaults, so host fusion stays consistent with it.
        const auto& info = dev->session->device_info();
        if (info && info->proto_minor < 1 && !bridge::only_protocol10_terms(sc->model))
          spdlog::warn("{}: device speaks protocol {}.{}: it will ignore calibration {:08x}'s misalignment, gyro "
                       "matrix and tempcos", device_id, info->proto_major, info->proto_minor, sc->model.calibration_id);
      }
    }
    if (!invalid.empty()) {
      limited_log(spdlog::level::warn, "command invalid", "command from {} for {} refused: {}", req.client_id,
                  device_id, invalid);
      refuse(req, device_id, compass_msg_INVALID_REQUEST, invalid);
      return;
    }
    // Accepted commands are within their budget, so each gets its line: who, what, and (below) the result.
    const std::string sender =
        describe_sender(writer_identity(command_reader_->handle(), writer), req.client_id, domain_secured_);
    const protocol::Message& m = *mapped;
    const std::string what = protocol::message_type_name(m.type());
    spdlog::info("command {} #{} from {} for {}", what, req.request_id, sender, device_id);
    auto done = [this, req, device_id, sender, what](const CommandResult& r) {
      const compass_msg_CommandResult result = r.outcome == CommandOutcome::kAck    ? compass_msg_ACK
                                               : r.outcome == CommandOutcome::kNack ? compass_msg_NACK
                                               : r.outcome == CommandOutcome::kTimeout ? compass_msg_TIMEOUT
                                                                                     : compass_msg_LINK_DOWN;
      const std::uint8_t code = r.outcome == CommandOutcome::kNack ? static_cast<std::uint8_t>(r.device_code) : 0;
      std::string text = outcome_text(r.outcome);
      if (r.outcome == CommandOutcome::kNack) text += " (device result code " + std::to_string(code) + ")";
      spdlog::info("command {} #{} from {} for {}: {}", what, req.request_id, sender, device_id, text);
      answer(req, device_id, result, code, text);
    };
    // A calibration run restarts the in-run learning (the device's fit is the better model; the
    // learning continues on top of it once it arrives).
    if (req.kind == compass_msg_CALIBRATION_START)
      dev->pipeline->restart_in_run_calibration("a calibration run was asked for");
    if (req.kind == compass_msg_CALIBRATION_STORE) {
      if (auto stored = dev->pipeline->model_to_restore_before_store()) {
        store_after_putting_back(*dev, *stored, req, std::move(m), std::move(done));
        return;
      }
    }
    dev->session->send_command(m, std::move(done));
  }
}

// A CALIBRATION_STORE to a device that runs a pushed in-run estimate would store that estimate
// over the stored calibration. The stored model goes back first, and SAVE_PARAMS follows only once
// the device has acknowledged it; otherwise nothing is stored and the requester is told why.
void Daemon::store_after_putting_back(Device& dev, const protocol::CalibrationModel& stored,
                                      const compass_msg_CommandRequest& req, protocol::Message save,
                                      std::function<void(const CommandResult&)> done) {
  const std::string device_id = dev.session->device_id();
  spdlog::info("{}: the device runs an in-run calibration estimate; calibration {:08x} goes back before "
               "CALIBRATION_STORE, so that the estimate is not stored", device_id, stored.calibration_id);
  protocol::SetCalibration sc{};
  sc.model = stored;
  std::weak_ptr<DeviceSession> session = dev.session;
  dev.session->send_command(protocol::make_message(sc), [this, session, req, device_id, save, done,
                                                        id = stored.calibration_id](const CommandResult& r) {
    auto s = session.lock();
    if (r.outcome == CommandOutcome::kAck && s) {
      s->send_command(save, done);
      return;
    }
    const std::string text = std::string("nothing stored: the device did not take its own calibration back first (") +
                             outcome_text(r.outcome) + ")";
    spdlog::warn("{}: CALIBRATION_STORE #{}: {}; calibration {:08x}", device_id, req.request_id, text, id);
    const compass_msg_CommandResult result = r.outcome == CommandOutcome::kNack      ? compass_msg_NACK
                                             : r.outcome == CommandOutcome::kTimeout ? compass_msg_TIMEOUT
                                                                                     : compass_msg_LINK_DOWN;
    answer(req, device_id, result, r.outcome == CommandOutcome::kNack ? static_cast<std::uint8_t>(r.device_code) : 0,
           text);
  });
}

}  // namespace compass::service
