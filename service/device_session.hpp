// One device session: the link to one compass, its frame decoder, the handshake (GET_INFO →
// DEVICE_INFO, then the configured rates and estimator), the link state machine, the clock model,
// TIME_SYNC, commands with their ACK/NACK, and the capture file. It knows nothing about DDS: what
// it decodes goes to a SessionSink, so it is tested against a pty with a fake device.
//
// States: OPENING (an open is under way) → HANDSHAKE (open, waiting for DEVICE_INFO) → STREAMING;
// STREAMING → STALE when no stream frame (attitude, raw, environment, status; not replies or
// DEVICE_INFO) arrived for max(1 s, 3 × the slowest period in force: configured, or set by a command),
// back on the next valid frame; any read error (EOF, EIO, ENXIO) → DISCONNECTED at once, then
// OPENING again after the backoff; INCOMPATIBLE when the device speaks another major version.
// Everything runs on the io_context's thread; nothing blocks.
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "bridge/capture/capture.hpp"
#include "bridge/link_decoder.hpp"
#include "protocol/codec.hpp"
#include "protocol/profiles.hpp"
#include "service/clock_model.hpp"
#include "service/config.hpp"
#include "protocol/time_unwrap.hpp"
#include "service/link.hpp"

namespace compass::service {

using capture::CaptureRecordKind;
using capture::CaptureWriter;

enum class LinkState { kOpening, kHandshake, kStreaming, kStale, kDisconnected, kIncompatible };
const char* link_state_name(LinkState state);

// Times of one received frame, as the sink needs them for the sample it publishes.
struct FrameTimes {
  std::uint64_t device_time_us = 0;     // unwrapped device µs
  std::int64_t host_receive_ns = 0;     // CLOCK_REALTIME when the read that completed the frame returned
  std::int64_t sample_time_ns = 0;      // device time through the clock model
  bool seq_gap_before = false;          // frames were lost right before this one
};

class DeviceSession;

class SessionSink {
 public:
  virtual ~SessionSink() = default;
  // A valid message, only once DEVICE_INFO has been seen (so the sink can scale counts to SI).
  virtual void on_message(DeviceSession& session, const protocol::Message& message, const FrameTimes& times) = 0;
  virtual void on_state(DeviceSession& session, LinkState from, LinkState to, const std::string& why) = 0;
};

enum class CommandOutcome { kAck, kNack, kTimeout, kLinkDown };

struct CommandResult {
  CommandOutcome outcome = CommandOutcome::kTimeout;
  protocol::ResultCode device_code = protocol::ResultCode::kOk;  // from the ACK/NACK
  std::uint16_t seq = 0;  // the command frame's seq
};

struct SessionSettings {
  DeviceConfig device;
  std::chrono::milliseconds handshake_retry{1000};  // GET_INFO resent while no DEVICE_INFO came
  std::chrono::milliseconds time_sync_period{2000}; // TIME_SYNC while streaming
  std::chrono::milliseconds command_timeout{1000};  // no ACK/NACK by then → kTimeout
  std::chrono::milliseconds min_stale{1000};        // STALE after max(this, 3 × slowest period)
  std::chrono::milliseconds tick{50};               // state checks (stale, timeouts, syncs)
  std::chrono::milliseconds backoff_initial{100};
  std::chrono::milliseconds backoff_max{2000};
  std::uint16_t info_period_ms = protocol::kInfoPeriodMs;  // pushed with the rates
  std::string capture_path;                         // empty: no capture
};

// Counters that survive reconnects (the decoder's are summed over every connection).
struct SessionCounters {
  protocol::DecoderCounters decoder;  // totals
  std::uint64_t reconnects = 0;       // opens after the first
  std::uint64_t state_changes = 0;
  std::uint64_t messages_before_info = 0;  // valid frames dropped because no DEVICE_INFO yet
  std::uint64_t commands_sent = 0;
  std::uint64_t command_timeouts = 0;
  std::uint64_t time_syncs_sent = 0;
  std::uint64_t time_sync_replies = 0;
  std::uint64_t device_reboots = 0;   // SEQ_RESTART or a new boot counter
};

class DeviceSession : public std::enable_shared_from_this<DeviceSession> {
 public:
  using CommandCallback = std::function<void(const CommandResult&)>;

  static std::shared_ptr<DeviceSession> create(boost::asio::io_context& io, SessionSettings settings,
                                               SessionSink& sink);
  ~DeviceSession();

  void start();
  void stop();  // closes the link; the sink hears nothing more

  // Sends a command frame (any host → device type); `done` gets the device's ACK/NACK, a timeout,
  // or kLinkDown when the link is not up. GET_INFO and TIME_SYNC complete on their replies.
  void send_command(protocol::Message command, CommandCallback done);

  LinkState state() const { return state_; }
  const std::string& name() const { return settings_.device.name; }
  const std::string& device_id() const { return settings_.device.device_id; }
  const DeviceConfig& config() const { return settings_.device; }
  const std::optional<protocol::DeviceInfo>& device_info() const { return info_; }
  SessionCounters counters() const;  // totals incl. the current connection
  ClockState clock() const { return clock_.state(); }
  // The newest link or protocol error: "<UTC time> <kind>: <what>", e.g.
  // "2026-01-05T10:00:01Z crc: CRC-32C mismatch (3 so far)"; time and kind first so the IDL bound
  // never cuts them.
  const std::string& last_error() const { return last_error_; }
  std::chrono::milliseconds stale_timeout() const { return stale_timeout_; }
  // Received bytes over the last second / line capacity (baud / 10), 0..1; 0 on TCP.
  double link_load() const;
  // The link's decoder with its accounting (counters over every connection, reconnects, load).
  const bridge::LinkDecoder& link_decoder() const { return decoder_; }
  const LinkCounters& link_counters() const { return link_->counters(); }

 private:
  DeviceSession(boost::asio::io_context& io, SessionSettings settings, SessionSink& sink);
  void on_opened();
  void on_bytes(std::span<const std::uint8_t> bytes, std::int64_t host_ns);
  void on_closed(const std::string& reason, bool was_open, std::chrono::milliseconds retry_in);
  void on_frame(const protocol::Message& m, std::int64_t host_ns);
  void on_device_info(const protocol::Message& m);
  void on_reply(const protocol::Message& m, std::int64_t host_ns);
  void set_state(LinkState next, const std::string& why);
  void note_error(const char* kind, const std::string& what, std::int64_t realtime_ns);
  void note_decoder_error(std::int64_t host_ns);
  void push_configuration();
  void send_get_info();
  void send_time_sync();
  void arm_tick();
  void tick();
  void fail_pending(CommandOutcome outcome);
  bool write_frame(protocol::Message& m, std::uint16_t* seq_out);
  void capture(CaptureRecordKind kind, std::int64_t host_ns, std::span<const std::uint8_t> data);
  void capture_event(const std::string& text);

  boost::asio::io_context& io_;
  SessionSettings settings_;
  SessionSink* sink_;
  std::shared_ptr<Link> link_;
  boost::asio::steady_timer tick_timer_;
  bridge::LinkDecoder decoder_;  // counters over every connection
  protocol::Encoder encoder_;
  ClockModel clock_;
  protocol::DeviceTimeUnwrapper unwrapper_;
  std::optional<protocol::DeviceInfo> info_;
  LinkState state_ = LinkState::kOpening;
  SessionCounters counters_;
  std::string last_error_;
  std::chrono::milliseconds stale_timeout_{1000};
  std::chrono::steady_clock::time_point last_valid_frame_{};
  // The last frame of a stream the device was asked for (attitude, raw, environment, status):
  // replies and DEVICE_INFO alone do not keep a device STREAMING.
  std::chrono::steady_clock::time_point last_stream_frame_{};
  std::chrono::steady_clock::time_point last_get_info_{};
  std::chrono::steady_clock::time_point last_time_sync_{};
  std::chrono::steady_clock::time_point second_start_{};  // once a second: capture flush, forgotten syncs
  std::uint64_t bad_version_seen_ = 0;
  bool stopped_ = false;
  bool ever_opened_ = false;
  bool announced_ = false;  // the first state has been told to the sink

  struct Pending {
    protocol::MessageType type;
    std::chrono::steady_clock::time_point deadline;
    CommandCallback done;
  };
  std::map<std::uint16_t, Pending> pending_;                  // by command seq
  std::map<std::uint64_t, std::int64_t> time_sync_sent_;      // host_time_us sent → host ns
  CaptureWriter capture_;
};

}  // namespace compass::service
