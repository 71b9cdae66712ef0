// End to end on loopback: compass-sim (ptys) → compassd → a subscriber in this process.
// Every device appears, values agree with the simulator's truth, no sequence gaps on a clean link;
// late joiners get device_info/device_status at once; sd_notify READY/STATUS/WATCHDOG through a
// NOTIFY_SOCKET owned here; compass-ctl gets the device's ACK; SIGHUP adds and removes a device
// without touching the others (and a broken file changes nothing); SIGTERM stops cleanly.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include "../service/notify_socket.hpp"
#include "child_process.hpp"
#include "test_env.hpp"
#include "subscriber.hpp"

using namespace compass::test;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {
struct TruthRow {
  double acc_counts[3];
  double heading_deg;
};

// device name → t_dev_us → truth
std::map<std::string, std::map<std::uint64_t, TruthRow>> read_truth(const std::string& path) {
  std::map<std::string, std::map<std::uint64_t, TruthRow>> out;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  {
    std::stringstream ss(line);
    std::string h;
    while (std::getline(ss, h, ',')) header.push_back(h);
  }
  auto col = [&](const char* name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t c_dev = col("device"), c_t = col("t_dev_us"), c_h = col("heading_deg"), c_ax = col("acc_x_counts");
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string v;
    while (std::getline(ss, v, ',')) f.push_back(v);
    if (f.size() < header.size()) continue;
    TruthRow r{};
    for (int i = 0; i < 3; ++i) r.acc_counts[i] = std::stod(f[c_ax + static_cast<std::size_t>(i)]);
    r.heading_deg = std::stod(f[c_h]);
    out[f[c_dev]][std::stoull(f[c_t])] = r;
  }
  return out;
}

double angle_diff_deg(double a, double b) {
  double d = std::fmod(a - b + 540.0, 360.0) - 180.0;
  return std::fabs(d);
}
}  // namespace

class CompassdE2E : public ::testing::Test {
 protected:
  void SetUp() override {
    setenv("CYCLONEDDS_URI", kLoopback.c_str(), 1);
    dir = scratch_dir("compassd-e2e");
    // Other work trees on this machine may run the same tests on the same loopback domain at the
    // same time: device ids carry this process's pid so the runs never see each other's devices.
    host = "e2e" + std::to_string(getpid());
  }
  void TearDown() override { fs::remove_all(dir); }
  std::string dir;
  std::string host;
};

TEST_F(CompassdE2E, SimulatedDevicesEndToEnd) {
  NotifySocket notify;
  const std::string config = dir + "/compassd.toml";
  std::ofstream(config) << "[commands]\nenabled = true\n";
  ChildProcess daemon({kBin + "/compassd", "--simulate", "2", "--config", config, "--hostname", host, "--sim-arg=--seed",
                       "--sim-arg=3", "--sim-arg=--truth", "--sim-arg=" + dir + "/truth.csv"},
                      dir + "/compassd.out", dir + "/compassd.err",
                      {{"NOTIFY_SOCKET", notify.path()}, {"WATCHDOG_USEC", "1000000"}, {"CYCLONEDDS_URI", kLoopback}});
  ASSERT_GT(daemon.pid(), 0);
  ASSERT_TRUE(notify.wait_for("READY=1", 10s)) << read_file(dir + "/compassd.err");

  Subscriber sub;
  ASSERT_TRUE(wait_until([&] { return sub.streaming(host + "/sim0") && sub.streaming(host + "/sim1"); }, 10s))
      << read_file(dir + "/compassd.err");
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(wait_until([&] { sub.poll(); return sub.imus[host + "/sim0"].size() > 600 && sub.imus[host + "/sim1"].size() > 600; }, 10s));

  // Clean link: no gaps, no errors; frame_seq strictly increasing (mod 2^16) per device.
  for (const std::string& id : {host + "/sim0", host + "/sim1"}) {
    ASSERT_TRUE(wait_until([&] { sub.poll(); return sub.status[id].frames_ok > 1000; }, 5s));
    const auto& st = sub.status[id];
    EXPECT_EQ(st.sequence_gaps, 0u) << id;
    EXPECT_EQ(st.frames_lost, 0u) << id;
    EXPECT_EQ(st.crc_errors, 0u) << id;
    EXPECT_FALSE(st.duplicate_device_id) << id;
    const auto& v = sub.imus[id];
    for (std::size_t i = 1; i < v.size(); ++i) {
      const auto step = static_cast<std::uint16_t>(v[i].sample.frame_seq - v[i - 1].sample.frame_seq);
      EXPECT_TRUE(step > 0 && step < 16) << id << " frame_seq " << v[i - 1].sample.frame_seq << " -> " << v[i].sample.frame_seq;
      EXPECT_GT(v[i].sample.device_time_us, v[i - 1].sample.device_time_us) << id;
      EXPECT_GE(v[i].sample.sample_time_ns, v[i - 1].sample.sample_time_ns) << id;
    }
  }

  // Late joiner: a subscriber that starts now sees every device's info and status at once.
  {
    Subscriber late;
    ASSERT_TRUE(wait_until([&] { late.poll(); return late.info.size() >= 2 && late.status.size() >= 2; }, 3s));
    EXPECT_TRUE(late.info.count(host + "/sim0"));
    EXPECT_STREQ(late.info[host + "/sim1"].device_name, "sim1");
  }

  // Values agree with the simulator's truth: the counts it generated, scaled by DEVICE_INFO.
  sub.poll();
  ASSERT_TRUE(sub.info.count(host + "/sim0"));
  const auto truth = read_truth(dir + "/truth.csv");
  ASSERT_TRUE(truth.count("sim0")) << "truth file has no sim0";
  std::size_t matched = 0;
  for (const char* name : {"sim0", "sim1"}) {
    const std::string id = std::string(host + "/") + name;
    const double scale = sub.info[id].accel_scale_m_s2;
    const auto& rows = truth.at(name);
    for (const auto& r : sub.imus[id]) {
      // The frame is stamped when the firmware read the sample, a little after the truth's
      // data-ready instant: take the newest truth sample at or before it (IMU period 4.46 ms).
      auto it = rows.upper_bound(r.sample.device_time_us);
      if (it == rows.begin()) continue;
      --it;
      if (r.sample.device_time_us - it->first > 2000) continue;
      ++matched;
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(r.sample.accel_m_s2[k], it->second.acc_counts[k] * scale, 1e-9);
    }
    // Host fusion's heading agrees with the true heading once converged.
    const auto& host = sub.host[id];
    ASSERT_GT(host.size(), 100u) << id;
    std::size_t compared = 0;
    double worst = 0.0;
    for (std::size_t i = host.size() / 2; i < host.size(); ++i) {
      auto it = rows.lower_bound(host[i].device_time_us);
      if (it == rows.end() || it->first - host[i].device_time_us > 10000) continue;
      worst = std::max(worst, angle_diff_deg(host[i].heading_magnetic_deg, it->second.heading_deg));
      ++compared;
    }
    EXPECT_GT(compared, 20u) << id;
    EXPECT_LT(worst, 10.0) << id << ": host heading vs truth";
  }
  EXPECT_GT(matched, 500u) << "published samples should be found in the truth file by device time";

  // compass-ctl through the command topics: the device's ACK comes back.
  {
    ChildProcess ctl({kBin + "/compass-ctl", "--device", host + "/sim0", "--timeout", "5", "set-estimator", "ahrs"},
                     dir + "/ctl.out", dir + "/ctl.err", {{"CYCLONEDDS_URI", kLoopback}});
    const auto st = ctl.wait(10s);
    ASSERT_TRUE(st);
    EXPECT_EQ(WEXITSTATUS(*st), 0) << read_file(dir + "/ctl.out") << read_file(dir + "/ctl.err");
    EXPECT_NE(read_file(dir + "/ctl.out").find(host + "/sim0: ACK"), std::string::npos) << read_file(dir + "/ctl.out");
  }

  // Watchdog pings and status text arrived while running.
  int pings = 0;
  bool status_text = false;
  while (auto m = notify.receive(0ms)) {
    pings += *m == "WATCHDOG=1";
    status_text |= m->find("STATUS=") != std::string::npos && m->find("STREAMING") != std::string::npos;
  }
  EXPECT_GE(pings, static_cast<int>(std::chrono::duration_cast<std::chrono::seconds>(std::chrono::steady_clock::now() - t0).count()));
  EXPECT_TRUE(status_text);

  // SIGHUP: a device added in the file appears; the simulated ones are not touched.
  ChildProcess extra({kBin + "/compass-sim", "--link", "pty", "--devices", "1", "--pty-dir", dir + "/extra", "--seed", "9"},
                     dir + "/extra.out", dir + "/extra.err");
  ASSERT_TRUE(wait_until([&] { return fs::exists(dir + "/extra/sim0"); }, 5s));
  std::ofstream(config) << "[commands]\nenabled = true\n[[device]]\nname = \"extra\"\nport = \"" << dir << "/extra/sim0\"\n";
  const auto reconnects_before = sub.status[host + "/sim0"].reconnects;
  daemon.signal(SIGHUP);
  ASSERT_TRUE(notify.wait_for("RELOADING=1", 3s));
  ASSERT_TRUE(notify.wait_for("READY=1", 3s));
  ASSERT_TRUE(wait_until([&] { return sub.streaming(host + "/extra"); }, 5s)) << read_file(dir + "/compassd.err");
  EXPECT_TRUE(sub.streaming(host + "/sim0"));

  // A broken file is refused as a whole: everything keeps running.
  std::ofstream(config) << "[[device]]\nname = \"extra\"\nbaud = 12345\n";
  daemon.signal(SIGHUP);
  ASSERT_TRUE(notify.wait_for("reload failed", 3s));
  std::this_thread::sleep_for(300ms);
  EXPECT_TRUE(sub.streaming(host + "/extra"));
  EXPECT_NE(read_file(dir + "/compassd.err").find("device[0].baud: 12345"), std::string::npos);

  // SIGHUP: the device removed from the file goes away; the others stay.
  std::ofstream(config) << "[commands]\nenabled = true\n";
  daemon.signal(SIGHUP);
  ASSERT_TRUE(wait_until([&] { sub.poll(); return sub.gone.count(host + "/extra") > 0; }, 5s));
  EXPECT_TRUE(sub.streaming(host + "/sim0"));
  EXPECT_TRUE(sub.streaming(host + "/sim1"));
  EXPECT_EQ(sub.status[host + "/sim0"].reconnects, reconnects_before);
  EXPECT_EQ(sub.status[host + "/sim0"].sequence_gaps, 0u);

  // SIGTERM: STOPPING, exit 0, every instance unregistered.
  daemon.signal(SIGTERM);
  EXPECT_TRUE(notify.wait_for("STOPPING=1", 3s));
  const auto st = daemon.wait(5s);
  ASSERT_TRUE(st) << "compassd did not stop within 5 s of SIGTERM";
  EXPECT_TRUE(WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << *st;
  EXPECT_TRUE(wait_until([&] { sub.poll(); return sub.gone.count(host + "/sim0") && sub.gone.count(host + "/sim1"); }, 5s))
      << "instances still alive after the stop";
}

TEST_F(CompassdE2E, CheckConfigReportsErrors) {
  const std::string bad = dir + "/bad.toml";
  std::ofstream(bad) << "[[device]]\nname = \"x\"\nport = \"ttyUSB0\"\n[dds]\ndomain = \"zero\"\n";
  ChildProcess check({kBin + "/compassd", "--check-config", bad}, dir + "/check.out", dir + "/check.err");
  const auto st = check.wait(5s);
  ASSERT_TRUE(st);
  EXPECT_EQ(WEXITSTATUS(*st), 2);
  const std::string err = read_file(dir + "/check.err");
  EXPECT_NE(err.find(bad + ":3:8: device[0].port"), std::string::npos) << err;
  EXPECT_NE(err.find("dds.domain: expected an integer"), std::string::npos) << err;

  const std::string good = dir + "/good.toml";
  std::ofstream(good) << "[[device]]\nname = \"x\"\nport = \"/dev/ttyUSB0\"\n";
  ChildProcess ok({kBin + "/compassd", "--check-config", good}, dir + "/ok.out", dir + "/ok.err");
  const auto st2 = ok.wait(5s);
  ASSERT_TRUE(st2);
  EXPECT_EQ(WEXITSTATUS(*st2), 0) << read_file(dir + "/ok.err");

  // --config with errors never starts.
  ChildProcess run({kBin + "/compassd", "--config", bad}, dir + "/run.out", dir + "/run.err");
  const auto st3 = run.wait(5s);
  ASSERT_TRUE(st3);
  EXPECT_EQ(WEXITSTATUS(*st3), 2);
}

TEST_F(CompassdE2E, TcpLinkStreamsAndReconnects) {
  // compass-sim serving its device on loopback TCP, as ser2net would serve a real compass.
  const int port = 20000 + static_cast<int>(getpid() % 20000);
  const std::string config = dir + "/tcp.toml";
  std::ofstream(config) << "[[device]]\nname = \"net0\"\nport = \"tcp:127.0.0.1:" << port << "\"\n";
  auto sim = std::make_unique<ChildProcess>(
      std::vector<std::string>{kBin + "/compass-sim", "--link", "tcp:" + std::to_string(port), "--devices", "1", "--seed", "4"},
      dir + "/sim.out", dir + "/sim.err");
  ChildProcess daemon({kBin + "/compassd", "--config", config, "--hostname", host}, dir + "/compassd.out",
                      dir + "/compassd.err", {{"CYCLONEDDS_URI", kLoopback}});
  Subscriber sub;
  ASSERT_TRUE(wait_until([&] { return sub.streaming(host + "/net0"); }, 10s)) << read_file(dir + "/compassd.err");
  ASSERT_TRUE(wait_until([&] { sub.poll(); return sub.imus[host + "/net0"].size() > 100; }, 5s));
  sim->signal(SIGTERM);  // the server goes away: DISCONNECTED at once
  sim->wait(5s);
  ASSERT_TRUE(wait_until([&] { sub.poll(); return sub.status[host + "/net0"].link_state == compass_msg_DISCONNECTED; }, 3s));
  sim = std::make_unique<ChildProcess>(
      std::vector<std::string>{kBin + "/compass-sim", "--link", "tcp:" + std::to_string(port), "--devices", "1", "--seed", "4"},
      dir + "/sim2.out", dir + "/sim2.err");
  ASSERT_TRUE(wait_until([&] { return sub.streaming(host + "/net0"); }, 10s)) << read_file(dir + "/compassd.err");
  EXPECT_GE(sub.status[host + "/net0"].reconnects, 1u);
  daemon.signal(SIGTERM);
  EXPECT_TRUE(daemon.wait(5s));
}
