// The daemon in-process against fake devices on ptys, with a DDS subscriber on loopback: every
// device appears (late joiners get device_info/device_status), samples carry the device's values
// in SI with no sequence gaps, host fusion agrees with the device and the cross-check warns when
// it does not, reload adds and removes devices without touching the others, commands reach the
// device and come back with its ACK/NACK, a duplicate device_id is reported, and a clean stop
// unregisters every instance.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <set>

#include "bridge/bridge_domain.hpp"
#include "bridge/command_mapping.hpp"
#include "bridge/dds/reader.hpp"
#include "bridge/dds/writer.hpp"
#include "bridge/fusion/calibration_wire.hpp"
#include "bridge/qos_profiles.hpp"
#include "fake_device.hpp"
#include "pty_pair.hpp"
#include "run_io.hpp"
#include "../bridge/loopback_env.hpp"
#include "../integration/subscriber.hpp"
#include "service/daemon.hpp"
#include "service/simulation.hpp"

using namespace compass::service;
using compass::test::PtyDevice;
using compass::test::run_until;
namespace asio = boost::asio;
namespace qp = compass::bridge::qos_profiles;
using namespace std::chrono_literals;

namespace {
// Device ids carry the pid: other work trees may run these tests on the same loopback domain.
const std::string kHost = "testhost" + std::to_string(getpid());

DeviceConfig device(const std::string& name, const std::string& port) {
  DeviceConfig d;
  d.name = name;
  d.device_id = kHost + "/" + name;
  d.port = port;
  d.rates.status_hz = 2.0;
  return d;
}

// The integration tests' subscriber (its own participant) and the command topics.
struct Subscriber : compass::test::Subscriber {
  compass::dds::Reader<compass_msg_CommandReply> replies{domain().participant(), domain().command_reply(),
                                                         qp::command_reader()};
  compass::dds::Writer<compass_msg_CommandRequest> requests{domain().participant(), domain().command_request(),
                                                            qp::command_writer()};

  // The reply to this test's request `id`, running `io` until it comes (nullopt after 5 s).
  std::optional<compass_msg_CommandReply> reply_to(asio::io_context& io, std::uint32_t id) {
    std::optional<compass_msg_CommandReply> reply;
    run_until(io, [&] {
      for (auto& s : replies.take())
        if (s.info.valid_data && kHost == s.data.client_id && s.data.request_id == id) reply = s.data;
      return reply.has_value();
    }, 5s);
    return reply;
  }
};

class DaemonTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { compass::test::use_loopback_dds(); }
};
}  // namespace

TEST_F(DaemonTest, DevicesAppearWithValuesAndReloadAddsAndRemoves) {
  asio::io_context io;
  PtyDevice a(io), b(io), c(io);
  a.dev.stream(10ms);
  b.dev.stream(10ms);
  c.dev.stream(10ms);
  Config cfg;
  cfg.devices = {device("a", a.pty.slave_path()), device("b", b.pty.slave_path())};
  cfg.cross_check.hold_s = 0.5;
  DaemonOptions opts;
  opts.handle_signals = false;
  opts.hostname = kHost;
  Daemon daemon(io, cfg, opts);
  ASSERT_TRUE(daemon.start());
  // Let the devices stream before anyone subscribes: the subscriber is a late joiner.
  run_until(io, [] { return false; }, 1500ms);
  Subscriber sub;
  ASSERT_TRUE(run_until(io, [&] { return sub.streaming(kHost + "/a") && sub.streaming(kHost + "/b"); }, 5s))
      << daemon.status_text();
  ASSERT_TRUE(run_until(io, [&] { sub.poll(); return sub.imus[kHost + "/a"].size() > 100 && sub.imus[kHost + "/b"].size() > 100; }, 5s));
  for (const auto& s : sub.imus[kHost + "/a"]) {
    EXPECT_NEAR(s.sample.accel_m_s2[2], 9.80665, 1e-3);
    EXPECT_NEAR(s.sample.accel_m_s2[0], 0.0, 1e-9);
    EXPECT_GT(s.sample.sample_time_ns, 0);
    // The device's clock mapped to the host's: off by a scheduling stall at most (a loaded 2-core
    // machine stalls for tens of ms), never by the seconds a wrong mapping gives.
    EXPECT_LT(std::llabs(s.sample.sample_time_ns - s.sample.host_receive_time_ns), 250'000'000);
  }
  // frame_seq never goes backwards and the link saw no gaps.
  const auto& imus = sub.imus[kHost + "/a"];
  for (std::size_t i = 1; i < imus.size(); ++i) EXPECT_NE(imus[i].sample.frame_seq, imus[i - 1].sample.frame_seq);
  ASSERT_TRUE(run_until(io, [&] { sub.poll(); return sub.status[kHost + "/a"].frames_ok > 200; }, 3s));
  EXPECT_EQ(sub.status[kHost + "/a"].sequence_gaps, 0u);
  EXPECT_EQ(sub.status[kHost + "/a"].crc_errors, 0u);
  EXPECT_GT(sub.status[kHost + "/a"].link_load, 0.0);

  // Host fusion runs and agrees with the device (both say: flat, heading 0).
  ASSERT_TRUE(run_until(io, [&] { sub.poll(); return sub.host.count(kHost + "/a") && sub.device.count(kHost + "/a"); }, 3s));
  ASSERT_TRUE(run_until(io, [&] { sub.poll(); return std::isfinite(sub.status[kHost + "/a"].divergence_deg) && sub.status[kHost + "/a"].divergence_deg < 5.0; }, 5s))
      << "divergence " << sub.status[kHost + "/a"].divergence_deg << " host heading " << sub.host[kHost + "/a"].back().heading_magnetic_deg;
  EXPECT_FALSE(sub.status[kHost + "/a"].divergence_warning);
  // The device now claims to face east: the host disagrees by 90°, the warning follows after hold_s.
  a.dev.device_q[0] = static_cast<std::int16_t>(16384 * std::cos(M_PI / 4));
  a.dev.device_q[3] = static_cast<std::int16_t>(-16384 * std::sin(M_PI / 4));
  ASSERT_TRUE(run_until(io, [&] { sub.poll(); return sub.status[kHost + "/a"].divergence_warning; }, 4s));
  EXPECT_NEAR(sub.status[kHost + "/a"].divergence_deg, 90.0, 5.0);
  EXPECT_TRUE(sub.device[kHost + "/a"].back().flags & compass_msg_ATTITUDE_DIVERGENCE);

  // Reload: b goes, c comes; a keeps streaming with no gap.
  const std::size_t a_before = sub.imus[kHost + "/a"].size();
  Config next = cfg;
  next.devices = {device("a", a.pty.slave_path()), device("c", c.pty.slave_path())};
  daemon.apply(next);
  EXPECT_EQ(daemon.device_count(), 2u);
  ASSERT_TRUE(run_until(io, [&] { sub.poll(); return sub.gone.count(kHost + "/b") && sub.streaming(kHost + "/c"); }, 5s));
  ASSERT_TRUE(run_until(io, [&] { sub.poll(); return sub.imus[kHost + "/a"].size() > a_before + 100; }, 3s));
  EXPECT_EQ(sub.status[kHost + "/a"].reconnects, 0u) << "a must not have been touched by the reload";
  EXPECT_EQ(sub.status[kHost + "/a"].sequence_gaps, 0u);

  // Clean stop: every instance is unregistered.
  daemon.stop();
  ASSERT_TRUE(run_until(io, [&] { sub.poll(); return sub.gone.count(kHost + "/a") && sub.gone.count(kHost + "/c"); }, 3s));
}

TEST_F(DaemonTest, CommandsAreForwardedAndAnswered) {
  asio::io_context io;
  PtyDevice a(io);
  a.dev.stream(10ms);
  a.dev.nack_types.insert(compass::protocol::MessageType::kSaveParams);
  Config cfg;
  cfg.devices = {device("a", a.pty.slave_path())};
  cfg.commands_enabled = true;
  DaemonOptions opts;
  opts.handle_signals = false;
  opts.hostname = kHost;
  Daemon daemon(io, cfg, opts);
  ASSERT_TRUE(daemon.start());
  Subscriber sub;
  ASSERT_TRUE(run_until(io, [&] { return sub.streaming(kHost + "/a"); }, 5s));
  ASSERT_TRUE(run_until(io, [&] { return sub.requests.matched_readers() > 0 && sub.replies.matched_writers() > 0; }, 5s));
  auto request = [&](compass_msg_CommandKind kind, std::uint32_t id, const std::string& target) {
    compass_msg_CommandRequest r = compass::test::command_request(target, kHost, id, kind);
    r.estimator_id = 1;
    r.environment_rate_hz = 5;
    r.calibration_kind = 1;
    return sub.requests.write(r);
  };
  std::map<std::uint32_t, compass_msg_CommandReply> replies;
  auto poll_replies = [&] {
    for (auto& s : sub.replies.take()) {
      if (s.info.valid_data && kHost == s.data.client_id) replies[s.data.request_id] = s.data;
    }
  };
  ASSERT_EQ(request(compass_msg_SET_ESTIMATOR, 1, "a"), DDS_RETCODE_OK);  // by name
  ASSERT_EQ(request(compass_msg_CALIBRATION_STORE, 2, kHost + "/a"), DDS_RETCODE_OK);  // by id; the fake NACKs it
  ASSERT_EQ(request(compass_msg_SET_RATES, 3, kHost + "/a"), DDS_RETCODE_OK);
  // SET_CALIBRATION: a sane model goes to the device, an insane one is refused by compassd.
  {
    compass_msg_CommandRequest r = compass::test::command_to(kHost + "/a", kHost);
    compass::protocol::CalibrationModel model{};
    model.calibration_id = 77;
    compass::bridge::set_calibration_request(model, r);
    r.request_id = 4;
    ASSERT_EQ(sub.requests.write(r), DDS_RETCODE_OK);
    model.hard_iron_ut[0] = std::nanf("");
    compass::bridge::set_calibration_request(model, r);
    r.request_id = 5;
    ASSERT_EQ(sub.requests.write(r), DDS_RETCODE_OK);
  }
  ASSERT_TRUE(run_until(io, [&] { poll_replies(); return replies.size() >= 5; }, 5s));
  EXPECT_EQ(replies[4].result, compass_msg_ACK);
  EXPECT_EQ(replies[5].result, compass_msg_INVALID_REQUEST);
  bool saw_calibration = false;
  for (const auto& m : a.dev.received) {
    if (const auto* c = m.get<compass::protocol::SetCalibration>(); c && c->model.calibration_id == 77) saw_calibration = true;
  }
  EXPECT_TRUE(saw_calibration);
  EXPECT_EQ(replies[1].result, compass_msg_ACK);
  EXPECT_EQ(std::string(replies[1].device_id), kHost + "/a");
  EXPECT_EQ(replies[2].result, compass_msg_NACK);
  EXPECT_EQ(replies[2].device_code, static_cast<std::uint8_t>(compass::protocol::ResultCode::kBadArgument));
  EXPECT_EQ(replies[3].result, compass_msg_ACK);
  bool saw_rates = false;
  for (const auto& m : a.dev.received) {
    if (const auto* r = m.get<compass::protocol::SetRates>(); r && r->rates.imu_rate_chz == 10000) saw_rates = true;
  }
  EXPECT_TRUE(saw_rates);
  daemon.stop();
}

TEST_F(DaemonTest, CommandsDisabledByDefaultAndDuplicateIdsReportedUntilTheOtherDaemonLeaves) {
  asio::io_context io;
  PtyDevice a(io), b(io);
  a.dev.stream(10ms);
  b.dev.stream(10ms);
  Config cfg1, cfg2;
  cfg1.devices = {device("a", a.pty.slave_path())};
  cfg2.devices = {device("b", b.pty.slave_path())};
  cfg2.devices[0].device_id = kHost + "/a";  // a second daemon claims the same id
  DaemonOptions o1, o2;
  o1.handle_signals = o2.handle_signals = false;
  o1.hostname = kHost;
  o2.hostname = "otherhost";
  Daemon d1(io, cfg1, o1);
  ASSERT_TRUE(d1.start());
  Subscriber sub;
  ASSERT_TRUE(run_until(io, [&] { return sub.streaming(kHost + "/a"); }, 5s));
  ASSERT_TRUE(run_until(io, [&] { return sub.requests.matched_readers() > 0 && sub.replies.matched_writers() > 0; }, 5s));
  compass_msg_CommandRequest r = compass::test::command_to(kHost + "/a", kHost);
  r.request_id = 9;
  r.kind = compass_msg_REBOOT;
  ASSERT_EQ(sub.requests.write(r), DDS_RETCODE_OK);
  const auto reply = sub.reply_to(io, 9);
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->result, compass_msg_COMMANDS_DISABLED);
  for (const auto& m : a.dev.received) EXPECT_NE(m.type(), compass::protocol::MessageType::kReboot);

  Daemon d2(io, cfg2, o2);
  ASSERT_TRUE(d2.start());
  ASSERT_TRUE(run_until(io, [&] {
    return d1.device("a")->duplicate() && d2.device("b")->duplicate();
  }, 8s));
  EXPECT_NE(std::string(d1.device("a")->build_status().last_error).find("also published by another daemon"),
            std::string::npos);
  d2.stop();
  // The other daemon has left (its DeviceInfo writer is gone): the report ends.
  EXPECT_TRUE(run_until(io, [&] { return !d1.device("a")->duplicate(); }, 8s));
  EXPECT_FALSE(d1.device("a")->build_status().duplicate_device_id);
  d1.stop();
}

// in_run_calibration = "device": each newly converged estimate of host fusion reaches the device as
// SET_CALIBRATION (never SAVE_PARAMS), at most once per interval; the device's echo of it does not
// become host fusion's stored model; a CALIBRATION_STORE puts the stored model back before it stores.
// The estimates come from a status source the test sets, so the daemon's own path is what runs.
TEST_F(DaemonTest, InRunEstimatesReachTheDeviceUnstoredInDeviceMode) {
  namespace protocol = compass::protocol;
  namespace fusion = compass::fusion;
  asio::io_context io;
  PtyDevice a(io), b(io);
  a.dev.stream(10ms);
  b.dev.stream(10ms);
  Config cfg;
  cfg.devices = {device("a", a.pty.slave_path()), device("b", b.pty.slave_path())};
  cfg.devices[0].in_run_calibration = InRunCalibration::kDevice;  // b stays at the default, host
  cfg.commands_enabled = true;
  DaemonOptions opts;
  opts.handle_signals = false;
  opts.hostname = kHost;
  Daemon daemon(io, cfg, opts);
  ASSERT_TRUE(daemon.start());
  Subscriber sub;
  ASSERT_TRUE(run_until(io, [&] { return sub.streaming(kHost + "/a") && sub.streaming(kHost + "/b"); }, 5s));
  ASSERT_TRUE(run_until(io, [&] { return sub.requests.matched_readers() > 0 && sub.replies.matched_writers() > 0; }, 5s));

  // The device's stored calibration, as it sends it after boot (below).
  protocol::Calibration stored{};
  stored.model.calibration_id = 0x51;
  stored.model.hard_iron_ut[0] = 10.0f;
  stored.model.coverage = 0.8f;

  auto shared = std::make_shared<fusion::InRunCalibrationStatus>();
  fusion::InRunCalibrationStatus& fake = *shared;
  fake.state = fusion::InRunCalibrationState::kConverging;
  for (const char* name : {"a", "b"}) daemon.device(name)->set_in_run_status_source([shared] { return *shared; });
  ASSERT_TRUE(run_until(io, [&] {
    sub.poll();
    return sub.status[kHost + "/a"].in_run_calibration == compass_msg_IN_RUN_CONVERGING;
  }, 3s));
  auto pushes = [&](const PtyDevice& s) {
    std::vector<protocol::CalibrationModel> out;
    for (const auto& m : s.dev.received)
      if (const auto* c = m.get<protocol::SetCalibration>()) out.push_back(c->model);
    return out;
  };
  auto saves = [&](const PtyDevice& s) {
    int n = 0;
    for (const auto& m : s.dev.received) n += m.type() == protocol::MessageType::kSaveParams;
    return n;
  };
  EXPECT_TRUE(pushes(a).empty()) << "nothing converged yet";

  fake.state = fusion::InRunCalibrationState::kConverged;
  fake.generation = 1;
  fake.estimate = fusion::from_protocol(stored.model);
  fake.estimate.mag_hard_iron_ut = {12.5, -3.0, 1.0};
  // Not before the device has said which model it runs: an estimate carries its other terms too.
  run_until(io, [] { return false; }, 1000ms);
  EXPECT_TRUE(pushes(a).empty()) << "sent before the device's CALIBRATION";
  a.dev.send(protocol::make_message(stored));
  ASSERT_TRUE(run_until(io, [&] { return daemon.device("a")->host_calibration().id == 0x51; }, 3s));
  ASSERT_TRUE(run_until(io, [&] { return pushes(a).size() == 1; }, 3s));
  const protocol::CalibrationModel pushed = pushes(a)[0];
  EXPECT_FLOAT_EQ(pushed.hard_iron_ut[0], 12.5f);
  EXPECT_FLOAT_EQ(pushed.hard_iron_ut[1], -3.0f);
  EXPECT_NE(pushed.calibration_id, 0x51u) << "the estimate must not pose as the stored model";
  ASSERT_TRUE(run_until(io, [&] { return daemon.device("a")->in_run_push_counters().acked == 1; }, 3s));
  ASSERT_TRUE(run_until(io, [&] {
    sub.poll();
    return sub.status[kHost + "/a"].in_run_calibration == compass_msg_IN_RUN_CONVERGED;
  }, 3s));

  // A newer estimate within the interval waits; the host-mode device is never sent one.
  fake.generation = 2;
  fake.estimate.mag_hard_iron_ut = {13.0, -3.0, 1.0};
  run_until(io, [] { return false; }, 1500ms);
  EXPECT_EQ(pushes(a).size(), 1u);
  EXPECT_TRUE(pushes(b).empty());
  EXPECT_EQ(daemon.device("a")->in_run_push_counters().sent, 1u);

  // The device sends the estimate back (as the firmware does after SET_CALIBRATION): host fusion
  // keeps the stored model under its estimate instead of applying the estimate twice.
  protocol::Calibration echo{};
  echo.model = pushed;
  a.dev.send(protocol::make_message(echo));
  run_until(io, [] { return false; }, 300ms);
  EXPECT_EQ(daemon.device("a")->host_calibration().id, 0x51u);
  EXPECT_DOUBLE_EQ(daemon.device("a")->host_calibration().mag_hard_iron_ut[0], 10.0);

  // CALIBRATION_STORE now: the stored model goes back first, then SAVE_PARAMS.
  EXPECT_EQ(saves(a), 0);
  compass_msg_CommandRequest r = compass::test::command_to(kHost + "/a", kHost);
  r.request_id = 21;
  r.kind = compass_msg_CALIBRATION_STORE;
  ASSERT_EQ(sub.requests.write(r), DDS_RETCODE_OK);
  auto reply = sub.reply_to(io, 21);
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->result, compass_msg_ACK);
  int last_set = -1, save = -1;
  for (std::size_t i = 0; i < a.dev.received.size(); ++i) {
    if (a.dev.received[i].type() == protocol::MessageType::kSetCalibration) last_set = static_cast<int>(i);
    if (a.dev.received[i].type() == protocol::MessageType::kSaveParams) save = static_cast<int>(i);
  }
  ASSERT_GE(last_set, 0);
  ASSERT_GT(save, last_set) << "SAVE_PARAMS must follow the stored model's SET_CALIBRATION";
  EXPECT_EQ(a.dev.received[last_set].get<protocol::SetCalibration>()->model.calibration_id, 0x51u);
  EXPECT_FLOAT_EQ(a.dev.received[last_set].get<protocol::SetCalibration>()->model.hard_iron_ut[0], 10.0f);
  EXPECT_EQ(saves(a), 1);

  // The device refuses to take its model back: nothing is stored, and the requester hears why.
  a.dev.nack_types.insert(protocol::MessageType::kSetCalibration);
  r.request_id = 22;
  ASSERT_EQ(sub.requests.write(r), DDS_RETCODE_OK);
  reply = sub.reply_to(io, 22);
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->result, compass_msg_NACK);
  EXPECT_NE(std::string(reply->message).find("nothing stored"), std::string::npos) << reply->message;
  EXPECT_EQ(saves(a), 1) << "SAVE_PARAMS sent although the model could not be put back";
  daemon.stop();
}

// The same push to the real firmware core (compass-sim on a pty): the device applies the estimate
// and sends it back, reports it received and unsaved, and its parameter flash does not change; host
// fusion keeps the stored model under its estimate.
TEST_F(DaemonTest, ASimulatedCompassRunsAPushedEstimateWithoutStoringIt) {
  namespace fusion = compass::fusion;
  namespace fs = std::filesystem;
  const std::string sim_path = COMPASS_BIN_DIR "/compass-sim";
  if (!fs::exists(sim_path)) GTEST_SKIP() << sim_path << " not built";
  const fs::path state_dir = fs::path(::testing::TempDir()) / ("in-run-sim-" + std::to_string(getpid()));
  fs::remove_all(state_dir);
  fs::create_directories(state_dir);
  asio::io_context io;
  Config cfg;
  DaemonOptions opts;
  opts.handle_signals = false;
  opts.hostname = kHost;
  Daemon daemon(io, cfg, opts);
  ASSERT_TRUE(daemon.start());
  SimulationSettings ss;
  ss.sim_path = sim_path;
  ss.devices = 1;
  ss.extra_args = {"--seed", "5", "--profile", "static12", "--state-dir", state_dir.string()};
  ss.hostname = kHost;
  Simulation sim(io, ss, [&](const DeviceConfig& announced) {
    DeviceConfig d = announced;
    d.in_run_calibration = InRunCalibration::kDevice;
    daemon.add_extra_device(d);
  }, [](int) {});
  std::string error;
  ASSERT_TRUE(sim.start(error)) << error;
  const std::string id = kHost + "/sim0";
  Subscriber sub;
  ASSERT_TRUE(run_until(io, [&] { return sub.streaming(id); }, 15s)) << daemon.status_text();
  DevicePipeline* pipeline = daemon.device("sim0");
  ASSERT_NE(pipeline, nullptr);
  // The boot's CALIBRATION has come (the model host fusion starts from) and the flash is written.
  const fs::path flash = state_dir / "sim0.flash";
  ASSERT_TRUE(run_until(io, [&] { return pipeline->counters().published > 0 && fs::exists(flash); }, 5s));
  run_until(io, [] { return false; }, 500ms);
  auto read_all = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string flash_before = read_all(flash);
  const fusion::CalibrationModel stored = pipeline->host_calibration();

  auto fake = std::make_shared<fusion::InRunCalibrationStatus>();
  fake->state = fusion::InRunCalibrationState::kConverged;
  fake->generation = 1;
  fake->estimate = stored;
  fake->estimate.mag_hard_iron_ut = {stored.mag_hard_iron_ut[0] + 5.0, stored.mag_hard_iron_ut[1] - 4.0,
                                     stored.mag_hard_iron_ut[2] + 2.0};
  fake->estimate.coverage = 0.5;
  pipeline->set_in_run_status_source([fake] { return *fake; });
  // Applied: the device sends the model back and says it was received by SET_CALIBRATION.
  ASSERT_TRUE(run_until(io, [&] {
    sub.poll();
    return std::fabs(pipeline->mapper().calibration().hard_iron_ut[0] - (stored.mag_hard_iron_ut[0] + 5.0)) < 1e-3 &&
           sub.status[id].calibration_state == compass_msg_RECEIVED;
  }, 5s)) << "calibration state " << sub.status[id].calibration_state;
  EXPECT_EQ(pipeline->in_run_push_counters().sent, 1u);
  EXPECT_EQ(pipeline->in_run_push_counters().acked, 1u);
  EXPECT_NE(pipeline->mapper().calibration().calibration_id, stored.id);
  // Host fusion still applies the stored model (plus its estimate): the echo did not replace it.
  EXPECT_EQ(pipeline->host_calibration().id, stored.id);
  EXPECT_DOUBLE_EQ(pipeline->host_calibration().mag_hard_iron_ut[0], stored.mag_hard_iron_ut[0]);
  // Never stored: the state stays RECEIVED and the flash is byte for byte what it was.
  run_until(io, [] { return false; }, 1500ms);
  sub.poll();
  EXPECT_EQ(sub.status[id].calibration_state, compass_msg_RECEIVED);
  EXPECT_EQ(read_all(flash), flash_before);
  daemon.stop();
  sim.stop();
  fs::remove_all(state_dir);
}
