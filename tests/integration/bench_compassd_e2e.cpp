// End-to-end latency and daemon CPU for 1, 8 and 32 simulated compasses at the default rates:
// compass-sim (ptys) → compassd → a subscriber in this process (another process than the daemon).
// Latency: the subscriber's receive time (CLOCK_REALTIME) minus the sample's sample_time_ns (the
// device timestamp mapped to host time by compassd's clock model), p50/p99 over a 5 s window of
// RAW_IMU samples; and minus host_receive_time_ns (compassd's own share). CPU: compassd's
// utime+stime over the window / wall time (1.0 = one core). Printed, never asserted.
// BM_SecurityCost: the same for 8 devices, plain against DDS Security (compass-pki identities).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "child_process.hpp"
#include "test_env.hpp"
#include "subscriber.hpp"

using namespace compass::test;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {
double cpu_seconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto close = s.rfind(')');
  if (close == std::string::npos) return 0.0;
  std::stringstream rest(s.substr(close + 2));
  std::string f;
  std::vector<std::string> fields;
  while (rest >> f) fields.push_back(f);
  if (fields.size() < 13) return 0.0;
  // fields[0] is state (field 3); utime and stime are fields 14 and 15.
  return (std::stod(fields[11]) + std::stod(fields[12])) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

// Waits until every one of `devices` simulated compasses of `host` streams; false after the timeout.
bool all_streaming(Subscriber& sub, const std::string& host, int devices, std::chrono::seconds timeout) {
  const auto give_up = std::chrono::steady_clock::now() + timeout;
  for (int i = 0; i < devices; ++i) {
    while (!sub.streaming(host + "/sim" + std::to_string(i))) {
      if (std::chrono::steady_clock::now() > give_up) return false;
      std::this_thread::sleep_for(20ms);
    }
  }
  return true;
}

struct Window {
  double wall_s;
  double daemon_cpu_cores;
};

// After 2 s for the clock models to settle, 5 s of samples (sub.imus holds only those) and the
// daemon's CPU over them.
Window measure(Subscriber& sub, pid_t daemon) {
  std::this_thread::sleep_for(2s);
  sub.poll();
  for (auto& [id, v] : sub.imus) v.clear();
  const double cpu0 = cpu_seconds(daemon);
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < 5s) {
    sub.poll();
    std::this_thread::sleep_for(200us);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {wall, (cpu_seconds(daemon) - cpu0) / wall};
}

void BM_EndToEnd(benchmark::State& state) {
  const int devices = static_cast<int>(state.range(0));
  setenv("CYCLONEDDS_URI", kLoopback.c_str(), 1);
  const std::string dir = scratch_dir("compassd-bench");
  for (auto _ : state) {
    const std::string host = "bench" + std::to_string(getpid());
    ChildProcess daemon({kBin + "/compassd", "--simulate", std::to_string(devices), "--hostname", host, "--log-level", "warn"},
                        dir + "/compassd.out", dir + "/compassd.err", {{"CYCLONEDDS_URI", kLoopback}});
    Subscriber sub;
    if (!all_streaming(sub, host, devices, 30s)) {
      state.SkipWithError("not every device reached STREAMING within 30 s");
      return;
    }
    const auto [wall, cpu] = measure(sub, daemon.pid());
    std::vector<double> e2e_ms, daemon_ms;
    std::size_t samples = 0;
    for (const auto& [id, v] : sub.imus) {
      if (id.rfind(host + "/", 0) != 0) continue;  // another run's devices
      for (const auto& r : v) {
        e2e_ms.push_back(static_cast<double>(r.received_ns - r.sample.sample_time_ns) * 1e-6);
        daemon_ms.push_back(static_cast<double>(r.received_ns - r.sample.host_receive_time_ns) * 1e-6);
        ++samples;
      }
    }
    state.SetIterationTime(wall);
    state.counters["devices"] = devices;
    state.counters["imu_samples_per_s"] = static_cast<double>(samples) / wall;
    state.counters["expected_per_s"] = 224.2 * devices;
    state.counters["e2e_p50_ms"] = percentile(e2e_ms, 0.5);
    state.counters["e2e_p99_ms"] = percentile(e2e_ms, 0.99);
    state.counters["daemon_to_sub_p50_ms"] = percentile(daemon_ms, 0.5);
    state.counters["daemon_to_sub_p99_ms"] = percentile(daemon_ms, 0.99);
    state.counters["daemon_cpu_cores"] = cpu;
    // Baseline: a RAW_IMU frame (15 + 17 bytes) takes 1.39 ms on the 230400 baud line by itself.
    state.counters["line_floor_ms"] = 32.0 * 10.0 / 230400.0 * 1e3;
    daemon.signal(SIGTERM);
    daemon.wait(10s);
  }
  fs::remove_all(dir);
}
BENCHMARK(BM_EndToEnd)->Arg(1)->Arg(8)->Arg(32)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

// The cost of DDS Security, side by side: 8 devices, plain loopback against authenticated and
// encrypted (compass-pki loopback identities: the daemon's for compassd, a viewer's for the
// subscriber). Latency here is compassd's receive time to the subscriber's (host_receive_time_ns).
void BM_SecurityCost(benchmark::State& state) {
  const bool secured = state.range(0) != 0;
  constexpr int kDevices = 8;
  const std::string dir = scratch_dir(secured ? "compassd-bench-sec" : "compassd-bench-plain");
  std::string daemon_uri = kLoopback, sub_uri = kLoopback;
  std::vector<std::string> args = {kBin + "/compassd", "--simulate", std::to_string(kDevices), "--log-level", "warn"};
  if (secured) {
    const std::string pki = kBin + "/compass-pki", keys = dir + "/keys";
    if (std::system((pki + " init " + keys + " >/dev/null && " + pki + " issue " + keys +
                     " bow --role daemon --loopback >/dev/null && " + pki + " issue " + keys +
                     " look --role viewer --loopback >/dev/null").c_str()) != 0) {
      state.SkipWithError("compass-pki failed");
      return;
    }
    std::ofstream(dir + "/compassd.toml") << "[dds]\nsecurity = \"" << keys << "/bow\"\n";
    args.insert(args.end(), {"--config", dir + "/compassd.toml"});
    daemon_uri.clear();  // the identity's profile
    sub_uri = "file://" + keys + "/look/cyclonedds.xml";
  }
  for (auto _ : state) {
    const std::string host = (secured ? "bsec" : "bpln") + std::to_string(getpid());
    args.insert(args.end(), {"--hostname", host});
    setenv("CYCLONEDDS_URI", sub_uri.c_str(), 1);
    ChildProcess daemon(args, dir + "/compassd.out", dir + "/compassd.err", {{"CYCLONEDDS_URI", daemon_uri}});
    Subscriber sub;
    if (!all_streaming(sub, host, kDevices, 60s)) {
      state.SkipWithError("not every device reached STREAMING within 60 s");
      return;
    }
    const auto [wall, cpu] = measure(sub, daemon.pid());
    std::vector<double> daemon_ms;
    for (const auto& [id, v] : sub.imus) {
      if (id.rfind(host + "/", 0) != 0) continue;
      for (const auto& r : v) daemon_ms.push_back(static_cast<double>(r.received_ns - r.sample.host_receive_time_ns) * 1e-6);
    }
    state.SetIterationTime(wall);
    state.counters["secured"] = secured ? 1 : 0;
    state.counters["imu_samples_per_s"] = static_cast<double>(daemon_ms.size()) / wall;
    state.counters["expected_per_s"] = 224.2 * kDevices;
    state.counters["daemon_to_sub_p50_ms"] = percentile(daemon_ms, 0.5);
    state.counters["daemon_to_sub_p99_ms"] = percentile(daemon_ms, 0.99);
    state.counters["daemon_cpu_cores"] = cpu;
    daemon.signal(SIGTERM);
    daemon.wait(10s);
  }
  unsetenv("CYCLONEDDS_URI");
  fs::remove_all(dir);
}
BENCHMARK(BM_SecurityCost)->Arg(0)->Arg(1)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);
}  // namespace

BENCHMARK_MAIN();
