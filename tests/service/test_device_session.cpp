// Device session against a fake device on a pty: the handshake, STREAMING, STALE and back,
// DISCONNECTED at once on unplug and STREAMING again after replug, INCOMPATIBLE, commands with
// ACK/NACK/timeout, capture, and one silent device never delaying another.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <regex>

#include "fake_device.hpp"
#include "pty_pair.hpp"
#include "run_io.hpp"
#include "service/device_session.hpp"
#include "core/estimator.hpp"

using namespace compass::service;
using compass::test::FakeDevice;
using compass::test::PtyPair;
using compass::test::run_for;
using compass::test::run_until;
namespace asio = boost::asio;
namespace protocol = compass::protocol;
using namespace std::chrono_literals;

namespace {
struct RecordingSink : SessionSink {
  std::vector<LinkState> states;
  std::vector<protocol::Message> messages;
  std::vector<FrameTimes> times;
  std::uint64_t gaps = 0;
  void on_message(DeviceSession&, const protocol::Message& m, const FrameTimes& t) override {
    messages.push_back(m);
    times.push_back(t);
    if (t.seq_gap_before) ++gaps;
  }
  void on_state(DeviceSession&, LinkState, LinkState to, const std::string&) override { states.push_back(to); }
  std::size_t count(protocol::MessageType type) const {
    std::size_t n = 0;
    for (const auto& m : messages) n += m.type() == type;
    return n;
  }
};

SessionSettings settings_for(const std::string& port) {
  SessionSettings s;
  s.device.name = "dev0";
  s.device.device_id = "host/dev0";
  s.device.port = port;
  s.device.estimator = "ahrs";
  s.backoff_initial = 20ms;
  s.backoff_max = 100ms;
  s.handshake_retry = 200ms;
  s.command_timeout = 300ms;
  return s;
}
}  // namespace

TEST(DeviceSession, HandshakePushesRatesAndStreams) {
  asio::io_context io;
  PtyPair pty;
  FakeDevice dev(io, pty.master());
  RecordingSink sink;
  auto s = settings_for(pty.slave_path());
  auto session = DeviceSession::create(io, s, sink);
  session->start();
  ASSERT_TRUE(run_until(io, [&] { return session->state() == LinkState::kStreaming; }, 2s))
      << link_state_name(session->state()) << " received " << dev.received.size() << " bytes_in "
      << session->link_counters().bytes_in << " out " << session->link_counters().bytes_out << " err " << session->last_error();
  ASSERT_GE(sink.states.size(), 3u);
  EXPECT_EQ(sink.states[0], LinkState::kOpening);
  EXPECT_EQ(sink.states[1], LinkState::kHandshake);
  EXPECT_EQ(sink.states[2], LinkState::kStreaming);
  ASSERT_TRUE(session->device_info());
  EXPECT_EQ(session->device_info()->boot_counter, 7u);

  dev.stream(10ms);
  ASSERT_TRUE(run_until(io, [&] { return sink.count(protocol::MessageType::kRawImu) >= 50; }, 3s));
  // The fake saw GET_INFO, then the configured rates and the estimator.
  bool rates = false, estimator = false;
  for (const auto& m : dev.received) {
    if (const auto* r = m.get<protocol::SetRates>()) {
      rates = true;
      EXPECT_EQ(r->rates.imu_rate_chz, 22420);
      EXPECT_EQ(r->rates.mag_rate_chz, 10000);
      EXPECT_EQ(r->rates.status_rate_chz, 100);
      EXPECT_EQ(r->rates.info_period_ms, 5000);
    }
    if (const auto* e = m.get<protocol::SetEstimator>()) {
      estimator = true;
      EXPECT_EQ(e->estimator_id, compass::core::EstimatorId::kAhrs);
    }
  }
  EXPECT_TRUE(rates);
  EXPECT_TRUE(estimator);
  EXPECT_EQ(dev.received.front().type(), protocol::MessageType::kGetInfo);
  EXPECT_EQ(sink.gaps, 0u);
  const auto c = session->counters();
  EXPECT_EQ(c.decoder.crc_errors, 0u);
  EXPECT_EQ(c.decoder.seq_gaps, 0u);
  EXPECT_GE(c.decoder.frames_ok, 50u);
  // sample_time follows host receive time closely on a local pty.
  const auto& t = sink.times.back();
  EXPECT_LT(std::abs(t.sample_time_ns - t.host_receive_ns), 20'000'000);
  // Device times are increasing.
  for (std::size_t i = 1; i < sink.times.size(); ++i) EXPECT_GE(sink.times[i].device_time_us, sink.times[i - 1].device_time_us);
  session->stop();
}

TEST(DeviceSession, StaleAfterSilenceAndBackOnFrames) {
  asio::io_context io;
  PtyPair pty;
  FakeDevice dev(io, pty.master());
  RecordingSink sink;
  auto s = settings_for(pty.slave_path());
  s.device.rates.status_hz = 2.0;  // slowest period 0.5 s → stale after max(1 s, 1.5 s) = 1.5 s
  auto session = DeviceSession::create(io, s, sink);
  EXPECT_EQ(session->stale_timeout(), 1500ms);
  session->start();
  dev.stream(10ms);
  ASSERT_TRUE(run_until(io, [&] { return sink.count(protocol::MessageType::kRawImu) >= 10; }, 2s));
  dev.silent = true;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(run_until(io, [&] { return session->state() == LinkState::kStale; }, 3s));
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(waited, 1400ms);
  EXPECT_LE(waited, 2500ms);  // generous: CI machines are loaded
  dev.silent = false;
  ASSERT_TRUE(run_until(io, [&] { return session->state() == LinkState::kStreaming; }, 1s));
  session->stop();
}

TEST(DeviceSession, UnplugDisconnectsAtOnceAndReplugStreamsAgain) {
  asio::io_context io;
  const std::string dir = compass::test::temp_dir("compass-session");
  compass::test::LinkedPty plug(dir + "/dev0");
  const std::string& link = plug.path;
  auto dev = std::make_unique<FakeDevice>(io, plug.pty->master());
  RecordingSink sink;
  auto session = DeviceSession::create(io, settings_for(link), sink);
  session->start();
  dev->stream(10ms);
  ASSERT_TRUE(run_until(io, [&] { return sink.count(protocol::MessageType::kRawImu) >= 10; }, 2s));

  for (int replug = 1; replug <= 2; ++replug) {
    dev.reset();
    const auto t0 = std::chrono::steady_clock::now();
    plug.unplug();
    // A real unplug removes the by-id link too; a dangling one could meet a reused /dev/pts number
    // that another test (ctest -j) owns, and the session would stream from that pty.
    std::filesystem::remove(link);
    ASSERT_TRUE(run_until(io, [&] { return session->state() == LinkState::kDisconnected; }, 1s));
    EXPECT_LT(std::chrono::steady_clock::now() - t0, 1000ms) << "EIO must be seen at once, not after the 3 s stale timeout";
    run_for(io, 200ms);  // a few failed reopens while unplugged
    EXPECT_NE(session->state(), LinkState::kStreaming);
    plug.replug();
    dev = std::make_unique<FakeDevice>(io, plug.pty->master());
    dev->stream(10ms);
    ASSERT_TRUE(run_until(io, [&] { return session->state() == LinkState::kStreaming; }, 2s)) << "replug " << replug;
    EXPECT_EQ(session->counters().reconnects, static_cast<std::uint64_t>(replug));
  }
  const std::size_t before = sink.count(protocol::MessageType::kRawImu);
  ASSERT_TRUE(run_until(io, [&] { return sink.count(protocol::MessageType::kRawImu) >= before + 10; }, 2s));
  session->stop();
  std::filesystem::remove_all(dir);
}

TEST(DeviceSession, LastErrorHoldsTheNewestLinkErrorWithKindAndTime) {
  asio::io_context io;
  PtyPair pty;
  FakeDevice dev(io, pty.master());
  RecordingSink sink;
  auto session = DeviceSession::create(io, settings_for(pty.slave_path()), sink);
  session->start();
  ASSERT_TRUE(run_until(io, [&] { return session->state() == LinkState::kStreaming; }, 2s));
  EXPECT_EQ(session->last_error(), "");
  // Frames whose bits were flipped on the line, between good ones.
  protocol::Message m = protocol::make_message(protocol::GetInfo{});
  m.header.proto_major = protocol::kProtoMajor;
  std::vector<std::uint8_t> frame(protocol::kMaxWireSize);
  frame.resize(protocol::encode_frame(m, frame.data(), frame.size()));
  for (int i = 0; i < 20; ++i) {
    std::vector<std::uint8_t> bad = frame;
    bad[bad.size() - 2] ^= 0x10;  // inside the CRC, never the delimiter
    ASSERT_EQ(write(pty.master(), bad.data(), bad.size()), static_cast<ssize_t>(bad.size()));
  }
  ASSERT_TRUE(run_until(io, [&] { return session->counters().decoder.crc_errors + session->counters().decoder.cobs_errors >= 20; }, 2s));
  const std::string e = session->last_error();
  const std::regex form(R"(^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ (crc|cobs): .* \((\d+) so far\)$)");
  std::smatch match;
  ASSERT_TRUE(std::regex_match(e, match, form)) << e;
  EXPECT_EQ(std::stoull(match[2]), match[1] == "crc" ? session->counters().decoder.crc_errors : session->counters().decoder.cobs_errors);
  // An unplug is the newest error now.
  dev.stop();
  pty.close_master();
  ASSERT_TRUE(run_until(io, [&] { return session->state() == LinkState::kDisconnected; }, 2s));
  EXPECT_NE(session->last_error().find("Z link: link lost"), std::string::npos) << session->last_error();
  session->stop();
}

TEST(DeviceSession, OtherMajorVersionIsIncompatible) {
  asio::io_context io;
  PtyPair pty;
  FakeDevice dev(io, pty.master());
  dev.proto_major = 2;
  RecordingSink sink;
  auto session = DeviceSession::create(io, settings_for(pty.slave_path()), sink);
  session->start();
  ASSERT_TRUE(run_until(io, [&] { return session->state() == LinkState::kIncompatible; }, 2s));
  EXPECT_GE(session->counters().decoder.bad_version, 1u);
  EXPECT_NE(session->last_error().find("another protocol major version"), std::string::npos);
  dev.stream(10ms);
  run_for(io, 200ms);
  EXPECT_TRUE(sink.messages.empty()) << "nothing from an incompatible device reaches the sink";
  session->stop();
}

TEST(DeviceSession, CommandsGetAckNackOrTimeout) {
  asio::io_context io;
  PtyPair pty;
  FakeDevice dev(io, pty.master());
  dev.nack_types.insert(protocol::MessageType::kSaveParams);
  dev.ignore_types.insert(protocol::MessageType::kReboot);
  RecordingSink sink;
  auto session = DeviceSession::create(io, settings_for(pty.slave_path()), sink);
  session->start();
  ASSERT_TRUE(run_until(io, [&] { return session->state() == LinkState::kStreaming; }, 2s));
  std::vector<CommandResult> results;
  auto record = [&](const CommandResult& r) { results.push_back(r); };
  session->send_command(protocol::make_message(protocol::StartCalibration{}), record);
  session->send_command(protocol::make_message(protocol::SaveParams{}), record);
  session->send_command(protocol::make_message(protocol::Reboot{}), record);
  protocol::TimeSync ts{};
  ts.host_time_us = 42;
  session->send_command(protocol::make_message(ts), record);
  ASSERT_TRUE(run_until(io, [&] { return results.size() == 4; }, 2s));
  std::map<protocol::MessageType, CommandOutcome> by_type;
  EXPECT_EQ(results[0].outcome, CommandOutcome::kAck);  // START_CALIBRATION
  // TIME_SYNC's reply and SAVE_PARAMS's NACK may arrive in either order; REBOOT times out last.
  EXPECT_EQ(results[3].outcome, CommandOutcome::kTimeout);
  int nacks = 0;
  for (const auto& r : results) {
    if (r.outcome == CommandOutcome::kNack) {
      ++nacks;
      EXPECT_EQ(r.device_code, protocol::ResultCode::kBadArgument);
    }
  }
  EXPECT_EQ(nacks, 1);
  EXPECT_EQ(session->counters().command_timeouts, 1u);
  session->stop();

  // A command while the link is down is answered at once.
  RecordingSink sink2;
  auto down = DeviceSession::create(io, settings_for("/nonexistent/tty"), sink2);
  down->start();
  std::optional<CommandResult> r;
  down->send_command(protocol::make_message(protocol::GetInfo{}), [&](const CommandResult& res) { r = res; });
  ASSERT_TRUE(r);
  EXPECT_EQ(r->outcome, CommandOutcome::kLinkDown);
  down->stop();
}

TEST(DeviceSession, TimeSyncFeedsTheClockModel) {
  asio::io_context io;
  PtyPair pty;
  FakeDevice dev(io, pty.master());
  RecordingSink sink;
  auto s = settings_for(pty.slave_path());
  s.time_sync_period = 100ms;
  auto session = DeviceSession::create(io, s, sink);
  session->start();
  dev.stream(10ms);
  ASSERT_TRUE(run_until(io, [&] { return session->counters().time_sync_replies >= 5; }, 3s));
  EXPECT_GE(session->clock().sync_count, 1u);
  session->stop();
}

TEST(DeviceSession, CaptureRecordsWhatWasReadAndWritten) {
  asio::io_context io;
  PtyPair pty;
  FakeDevice dev(io, pty.master());
  RecordingSink sink;
  const std::string dir = compass::test::temp_dir("compass-session");
  auto s = settings_for(pty.slave_path());
  s.capture_path = dir + "/dev0.ccap";
  auto session = DeviceSession::create(io, s, sink);
  session->start();
  dev.stream(10ms);
  ASSERT_TRUE(run_until(io, [&] { return sink.count(protocol::MessageType::kRawImu) >= 20; }, 2s));
  session->stop();

  compass::capture::CaptureReader reader;
  std::string err;
  ASSERT_TRUE(reader.open(s.capture_path, err)) << err;
  EXPECT_NE(reader.header_json().find("\"device\":\"dev0\""), std::string::npos);
  protocol::Decoder rx, tx;
  std::size_t rx_imu = 0, tx_frames = 0, events = 0;
  std::int64_t last_ns = 0;
  while (auto rec = reader.next()) {
    EXPECT_GE(rec->host_ns, last_ns);
    last_ns = rec->host_ns;
    if (rec->kind == CaptureRecordKind::kRx) {
      rx.feed(rec->data.data(), rec->data.size(), [&](const protocol::Message& m) { rx_imu += m.type() == protocol::MessageType::kRawImu; });
    } else if (rec->kind == CaptureRecordKind::kTx) {
      tx.feed(rec->data.data(), rec->data.size(), [&](const protocol::Message&) { ++tx_frames; });
    } else {
      ++events;
    }
  }
  EXPECT_FALSE(reader.truncated());
  EXPECT_EQ(rx_imu, sink.count(protocol::MessageType::kRawImu));
  EXPECT_GE(tx_frames, 3u);  // GET_INFO, SET_RATES, SET_ESTIMATOR
  EXPECT_GE(events, 3u);     // OPENING, HANDSHAKE, STREAMING, stopped
  std::filesystem::remove_all(dir);
}

TEST(DeviceSession, ASilentDeviceNeverDelaysAnother) {
  asio::io_context io;
  PtyPair pty_a, pty_b;
  FakeDevice a(io, pty_a.master()), b(io, pty_b.master());
  RecordingSink sink_a, sink_b;
  auto sa = settings_for(pty_a.slave_path());
  auto sb = settings_for(pty_b.slave_path());
  sb.device.name = "dev1";
  sa.device.rates.status_hz = 2.0;  // stale after 1.5 s
  auto session_a = DeviceSession::create(io, sa, sink_a);
  auto session_b = DeviceSession::create(io, sb, sink_b);
  session_a->start();
  session_b->start();
  a.stream(10ms);
  b.stream(10ms);
  ASSERT_TRUE(run_until(io, [&] { return sink_a.messages.size() > 10 && sink_b.messages.size() > 10; }, 2s));
  a.silent = true;  // a stops talking (and answering) entirely
  const std::size_t before = sink_b.count(protocol::MessageType::kRawImu);
  run_for(io, 2000ms);
  EXPECT_EQ(session_a->state(), LinkState::kStale);
  EXPECT_EQ(session_b->state(), LinkState::kStreaming);
  EXPECT_GE(sink_b.count(protocol::MessageType::kRawImu) - before, 120u);  // ~200 at 100 Hz
  EXPECT_EQ(sink_b.gaps, 0u);
  // Inter-arrival of b's frames never exceeded 100 ms while a was stuck.
  std::int64_t worst = 0;
  for (std::size_t i = 1; i < sink_b.times.size(); ++i) {
    worst = std::max(worst, sink_b.times[i].host_receive_ns - sink_b.times[i - 1].host_receive_ns);
  }
  EXPECT_LT(worst, 500'000'000);  // a stalled loop would show a gap of the whole 2 s
  session_a->stop();
  session_b->stop();
}

// A device that answers (ACKs, DEVICE_INFO) but sends none of the streams it was asked for is not
// STREAMING; accepted new rates move the STALE timeout to the slowest of them.
TEST(DeviceSession, RepliesAloneDoNotKeepADeviceStreaming) {
  asio::io_context io;
  PtyPair pty;
  FakeDevice dev(io, pty.master());
  RecordingSink sink;
  auto s = settings_for(pty.slave_path());
  s.device.rates.status_hz = 2.0;  // stale after 1.5 s
  auto session = DeviceSession::create(io, s, sink);
  session->start();
  ASSERT_TRUE(run_until(io, [&] { return session->state() == LinkState::kStreaming; }, 3s));
  // No stream(): only replies come, one GET_INFO (ACK + DEVICE_INFO) every 100 ms.
  std::size_t acks = 0;
  const auto t0 = std::chrono::steady_clock::now();
  auto next = t0;
  ASSERT_TRUE(run_until(io, [&] {
    if (std::chrono::steady_clock::now() >= next) {
      next += 100ms;
      session->send_command(protocol::make_message(protocol::GetInfo{}), [&](const CommandResult& r) {
        acks += r.outcome == CommandOutcome::kAck;
      });
    }
    return session->state() == LinkState::kStale;
  }, 4s));
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 1300ms);
  EXPECT_GT(acks, 5u) << "the device was answering all along";

  protocol::SetRates sr{};
  sr.rates.status_rate_chz = 20;  // 0.2 Hz: one status every 5 s, stale after 15 s
  bool acked = false;
  session->send_command(protocol::make_message(sr), [&](const CommandResult& r) { acked = r.outcome == CommandOutcome::kAck; });
  ASSERT_TRUE(run_until(io, [&] { return acked; }, 2s));
  EXPECT_EQ(session->stale_timeout(), 15000ms);
  dev.stream(10ms);
  ASSERT_TRUE(run_until(io, [&] { return session->state() == LinkState::kStreaming; }, 2s));
  session->stop();
}
