// The device session's state machine, handshake, commands and clock bookkeeping.
#include "service/device_session.hpp"

#include <spdlog/spdlog.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include "bridge/rate_units.hpp"
#include "bridge/realtime_clock.hpp"
#include "core/estimator.hpp"

namespace compass::service {

namespace asio = boost::asio;
using protocol::Message;
using protocol::MessageType;
using Clock = std::chrono::steady_clock;
using bridge::centi_hz;
using bridge::realtime_ns;

const char* link_state_name(LinkState state) {
  switch (state) {
    case LinkState::kOpening: return "OPENING";
    case LinkState::kHandshake: return "HANDSHAKE";
    case LinkState::kStreaming: return "STREAMING";
    case LinkState::kStale: return "STALE";
    case LinkState::kDisconnected: return "DISCONNECTED";
    case LinkState::kIncompatible: return "INCOMPATIBLE";
  }
  return "?";
}

namespace {
std::string utc_time(std::int64_t realtime_ns) {
  const std::time_t t = static_cast<std::time_t>(realtime_ns / 1'000'000'000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

bool same_rates(const protocol::Rates& a, const protocol::Rates& b) {
  return a.imu_rate_chz == b.imu_rate_chz && a.mag_rate_chz == b.mag_rate_chz &&
         a.attitude_rate_chz == b.attitude_rate_chz && a.environment_rate_chz == b.environment_rate_chz &&
         a.status_rate_chz == b.status_rate_chz && a.info_period_ms == b.info_period_ms;
}

std::optional<core::EstimatorId> estimator_id(const std::optional<std::string>& name) {
  if (!name) return std::nullopt;
  if (*name == "thesis") return core::EstimatorId::kThesis;
  if (*name == "ahrs") return core::EstimatorId::kAhrs;
  return core::EstimatorId::kNone;
}

bridge::LinkDecoderSettings decoder_settings(const DeviceConfig& dev) {
  bridge::LinkDecoderSettings s;
  s.baud = dev.port_kind == PortKind::kTcp ? 0 : dev.baud;  // a TCP link has no line to load
  s.load_window_ns = 1'000'000'000;
  return s;
}
}  // namespace

std::shared_ptr<DeviceSession> DeviceSession::create(asio::io_context& io, SessionSettings settings, SessionSink& sink) {
  return std::shared_ptr<DeviceSession>(new DeviceSession(io, std::move(settings), sink));
}

DeviceSession::DeviceSession(asio::io_context& io, SessionSettings settings, SessionSink& sink)
    : io_(io), settings_(std::move(settings)), sink_(&sink), tick_timer_(io), decoder_(decoder_settings(settings_.device)) {
  const auto& dev = settings_.device;
  LinkSettings ls;
  ls.port = dev.port;
  ls.kind = dev.port_kind;
  ls.tcp_host = dev.tcp_host;
  ls.tcp_port = dev.tcp_port;
  ls.baud = dev.baud;
  ls.backoff_initial = settings_.backoff_initial;
  ls.backoff_max = settings_.backoff_max;
  Link::Callbacks cb;
  cb.opening = [this] { set_state(LinkState::kOpening, "opening " + settings_.device.port); };
  cb.opened = [this] { on_opened(); };
  cb.bytes = [this](std::span<const std::uint8_t> b, std::int64_t ns) { on_bytes(b, ns); };
  cb.closed = [this](const std::string& reason, bool was_open, std::chrono::milliseconds retry) {
    on_closed(reason, was_open, retry);
  };
  link_ = Link::create(io, ls, std::move(cb));
  const auto slowest = std::chrono::milliseconds(static_cast<std::int64_t>(std::ceil(3000.0 * dev.rates.slowest_period_s())));
  stale_timeout_ = std::max(settings_.min_stale, slowest);
}

DeviceSession::~DeviceSession() { stop(); }

void DeviceSession::start() {
  if (!settings_.capture_path.empty()) {
    std::string error;
    const std::string header = std::string("{\"device\":\"") + settings_.device.name + "\",\"device_id\":\"" +
                               settings_.device.device_id + "\",\"port\":\"" + settings_.device.port +
                               "\",\"baud\":" + std::to_string(settings_.device.baud) +
                               ",\"start_realtime_ns\":" + std::to_string(realtime_ns()) + "}";
    if (!capture_.open(settings_.capture_path, header, error)) {
      spdlog::error("{}: capture disabled: {}", settings_.device.name, error);
    }
  }
  second_start_ = Clock::now();
  arm_tick();
  link_->start();
}

void DeviceSession::stop() {
  if (stopped_) return;
  stopped_ = true;
  tick_timer_.cancel();
  link_->stop();
  for (auto& [seq, p] : pending_) {
    if (p.done) p.done(CommandResult{CommandOutcome::kLinkDown, protocol::ResultCode::kOk, seq});
  }
  pending_.clear();
  capture_event("stopped");
  capture_.close();
}

SessionCounters DeviceSession::counters() const {
  SessionCounters c = counters_;
  c.decoder = decoder_.counters();
  c.reconnects = decoder_.reconnects();
  return c;
}

double DeviceSession::link_load() const { return decoder_.link_load(realtime_ns()); }

void DeviceSession::set_state(LinkState next, const std::string& why) {
  if ((next == state_ && announced_) || stopped_) return;
  announced_ = true;
  const LinkState from = state_;
  state_ = next;
  ++counters_.state_changes;
  if (next == LinkState::kDisconnected) note_error("link", why, realtime_ns());
  if (next == LinkState::kIncompatible) note_error("protocol", why, realtime_ns());
  capture_event(std::string(link_state_name(next)) + ": " + why);
  sink_->on_state(*this, from, next, why);
}

void DeviceSession::on_opened() {
  if (ever_opened_) decoder_.reconnected();
  ever_opened_ = true;
  bad_version_seen_ = decoder_.counters().bad_version;
  last_valid_frame_ = Clock::now();
  set_state(LinkState::kHandshake, "opened " + settings_.device.port + (link_->low_latency() ? " (low latency)" : ""));
  send_get_info();
}

void DeviceSession::on_closed(const std::string& reason, bool was_open, std::chrono::milliseconds retry_in) {
  if (stopped_) return;
  fail_pending(CommandOutcome::kLinkDown);
  time_sync_sent_.clear();
  if (was_open) {
    decoder_.connection_ended();
    note_decoder_error(realtime_ns());
  }
  set_state(LinkState::kDisconnected,
            (was_open ? "link lost: " : "open failed: ") + reason + "; retry in " + std::to_string(retry_in.count()) + " ms");
}

void DeviceSession::on_bytes(std::span<const std::uint8_t> bytes, std::int64_t host_ns) {
  capture(CaptureRecordKind::kRx, host_ns, bytes);
  decoder_.feed(bytes, host_ns, [&](const Message& m) { on_frame(m, host_ns); });
  note_decoder_error(host_ns);
  const std::uint64_t bad = decoder_.counters().bad_version;
  if (bad > bad_version_seen_) {
    bad_version_seen_ = bad;
    if (state_ == LinkState::kHandshake) {
      set_state(LinkState::kIncompatible, "the device sends frames of another protocol major version (compassd speaks " +
                                              std::to_string(protocol::kProtoMajor) + ")");
    }
  }
}

void DeviceSession::note_error(const char* kind, const std::string& what, std::int64_t realtime_ns) {
  last_error_ = utc_time(realtime_ns) + " " + kind + ": " + what;
}

// The newest damage the decoder counted in this read, so a link that garbles frames for hours
// keeps saying so (with the time of the latest) instead of staying empty.
void DeviceSession::note_decoder_error(std::int64_t host_ns) {
  if (const auto e = decoder_.take_newest_error())
    note_error(e->kind->tag, std::string(e->kind->what) + " (" + std::to_string(e->so_far) + " so far)", host_ns);
}

void DeviceSession::on_frame(const Message& m, std::int64_t host_ns) {
  if (stopped_) return;
  const auto type = m.type();
  if (static_cast<std::uint8_t>(type) >= 0x80) return;  // host → device type echoed back: not ours to take
  last_valid_frame_ = Clock::now();
  const bool stream = type == MessageType::kRawImu || type == MessageType::kRawMag || type == MessageType::kAttitude ||
                      type == MessageType::kEnvironment || type == MessageType::kStatus;
  if (stream) last_stream_frame_ = last_valid_frame_;
  if ((m.header.flags & protocol::kHeaderFlagSeqRestart) != 0 && info_) {
    ++counters_.device_reboots;
    unwrapper_.reset();
    clock_.reset();
  }
  std::uint64_t device_us = 0;
  if (const auto* status = m.get<protocol::Status>()) {
    unwrapper_.anchor(status->uptime_us);
    device_us = status->uptime_us;
  } else {
    device_us = unwrapper_.unwrap(m.header.t_dev_us);
  }
  clock_.on_arrival(device_us, host_ns);
  if (type == MessageType::kDeviceInfo) on_device_info(m);
  if (type == MessageType::kAck || type == MessageType::kNack || type == MessageType::kTimeSyncReply) on_reply(m, host_ns);
  if (state_ == LinkState::kStale && stream) set_state(LinkState::kStreaming, "stream frames again");
  if (!info_ || state_ == LinkState::kIncompatible) {
    ++counters_.messages_before_info;
    return;
  }
  FrameTimes times;
  times.device_time_us = device_us;
  times.host_receive_ns = host_ns;
  times.sample_time_ns = clock_.sample_time_ns(device_us).value_or(host_ns);
  times.seq_gap_before = decoder_.last_frame().seq_gap;
  sink_->on_message(*this, m, times);
}

void DeviceSession::on_device_info(const Message& m) {
  const auto& info = *m.get<protocol::DeviceInfo>();
  if (info.proto_major != protocol::kProtoMajor) {
    set_state(LinkState::kIncompatible, "DEVICE_INFO says protocol " + std::to_string(info.proto_major) + "." +
                                            std::to_string(info.proto_minor) + ", compassd speaks " +
                                            std::to_string(protocol::kProtoMajor));
    return;
  }
  if (info_ && info_->boot_counter != info.boot_counter && (m.header.flags & protocol::kHeaderFlagSeqRestart) == 0) {
    ++counters_.device_reboots;  // rebooted and its first frame was lost
  }
  info_ = info;
  if ((m.header.flags & protocol::kHeaderFlagReply) != 0) {
    for (auto it = pending_.begin(); it != pending_.end(); ++it) {
      if (it->second.type == MessageType::kGetInfo) {
        auto done = std::move(it->second.done);
        const std::uint16_t seq = it->first;
        pending_.erase(it);
        if (done) done(CommandResult{CommandOutcome::kAck, protocol::ResultCode::kOk, seq});
        break;
      }
    }
  }
  if (state_ == LinkState::kHandshake || state_ == LinkState::kIncompatible) {
    last_stream_frame_ = Clock::now();  // the streams get their STALE timeout from now
    push_configuration();
    set_state(LinkState::kStreaming, "DEVICE_INFO: firmware " + std::to_string(info.fw_major) + "." +
                                         std::to_string(info.fw_minor) + "." + std::to_string(info.fw_patch) +
                                         ", protocol " + std::to_string(info.proto_major) + "." +
                                         std::to_string(info.proto_minor));
  }
}

void DeviceSession::push_configuration() {
  const auto& r = settings_.device.rates;
  protocol::SetRates set{};
  set.rates.imu_rate_chz = centi_hz(r.raw_imu_hz);
  set.rates.mag_rate_chz = centi_hz(r.raw_mag_hz);
  set.rates.attitude_rate_chz = centi_hz(r.attitude_hz);
  set.rates.environment_rate_chz = centi_hz(r.environment_hz);
  set.rates.status_rate_chz = centi_hz(r.status_hz);
  set.rates.info_period_ms = settings_.info_period_ms;
  const std::string name = settings_.device.name;
  if (!info_ || !same_rates(info_->rates, set.rates)) {
    send_command(protocol::make_message(set), [name](const CommandResult& res) {
      if (res.outcome != CommandOutcome::kAck) {
        spdlog::warn("{}: SET_RATES not accepted ({}, code {})", name,
                     res.outcome == CommandOutcome::kNack ? "NACK" : "no answer", static_cast<int>(res.device_code));
      }
    });
  }
  const auto est = estimator_id(settings_.device.estimator);
  if (est && (!info_ || info_->estimator_id != *est)) {
    protocol::SetEstimator se{};
    se.estimator_id = *est;
    send_command(protocol::make_message(se), [name](const CommandResult& res) {
      if (res.outcome != CommandOutcome::kAck) spdlog::warn("{}: SET_ESTIMATOR not accepted", name);
    });
  }
}

void DeviceSession::on_reply(const Message& m, std::int64_t host_ns) {
  if (const auto* reply = m.get<protocol::TimeSyncReply>()) {
    const auto it = time_sync_sent_.find(reply->host_time_us);
    if (it != time_sync_sent_.end()) {
      ++counters_.time_sync_replies;
      clock_.on_time_sync(it->second, reply->device_rx_us, reply->device_tx_us, host_ns);
      time_sync_sent_.erase(it);
    }
    for (auto p = pending_.begin(); p != pending_.end(); ++p) {
      if (p->second.type == MessageType::kTimeSync) {
        auto done = std::move(p->second.done);
        const std::uint16_t seq = p->first;
        pending_.erase(p);
        if (done) done(CommandResult{CommandOutcome::kAck, protocol::ResultCode::kOk, seq});
        break;
      }
    }
    return;
  }
  std::uint16_t seq = 0;
  protocol::ResultCode code = protocol::ResultCode::kOk;
  CommandOutcome outcome = CommandOutcome::kAck;
  if (const auto* ack = m.get<protocol::Ack>()) {
    seq = ack->command_seq;
    code = ack->result;
  } else if (const auto* nack = m.get<protocol::Nack>()) {
    seq = nack->command_seq;
    code = nack->result;
    outcome = CommandOutcome::kNack;
  }
  const auto it = pending_.find(seq);
  if (it == pending_.end()) return;  // late or foreign: the timeout already answered
  auto done = std::move(it->second.done);
  pending_.erase(it);
  if (done) done(CommandResult{outcome, code, seq});
}

bool DeviceSession::write_frame(Message& m, std::uint16_t* seq_out) {
  std::vector<std::uint8_t> buf(protocol::kMaxWireSize);
  const std::uint64_t host_us = static_cast<std::uint64_t>(realtime_ns() / 1000);
  const std::size_t n = encoder_.encode_message(&m, static_cast<std::uint32_t>(host_us), 0, buf.data(), buf.size());
  if (n == 0) return false;
  buf.resize(n);
  if (seq_out != nullptr) *seq_out = m.header.seq;
  capture(CaptureRecordKind::kTx, realtime_ns(), buf);
  return link_->write(std::move(buf));
}

void DeviceSession::send_command(Message command, CommandCallback done) {
  if (stopped_ || !link_->is_open() || state_ == LinkState::kOpening || state_ == LinkState::kDisconnected) {
    if (done) done(CommandResult{CommandOutcome::kLinkDown, protocol::ResultCode::kOk, 0});
    return;
  }
  if (const auto* ts = command.get<protocol::TimeSync>()) {
    time_sync_sent_[ts->host_time_us] = realtime_ns();
  }
  std::uint16_t seq = 0;
  if (!write_frame(command, &seq)) {
    if (done) done(CommandResult{CommandOutcome::kLinkDown, protocol::ResultCode::kOk, 0});
    return;
  }
  ++counters_.commands_sent;
  if (const auto* sr = command.get<protocol::SetRates>()) {
    // Once the device accepts new rates, STALE follows the slowest of them.
    const protocol::Rates r = sr->rates;
    done = [this, r, done = std::move(done)](const CommandResult& res) {
      if (res.outcome == CommandOutcome::kAck) {
        double slowest_s = 0.0;
        for (std::uint16_t chz : {r.imu_rate_chz, r.mag_rate_chz, r.attitude_rate_chz, r.environment_rate_chz,
                                  r.status_rate_chz}) {
          if (chz > 0) slowest_s = std::max(slowest_s, 100.0 / chz);
        }
        const auto slowest = std::chrono::milliseconds(static_cast<std::int64_t>(std::ceil(3000.0 * slowest_s)));
        stale_timeout_ = std::max(settings_.min_stale, slowest);
        last_stream_frame_ = Clock::now();
      }
      if (done) done(res);
    };
  }
  pending_[seq] = Pending{command.type(), Clock::now() + settings_.command_timeout, std::move(done)};
}

void DeviceSession::send_get_info() {
  last_get_info_ = Clock::now();
  Message m = protocol::make_message(protocol::GetInfo{});
  write_frame(m, nullptr);
}

void DeviceSession::send_time_sync() {
  last_time_sync_ = Clock::now();
  protocol::TimeSync ts{};
  const std::int64_t now = realtime_ns();
  ts.host_time_us = static_cast<std::uint64_t>(now / 1000);
  time_sync_sent_[ts.host_time_us] = now;
  Message m = protocol::make_message(ts);
  if (write_frame(m, nullptr)) ++counters_.time_syncs_sent;
}

void DeviceSession::fail_pending(CommandOutcome outcome) {
  auto pending = std::move(pending_);
  pending_.clear();
  for (auto& [seq, p] : pending) {
    if (outcome == CommandOutcome::kTimeout) ++counters_.command_timeouts;
    if (p.done) p.done(CommandResult{outcome, protocol::ResultCode::kOk, seq});
  }
}

void DeviceSession::arm_tick() {
  tick_timer_.expires_after(settings_.tick);
  std::weak_ptr<DeviceSession> weak = weak_from_this();
  tick_timer_.async_wait([weak](const boost::system::error_code& ec) {
    if (ec) return;
    if (auto self = weak.lock(); self && !self->stopped_) {
      self->tick();
      self->arm_tick();
    }
  });
}

void DeviceSession::tick() {
  const auto now = Clock::now();
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (now >= it->second.deadline) {
      ++counters_.command_timeouts;
      auto done = std::move(it->second.done);
      const std::uint16_t seq = it->first;
      it = pending_.erase(it);
      if (done) done(CommandResult{CommandOutcome::kTimeout, protocol::ResultCode::kOk, seq});
    } else {
      ++it;
    }
  }
  if (state_ == LinkState::kHandshake && now - last_get_info_ >= settings_.handshake_retry) send_get_info();
  if (state_ == LinkState::kIncompatible && now - last_get_info_ >= 5 * settings_.handshake_retry) send_get_info();
  if (state_ == LinkState::kStreaming && now - last_stream_frame_ >= stale_timeout_) {
    set_state(LinkState::kStale, now - last_valid_frame_ >= stale_timeout_
                                     ? "no valid frame for " + std::to_string(stale_timeout_.count()) + " ms"
                                     : "no frame of the streams asked for (attitude, raw, environment, status) for " +
                                           std::to_string(stale_timeout_.count()) + " ms");
  }
  if (state_ == LinkState::kStreaming && now - last_time_sync_ >= settings_.time_sync_period) send_time_sync();
  if (now - second_start_ >= std::chrono::seconds(1)) {
    second_start_ = now;
    capture_.flush();
    // Replies that never came: forget them after ten periods.
    const std::int64_t horizon = realtime_ns() - 10 * settings_.time_sync_period.count() * 1'000'000;
    for (auto it = time_sync_sent_.begin(); it != time_sync_sent_.end();) {
      it = it->second < horizon ? time_sync_sent_.erase(it) : std::next(it);
    }
  }
}

void DeviceSession::capture(CaptureRecordKind kind, std::int64_t host_ns, std::span<const std::uint8_t> data) {
  if (capture_.is_open()) capture_.write(kind, host_ns, data);
}

void DeviceSession::capture_event(const std::string& text) {
  if (!capture_.is_open()) return;
  capture_.write(CaptureRecordKind::kEvent, realtime_ns(),
                 std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

}  // namespace compass::service
