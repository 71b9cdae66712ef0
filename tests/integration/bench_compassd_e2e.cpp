// End-to-end latency and daemon CPU for 1 to 256 simulated compasses at the default rates:
// compass-sim --load-generator (ptys) → compassd → a subscriber in this process (another process
// than the daemon). The load generator replays one recorded compass on every link, so the CPU it
// takes is small beside the daemon's and is printed too (loadgen_cpu_cores).
// Latency: the subscriber's receive time (CLOCK_REALTIME) minus the sample's sample_time_ns (the
// device timestamp mapped to host time by compassd's clock model), p50/p99 over a 5 s window of
// RAW_IMU samples; and minus host_receive_time_ns (compassd's own share). CPU: utime+stime of the
// process over the window / wall time (1.0 = one core). frames_lost: what the daemon's decoders
// counted missing over the window (DeviceStatus, published once a second). imu_samples_per_s counts
// what arrived in the window, a backlog of the seconds before included; imu_made_in_window_per_s
// only the samples stamped (sample_time_ns) inside it, so a daemon that falls behind shows there.
// daemon_to_arrival_*: the same from compassd's read to the moment Cyclone hands the sample to this
// process (a listener on a reader of its own), without the polling loop's cadence and backlog.
// sub_wait_over_1ms_share: the share of the window in which a sample arriving would wait more than
// 1 ms for this process's next poll (the sum of every gap between polls beyond its first 1 ms, over
// the window): above 0.01 the subscriber's own scheduling puts the p99 above 1 ms, whatever the
// daemon does.
// The baseline, measured in the same row before the daemon: the same byte streams read, decoded,
// mapped to samples and published by a bare loop (this program with --baseline-publisher: no
// sessions, no clock model, no host fusion, no status), its CPU and latency as baseline_*.
// Printed, never asserted. COMPASSD=PATH measures another compassd build (e.g. an older one) with
// the same load generator, baseline and subscriber. LOAD_WRITE_US=N has the load generator write
// every N µs instead of every millisecond (--load-write-us): the frames of the devices then come
// at their own times rather than all in the same millisecond ticks.
// BM_SecurityCost: the same for 8 devices (load generator too), plain against DDS Security
// (compass-pki identities).
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <sys/epoll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>

#include "bridge/device_publisher.hpp"
#include "bridge/sample_mapper.hpp"
#include "child_process.hpp"
#include "protocol/codec.hpp"
#include "test_env.hpp"
#include "subscriber.hpp"

using namespace compass;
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

// The compass-sim a compassd started (its child), or -1.
pid_t child_named(pid_t parent, const std::string& comm) {
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.empty() || !std::isdigit(static_cast<unsigned char>(name[0]))) continue;
    std::ifstream in(e.path() / "stat");
    std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto open = s.find('('), close = s.rfind(')');
    if (open == std::string::npos || close == std::string::npos || close + 4 > s.size()) continue;
    std::stringstream rest(s.substr(close + 2));
    std::string state;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (ppid == parent && s.substr(open + 1, close - open - 1) == comm) return static_cast<pid_t>(std::stol(name));
  }
  return -1;
}

// Sum over this run's devices of what the decoders counted missing (their newest DeviceStatus).
std::uint64_t frames_lost(const Subscriber& sub, const std::string& host) {
  std::uint64_t n = 0;
  for (const auto& [id, st] : sub.status) {
    if (id.rfind(host + "/", 0) == 0) n += st.frames_lost;
  }
  return n;
}

// RAW_IMU samples of one host stamped as Cyclone delivers them to this process, between start()
// and stop(): the listener runs on the Cyclone thread that delivers the sample, so no poll of ours
// delays the stamp.
class ArrivalStamps {
 public:
  ArrivalStamps(const bridge::BridgeDomain& domain, const std::string& host) : prefix_(host + "/") {
    dds_listener_t* listener = dds_create_listener(this);
    dds_lset_data_available(listener, [](dds_entity_t rd, void* self) { static_cast<ArrivalStamps*>(self)->take(rd); });
    reader_ = dds_create_reader(domain.participant().handle(), domain.raw_imu().handle(), deep_telemetry_reader().get(),
                                listener);
    dds_delete_listener(listener);
  }
  ~ArrivalStamps() {
    if (reader_ > 0) dds_delete(reader_);
  }
  ArrivalStamps(const ArrivalStamps&) = delete;
  ArrivalStamps& operator=(const ArrivalStamps&) = delete;

  void start() { recording_ = true; }
  std::vector<double> stop() {
    recording_ = false;
    std::lock_guard lock(mutex_);
    return latencies_ms_;
  }

 private:
  void take(dds_entity_t rd) {
    void* samples[32] = {nullptr};
    dds_sample_info_t infos[32];
    for (;;) {
      const dds_return_t n = dds_take(rd, samples, infos, 32, 32);
      if (n <= 0) return;
      const std::int64_t now = realtime_ns();
      if (recording_) {
        std::lock_guard lock(mutex_);
        for (dds_return_t i = 0; i < n; ++i) {
          const auto* imu = static_cast<const compass_msg_RawImu*>(samples[i]);
          if (infos[i].valid_data && std::strncmp(imu->device_id, prefix_.c_str(), prefix_.size()) == 0) {
            latencies_ms_.push_back(static_cast<double>(now - imu->host_receive_time_ns) * 1e-6);
          }
        }
      }
      (void)dds_return_loan(rd, samples, n);
      if (n < 32) return;
    }
  }

  const std::string prefix_;
  dds_entity_t reader_ = -1;
  std::atomic<bool> recording_{false};
  std::mutex mutex_;
  std::vector<double> latencies_ms_;
};

struct Window {
  double wall_s = 0, cpu_cores = 0, loadgen_cpu_cores = 0, imu_per_s = 0, imu_made_per_s = 0, e2e_p50_ms = 0,
         e2e_p99_ms = 0, to_sub_p50_ms = 0, to_sub_p99_ms = 0, to_arrival_p50_ms = 0, to_arrival_p99_ms = 0,
         sub_wait_over_1ms_share = 0;
};

// Waits until every device of `host` delivers RAW_IMU samples, lets them settle, then measures
// over 5 s: the CPU of `measured` and `loadgen`, the rate and latency of the samples received.
std::optional<Window> measure(Subscriber& sub, const std::string& host, int devices, pid_t measured, pid_t loadgen,
                              std::chrono::seconds settle, std::string& error) {
  const auto give_up = std::chrono::steady_clock::now() + 60s;
  for (int i = 0; i < devices; ++i) {
    const std::string id = host + "/sim" + std::to_string(i);
    while (sub.imus[id].empty()) {
      if (std::chrono::steady_clock::now() > give_up) {
        error = id + " sent no RAW_IMU within 60 s";
        return std::nullopt;
      }
      sub.poll();
      std::this_thread::sleep_for(20ms);
    }
  }
  ArrivalStamps arrivals(sub.domain(), host);
  // Polled while settling, as in the window: taking the backlog of the whole settle time at once
  // keeps this process busy for a tenth of a second or more, and every sample arriving meanwhile
  // would count that wait.
  for (const auto settled = std::chrono::steady_clock::now() + settle; std::chrono::steady_clock::now() < settled;) {
    sub.poll();
    for (auto& [id, v] : sub.imus) v.clear();
    std::this_thread::sleep_for(200us);
  }
  const double cpu0 = cpu_seconds(measured), gen0 = loadgen > 0 ? cpu_seconds(loadgen) : 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  const std::int64_t made_from_ns = realtime_ns();
  arrivals.start();
  auto last_poll = t0;
  std::chrono::duration<double> waits_over_1ms{0};
  while (std::chrono::steady_clock::now() - t0 < 5s) {
    const auto polling = std::chrono::steady_clock::now();  // what poll() stamps the samples with
    if (polling - last_poll > 1ms) waits_over_1ms += polling - last_poll - 1ms;
    last_poll = polling;
    sub.poll();
    std::this_thread::sleep_for(200us);
  }
  const std::int64_t made_to_ns = realtime_ns();
  const std::vector<double> arrival_ms = arrivals.stop();
  Window w;
  w.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  w.cpu_cores = (cpu_seconds(measured) - cpu0) / w.wall_s;
  w.loadgen_cpu_cores = loadgen > 0 ? (cpu_seconds(loadgen) - gen0) / w.wall_s : 0.0;
  w.sub_wait_over_1ms_share = waits_over_1ms.count() / w.wall_s;
  std::vector<double> e2e_ms, to_sub_ms;
  std::size_t made_in_window = 0;
  for (const auto& [id, v] : sub.imus) {
    if (id.rfind(host + "/", 0) != 0) continue;  // another run's devices
    for (const auto& r : v) {
      made_in_window += r.sample.sample_time_ns >= made_from_ns && r.sample.sample_time_ns < made_to_ns;
      e2e_ms.push_back(static_cast<double>(r.received_ns - r.sample.sample_time_ns) * 1e-6);
      to_sub_ms.push_back(static_cast<double>(r.received_ns - r.sample.host_receive_time_ns) * 1e-6);
    }
  }
  w.imu_per_s = static_cast<double>(to_sub_ms.size()) / w.wall_s;
  w.imu_made_per_s = static_cast<double>(made_in_window) / w.wall_s;
  w.e2e_p50_ms = percentile(e2e_ms, 0.5);
  w.e2e_p99_ms = percentile(e2e_ms, 0.99);
  w.to_sub_p50_ms = percentile(to_sub_ms, 0.5);
  w.to_sub_p99_ms = percentile(to_sub_ms, 0.99);
  w.to_arrival_p50_ms = percentile(arrival_ms, 0.5);
  w.to_arrival_p99_ms = percentile(arrival_ms, 0.99);
  return w;
}

// LOAD_WRITE_US, or empty: the load generator's default.
std::string load_write_us() {
  const char* w = std::getenv("LOAD_WRITE_US");
  return w != nullptr ? std::string(w) : std::string();
}

// The baseline's load generator and publisher (this program, --baseline-publisher) for `devices`.
std::optional<Window> measure_baseline(Subscriber& sub, int devices, const std::string& dir, std::string& error) {
  const std::string host = "base" + std::to_string(getpid()) + "n" + std::to_string(devices);
  const std::string ptys = dir + "/baseline-ptys";
  fs::create_directories(ptys);
  std::vector<std::string> gen_args = {kBin + "/compass-sim", "--load-generator", "--link", "pty", "--devices",
                                       std::to_string(devices), "--pty-dir", ptys};
  if (const std::string w = load_write_us(); !w.empty()) gen_args.insert(gen_args.end(), {"--load-write-us", w});
  ChildProcess gen(gen_args,
                   dir + "/loadgen.out", dir + "/loadgen.err");
  for (int i = 0; i < devices; ++i) {
    if (!wait_until([&] { return fs::exists(ptys + "/sim" + std::to_string(i)); }, 30s)) {
      error = "the load generator made no pty for sim" + std::to_string(i);
      return std::nullopt;
    }
  }
  ChildProcess pub({kBin + "/bench_compassd_e2e", "--baseline-publisher", std::to_string(devices), ptys, host},
                   dir + "/baseline.out", dir + "/baseline.err", {{"CYCLONEDDS_URI", kLoopback}});
  auto w = measure(sub, host, devices, pub.pid(), gen.pid(), 1s, error);
  pub.signal(SIGTERM);
  pub.wait(10s);
  gen.signal(SIGTERM);
  gen.wait(10s);
  return w;
}

void BM_EndToEnd(benchmark::State& state) {
  const int devices = static_cast<int>(state.range(0));
  setenv("CYCLONEDDS_URI", kLoopback.c_str(), 1);
  const std::string dir = scratch_dir("compassd-bench");
  for (auto _ : state) {
    Subscriber sub;
    std::string error;
    const auto baseline = measure_baseline(sub, devices, dir, error);
    if (!baseline) {
      state.SkipWithError(("baseline: " + error).c_str());
      return;
    }
    const std::string host = "bench" + std::to_string(getpid()) + "n" + std::to_string(devices);
    const char* other = std::getenv("COMPASSD");
    std::vector<std::string> daemon_args = {other && *other ? std::string(other) : kBin + "/compassd", "--simulate",
                                            std::to_string(devices), "--sim-arg=--load-generator", "--hostname", host,
                                            "--log-level", "warn"};
    if (const std::string w = load_write_us(); !w.empty()) daemon_args.push_back("--sim-arg=--load-write-us=" + w);
    ChildProcess daemon(daemon_args,
                        dir + "/compassd.out", dir + "/compassd.err", {{"CYCLONEDDS_URI", kLoopback}});
    const auto give_up = std::chrono::steady_clock::now() + 60s;
    auto all_streaming = [&] {
      for (int i = 0; i < devices; ++i) {
        if (!sub.streaming(host + "/sim" + std::to_string(i))) return false;
      }
      return true;
    };
    while (!all_streaming()) {
      if (std::chrono::steady_clock::now() > give_up) {
        state.SkipWithError("not every device reached STREAMING within 60 s");
        return;
      }
      std::this_thread::sleep_for(20ms);
    }
    const pid_t loadgen = child_named(daemon.pid(), "compass-sim");
    const std::uint64_t lost0 = frames_lost(sub, host);
    // 2 s to let the clock models settle.
    const auto w = measure(sub, host, devices, daemon.pid(), loadgen, 2s, error);
    if (!w) {
      state.SkipWithError(error.c_str());
      return;
    }
    std::this_thread::sleep_for(1100ms);  // the DeviceStatus that covers the end of the window
    sub.poll();
    const std::uint64_t lost = frames_lost(sub, host) - lost0;
    state.SetIterationTime(w->wall_s);
    state.counters["devices"] = devices;
    state.counters["imu_samples_per_s"] = w->imu_per_s;
    state.counters["imu_made_in_window_per_s"] = w->imu_made_per_s;
    state.counters["expected_per_s"] = 224.2 * devices;
    state.counters["e2e_p50_ms"] = w->e2e_p50_ms;
    state.counters["e2e_p99_ms"] = w->e2e_p99_ms;
    state.counters["daemon_to_sub_p50_ms"] = w->to_sub_p50_ms;
    state.counters["daemon_to_sub_p99_ms"] = w->to_sub_p99_ms;
    state.counters["daemon_cpu_cores"] = w->cpu_cores;
    state.counters["frames_lost"] = static_cast<double>(lost);
    state.counters["loadgen_cpu_cores"] = w->loadgen_cpu_cores;
    state.counters["baseline_cpu_cores"] = baseline->cpu_cores;
    state.counters["baseline_to_sub_p99_ms"] = baseline->to_sub_p99_ms;
    state.counters["daemon_to_arrival_p50_ms"] = w->to_arrival_p50_ms;
    state.counters["daemon_to_arrival_p99_ms"] = w->to_arrival_p99_ms;
    state.counters["baseline_to_arrival_p99_ms"] = baseline->to_arrival_p99_ms;
    state.counters["sub_wait_over_1ms_share"] = w->sub_wait_over_1ms_share;
    state.counters["baseline_sub_wait_over_1ms_share"] = baseline->sub_wait_over_1ms_share;
    state.counters["baseline_imu_samples_per_s"] = baseline->imu_per_s;
    state.counters["baseline_loadgen_cpu_cores"] = baseline->loadgen_cpu_cores;
    // A RAW_IMU frame (15 + 17 bytes) takes 1.39 ms on the 230400 baud line by itself.
    state.counters["line_floor_ms"] = 32.0 * 10.0 / 230400.0 * 1e3;
    daemon.signal(SIGTERM);
    daemon.wait(10s);
  }
  fs::remove_all(dir);
}
BENCHMARK(BM_EndToEnd)
    ->Arg(1)->Arg(8)->Arg(32)->Arg(64)->Arg(128)->Arg(256)
    ->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

// The cost of DDS Security, side by side: 8 devices, plain loopback against authenticated and
// encrypted (compass-pki loopback identities: the daemon's for compassd, a viewer's for the
// subscriber). Latency here is compassd's receive time to the subscriber's (host_receive_time_ns).
void BM_SecurityCost(benchmark::State& state) {
  const bool secured = state.range(0) != 0;
  constexpr int kDevices = 8;
  const std::string dir = scratch_dir(secured ? "compassd-bench-sec" : "compassd-bench-plain");
  std::string daemon_uri = kLoopback, sub_uri = kLoopback;
  std::vector<std::string> args = {kBin + "/compassd", "--simulate", std::to_string(kDevices), "--sim-arg=--load-generator",
                                   "--log-level", "warn"};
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
    const auto give_up = std::chrono::steady_clock::now() + 60s;
    for (int i = 0; i < kDevices; ++i) {
      while (!sub.streaming(host + "/sim" + std::to_string(i))) {
        if (std::chrono::steady_clock::now() > give_up) {
          state.SkipWithError("not every device reached STREAMING within 60 s");
          return;
        }
        std::this_thread::sleep_for(20ms);
      }
    }
    std::this_thread::sleep_for(2s);
    sub.poll();
    for (auto& [id, v] : sub.imus) v.clear();
    const double cpu0 = cpu_seconds(daemon.pid());
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - t0 < 5s) {
      sub.poll();
      std::this_thread::sleep_for(200us);
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = (cpu_seconds(daemon.pid()) - cpu0) / wall;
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
// --baseline-publisher N PTY_DIR HOST: the floor compassd is compared with. Reads PTY_DIR/sim0..N-1,
// decodes, maps to samples and publishes them as HOST/simI, nothing else, until SIGTERM.
volatile std::sig_atomic_t g_stop = 0;

int baseline_publisher(int devices, const std::string& ptys, const std::string& host) {
  std::signal(SIGTERM, [](int) { g_stop = 1; });
  bridge::BridgeDomain domain;
  struct Device {
    int fd = -1;
    protocol::Decoder decoder;
    std::unique_ptr<bridge::SampleMapper> mapper;
    std::unique_ptr<bridge::DevicePublisher> publisher;
  };
  std::vector<Device> d(static_cast<std::size_t>(devices));
  const int ep = epoll_create1(EPOLL_CLOEXEC);
  protocol::Encoder encoder;
  for (int i = 0; i < devices; ++i) {
    Device& x = d[static_cast<std::size_t>(i)];
    const std::string name = "sim" + std::to_string(i), id = host + "/" + name;
    x.fd = ::open((ptys + "/" + name).c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (x.fd < 0) {
      std::fprintf(stderr, "baseline: cannot open %s/%s: %s\n", ptys.c_str(), name.c_str(), std::strerror(errno));
      return 1;
    }
    termios t{};
    tcgetattr(x.fd, &t);
    cfmakeraw(&t);
    tcsetattr(x.fd, TCSANOW, &t);
    bridge::SampleMapperSettings ms;
    ms.device_id = id;
    ms.device_name = name;
    ms.hostname = host;
    x.mapper = std::make_unique<bridge::SampleMapper>(ms);
    bridge::DevicePublisherSettings ps;
    ps.device_id = id;
    x.publisher = std::make_unique<bridge::DevicePublisher>(domain, ps);
    std::uint8_t frame[protocol::kMaxWireSize];
    const std::size_t n = encoder.encode(protocol::GetInfo{}, 0, frame, sizeof frame);
    if (::write(x.fd, frame, n) < 0) std::fprintf(stderr, "baseline: GET_INFO to %s: %s\n", name.c_str(), std::strerror(errno));
    epoll_event ev{};
    ev.events = EPOLLIN;
    ev.data.u32 = static_cast<std::uint32_t>(i);
    epoll_ctl(ep, EPOLL_CTL_ADD, x.fd, &ev);
  }
  std::uint8_t buf[4096];
  epoll_event events[64];
  while (!g_stop) {
    const int n = epoll_wait(ep, events, 64, 100);
    for (int k = 0; k < n; ++k) {
      Device& x = d[events[k].data.u32];
      const ssize_t got = ::read(x.fd, buf, sizeof buf);
      if (got <= 0) continue;
      const std::int64_t now = realtime_ns();
      x.decoder.feed(buf, static_cast<std::size_t>(got), [&](const protocol::Message& m) {
        bridge::MappedSample sample = x.mapper->map(m, now);
        std::visit(
            [&](auto& s) {
              using T = std::decay_t<decltype(s)>;
              if constexpr (std::is_same_v<T, compass_msg_RawImu> || std::is_same_v<T, compass_msg_RawMag> ||
                            std::is_same_v<T, compass_msg_Attitude> || std::is_same_v<T, compass_msg_Environment> ||
                            std::is_same_v<T, compass_msg_DeviceInfo>) {
                x.publisher->publish(s);
              }
            },
            sample);
      });
    }
  }
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc == 5 && std::string(argv[1]) == "--baseline-publisher") {
    return baseline_publisher(std::atoi(argv[2]), argv[3], argv[4]);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
