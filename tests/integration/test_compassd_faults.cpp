// Link faults injected by compass-sim (bit errors, dropped bytes, garbage bursts, unplug/replug
// every 2 s): compassd's counters rise, no damaged sample is published (every published RAW_IMU
// equals a sample the simulator generated, per its truth file), and every replug is followed by
// STREAMING again. Faults of the processes themselves: a killed simulator child is restarted, and
// a killed daemon's devices read as lost (NO_WRITERS), a stopped one's as removed (DISPOSED).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "child_process.hpp"
#include "test_env.hpp"
#include "subscriber.hpp"

using namespace compass::test;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {
// device → t_dev_us → accelerometer counts, and the boot number is ignored: each boot restarts
// device time, so rows are kept per (device, boot-ordinal) by watching t_dev_us go backwards.
using Counts = std::array<long, 6>;
std::map<std::string, std::vector<std::map<std::uint64_t, Counts>>> read_truth(const std::string& path) {
  std::map<std::string, std::vector<std::map<std::uint64_t, Counts>>> out;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string h; std::getline(hs, h, ',');) header.push_back(h);
  auto col = [&](const char* n) { return static_cast<std::size_t>(std::find(header.begin(), header.end(), n) - header.begin()); };
  const std::size_t c_dev = col("device"), c_t = col("t_dev_us"), c_a = col("acc_x_counts");
  std::map<std::string, std::uint64_t> last_t;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string v; std::getline(ss, v, ',');) f.push_back(v);
    if (f.size() < header.size()) continue;
    const std::uint64_t t = std::stoull(f[c_t]);
    auto& boots = out[f[c_dev]];
    if (boots.empty() || t < last_t[f[c_dev]]) boots.emplace_back();
    last_t[f[c_dev]] = t;
    Counts c{};
    for (std::size_t k = 0; k < 6; ++k) c[k] = std::stol(f[c_a + k]);
    boots.back()[t] = c;
  }
  return out;
}
}  // namespace

TEST(CompassdFaults, CountersRiseNoDamagedSampleAndStreamingAfterEveryReplug) {
  setenv("CYCLONEDDS_URI", kLoopback.c_str(), 1);
  const std::string dir = scratch_dir("compassd-faults");
  // Device ids carry the pid: other work trees may run this test on the same loopback domain.
  const std::string host = "flt" + std::to_string(getpid());
  ChildProcess daemon({kBin + "/compassd", "--simulate", "2", "--hostname", host, "--sim-arg=--seed", "--sim-arg=11",
                       "--sim-arg=--ber", "--sim-arg=5e-5", "--sim-arg=--drop-rate", "--sim-arg=1e-4",
                       "--sim-arg=--garbage-rate", "--sim-arg=1e-4", "--sim-arg=--unplug-every", "--sim-arg=2",
                       "--sim-arg=--truth", "--sim-arg=" + dir + "/truth.csv"},
                      dir + "/compassd.out", dir + "/compassd.err", {{"CYCLONEDDS_URI", kLoopback}});
  Subscriber sub;
  ASSERT_TRUE(wait_until([&] { return sub.streaming(host + "/sim0") && sub.streaming(host + "/sim1"); }, 10s))
      << read_file(dir + "/compassd.err");
  // Three unplug/replug cycles per device.
  ASSERT_TRUE(wait_until([&] {
    sub.poll();
    return sub.status[host + "/sim0"].reconnects >= 3 && sub.status[host + "/sim1"].reconnects >= 3;
  }, 15s)) << read_file(dir + "/compassd.err");
  ASSERT_TRUE(wait_until([&] { return sub.streaming(host + "/sim0") && sub.streaming(host + "/sim1"); }, 5s));
  daemon.signal(SIGTERM);
  ASSERT_TRUE(daemon.wait(5s));
  sub.poll();

  const auto truth = read_truth(dir + "/truth.csv");
  for (const char* name : {"sim0", "sim1"}) {
    const std::string id = host + "/" + name;
    const auto& st = sub.status[id];
    EXPECT_GT(st.crc_errors + st.cobs_errors, 0u) << id;
    EXPECT_GT(st.resyncs, 0u) << id;
    EXPECT_GT(st.frames_lost, 0u) << id;
    EXPECT_GT(st.sequence_gaps, 0u) << id;
    // Every DISCONNECTED is followed by a STREAMING.
    const auto& states = sub.states[id];
    int disconnects = 0, pending = 0;
    for (auto s : states) {
      if (s == compass_msg_DISCONNECTED) {
        ++disconnects;
        pending = 1;
      }
      if (s == compass_msg_STREAMING) pending = 0;
    }
    EXPECT_GE(disconnects, 3) << id;
    EXPECT_EQ(pending, 0) << id << " ended without STREAMING after a replug";

    // No damaged sample: each published RAW_IMU's counts are a sample the simulator generated.
    ASSERT_TRUE(truth.count(name));
    const double acc_scale = sub.info[id].accel_scale_m_s2;
    const double gyro_scale = sub.info[id].gyro_scale_rad_s;
    ASSERT_GT(acc_scale, 0.0);
    // Each replug is a reboot: device time restarts, in the truth file and in what was published.
    std::size_t checked = 0, unmatched = 0, boot = 0;
    std::uint64_t previous = 0;
    const auto& boots = truth.at(name);
    for (const auto& r : sub.imus[id]) {
      if (r.sample.device_time_us < previous) ++boot;
      previous = r.sample.device_time_us;
      // The simulator's truth file ends where it was stopped (its last boot may be cut short).
      if (boot >= boots.size() || boots[boot].empty() || r.sample.device_time_us > boots[boot].rbegin()->first) continue;
      // The frame's stamp and the truth's data-ready instant differ by up to a period (the firmware
      // stamps when it reads): any truth sample from 10 ms before to 1 ms after with these counts.
      bool same = false;
      const std::uint64_t t = r.sample.device_time_us;
      for (auto it = boots[boot].lower_bound(t > 10000 ? t - 10000 : 0); it != boots[boot].end() && it->first <= t + 1000 && !same; ++it) {
        bool equal = true;
        for (int k = 0; k < 3; ++k) {
          equal &= std::abs(r.sample.accel_m_s2[k] - it->second[static_cast<std::size_t>(k)] * acc_scale) < 1e-9;
          equal &= std::abs(r.sample.gyro_rad_s[k] - it->second[static_cast<std::size_t>(k) + 3] * gyro_scale) < 1e-12;
        }
        same = equal;
      }
      ++checked;
      if (!same) {
        if (unmatched < 3) {
          auto near = boots[boot].upper_bound(r.sample.device_time_us);
          std::string seen;
          if (near != boots[boot].begin()) {
            --near;
            seen = " nearest truth t " + std::to_string(near->first) + " counts";
            for (auto c : near->second) seen += " " + std::to_string(c);
            seen += " published";
            for (int k = 0; k < 3; ++k) seen += " " + std::to_string(r.sample.accel_m_s2[k] / acc_scale);
            for (int k = 0; k < 3; ++k) seen += " " + std::to_string(r.sample.gyro_rad_s[k] / gyro_scale);
          }
          ADD_FAILURE() << id << ": boot " << boot << ", no truth sample equals the one published at t_dev_us "
                        << r.sample.device_time_us << " (acc x " << r.sample.accel_m_s2[0] << ")" << seen;
        }
        ++unmatched;
      }
    }
    EXPECT_GT(checked, 500u) << id;
    EXPECT_EQ(unmatched, 0u) << id << ": published samples that the simulator never generated";
  }
  fs::remove_all(dir);
}

// The simulator child killed: compassd keeps running, says how the child ended, shows the device
// DISCONNECTED and streams it again from the restarted child.
TEST(CompassdFaults, ADeadSimulatorIsRestartedWhileItsDevicesShowDisconnected) {
  setenv("CYCLONEDDS_URI", kLoopback.c_str(), 1);
  const std::string dir = scratch_dir("compassd-simdeath");
  const std::string host = "sdd" + std::to_string(getpid());
  const std::string id = host + "/sim0";
  ChildProcess daemon({kBin + "/compassd", "--simulate", "1", "--hostname", host}, dir + "/compassd.out",
                      dir + "/compassd.err", {{"CYCLONEDDS_URI", kLoopback}});
  Subscriber sub;
  ASSERT_TRUE(wait_until([&] { return sub.streaming(id); }, 15s)) << read_file(dir + "/compassd.err");
  const std::string log = read_file(dir + "/compassd.err");
  const auto at = log.find("(pid ");
  ASSERT_NE(at, std::string::npos) << log;
  const pid_t sim = static_cast<pid_t>(std::stol(log.substr(at + 5)));
  ASSERT_GT(sim, 0);
  const std::size_t states_before = sub.states[id].size();
  ASSERT_EQ(kill(sim, SIGKILL), 0);
  ASSERT_TRUE(wait_until([&] {
    sub.poll();
    const auto& s = sub.states[id];
    return std::find(s.begin() + static_cast<std::ptrdiff_t>(states_before), s.end(), compass_msg_DISCONNECTED) != s.end();
  }, 10s)) << read_file(dir + "/compassd.err");
  ASSERT_TRUE(wait_until([&] { return sub.streaming(id); }, 15s)) << read_file(dir + "/compassd.err");
  EXPECT_TRUE(daemon.running());
  const std::string after = read_file(dir + "/compassd.err");
  EXPECT_NE(after.find("compass-sim killed by signal 9 (SIGKILL)"), std::string::npos) << after;
  EXPECT_EQ(after.find("16384"), std::string::npos) << "a raw wait status was printed";
  daemon.signal(SIGTERM);
  const auto st = daemon.wait(10s);
  EXPECT_TRUE(st && WIFEXITED(*st) && WEXITSTATUS(*st) == 0);
  fs::remove_all(dir);
}

// How a daemon leaves decides what readers see: SIGKILL (a crash) is a lost writer, its devices
// NOT_ALIVE_NO_WRITERS after the liveliness lease; SIGTERM is a clean stop, its devices DISPOSED.
TEST(CompassdFaults, AKilledDaemonsDevicesHaveNoWritersACleanStopDisposesThem) {
  setenv("CYCLONEDDS_URI", kLoopback.c_str(), 1);
  const std::string dir = scratch_dir("compassd-leave");
  Subscriber sub;
  for (const int sig : {SIGKILL, SIGTERM}) {
    const std::string host = (sig == SIGKILL ? "kil" : "trm") + std::to_string(getpid());
    const std::string id = host + "/sim0";
    ChildProcess daemon({kBin + "/compassd", "--simulate", "1", "--hostname", host}, dir + "/compassd.out",
                        dir + "/compassd.err", {{"CYCLONEDDS_URI", kLoopback}});
    ASSERT_TRUE(wait_until([&] { return sub.streaming(id); }, 15s)) << read_file(dir + "/compassd.err");
    const std::string log = read_file(dir + "/compassd.err");
    const pid_t sim = log.find("(pid ") == std::string::npos ? -1 : static_cast<pid_t>(std::stol(log.substr(log.find("(pid ") + 5)));
    const auto t0 = std::chrono::steady_clock::now();
    daemon.signal(sig);
    daemon.wait(10s);
    // A killed daemon cannot stop its simulator; it must not outlive the test.
    if (sim > 0 && !wait_until([&] { return kill(sim, 0) != 0; }, 5s)) kill(sim, SIGKILL);
    ASSERT_TRUE(wait_until([&] {
      sub.poll();
      return sub.gone.count(id) > 0;
    }, 20s)) << strsignal(sig);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("compassd %s: its device not alive after %.2f s (instance state %d)\n", strsignal(sig), seconds,
                static_cast<int>(sub.instance_state[id]));
    EXPECT_EQ(sub.instance_state[id], sig == SIGKILL ? DDS_IST_NOT_ALIVE_NO_WRITERS : DDS_IST_NOT_ALIVE_DISPOSED)
        << strsignal(sig);
  }
  fs::remove_all(dir);
}
