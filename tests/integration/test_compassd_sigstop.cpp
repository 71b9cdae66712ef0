// A subscriber stopped with SIGSTOP for 10 s (a compass-echo process reading sim0 and every other
// topic) changes no other reader's sequence or latency: this process keeps receiving both
// devices' RAW_IMU without a gap, with the same latency as before the stop.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>

#include "child_process.hpp"
#include "test_env.hpp"
#include "subscriber.hpp"

using namespace compass::test;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {
struct Window {
  std::vector<double> latency_ms;  // subscriber receive time − sample_time
  std::size_t samples = 0, gaps = 0;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

// Collects RAW_IMU of `ids` for `duration`, polling every millisecond.
std::map<std::string, Window> collect(Subscriber& sub, const std::vector<std::string>& ids, std::chrono::milliseconds duration) {
  std::map<std::string, Window> out;
  std::map<std::string, std::size_t> seen;
  for (const auto& id : ids) {
    sub.poll();
    seen[id] = sub.imus[id].size();
  }
  const auto end = std::chrono::steady_clock::now() + duration;
  while (std::chrono::steady_clock::now() < end) {
    sub.poll();
    std::this_thread::sleep_for(1ms);
  }
  for (const auto& id : ids) {
    const auto& v = sub.imus[id];
    Window& w = out[id];
    for (std::size_t i = seen[id]; i < v.size(); ++i) {
      ++w.samples;
      w.latency_ms.push_back(static_cast<double>(v[i].received_ns - v[i].sample.sample_time_ns) * 1e-6);
      if (i > 0) {
        const auto step = static_cast<std::uint16_t>(v[i].sample.frame_seq - v[i - 1].sample.frame_seq);
        if (step == 0 || step >= 16) ++w.gaps;
      }
    }
  }
  return out;
}
}  // namespace

TEST(CompassdSigstop, StoppedSubscriberChangesNothingForOthers) {
  setenv("CYCLONEDDS_URI", kLoopback.c_str(), 1);
  const std::string dir = scratch_dir("compassd-sigstop");
  // Device ids carry the pid: other work trees may run this test on the same loopback domain.
  const std::string host = "stp" + std::to_string(getpid());
  ChildProcess daemon({kBin + "/compassd", "--simulate", "2", "--hostname", host, "--sim-arg=--seed", "--sim-arg=5"},
                      dir + "/compassd.out", dir + "/compassd.err", {{"CYCLONEDDS_URI", kLoopback}});
  Subscriber sub;
  const std::vector<std::string> ids = {host + "/sim0", host + "/sim1"};
  const auto start = std::chrono::steady_clock::now();
  while (!(sub.streaming(ids[0]) && sub.streaming(ids[1]))) {
    ASSERT_LT(std::chrono::steady_clock::now() - start, 10s) << read_file(dir + "/compassd.err");
    std::this_thread::sleep_for(10ms);
  }
  ChildProcess echo({kBin + "/compass-echo", "--topic", "all", "--json", "--device", ids[0]}, dir + "/echo.out", dir + "/echo.err",
                    {{"CYCLONEDDS_URI", kLoopback}});
  std::this_thread::sleep_for(1500ms);  // discovery; the echo prints
  ASSERT_TRUE(echo.running()) << read_file(dir + "/echo.err");
  const auto before = collect(sub, ids, 3s);
  echo.signal(SIGSTOP);
  const auto during = collect(sub, ids, 10s);
  sub.poll();
  for (const auto& id : ids) {
    const Window& b = before.at(id);
    const Window& d = during.at(id);
    const double p50b = percentile(b.latency_ms, 0.5), p99b = percentile(b.latency_ms, 0.99);
    const double p50d = percentile(d.latency_ms, 0.5), p99d = percentile(d.latency_ms, 0.99);
    std::printf("%s: before %zu samples p50 %.2f ms p99 %.2f ms; echo stopped: %zu samples p50 %.2f ms p99 %.2f ms\n",
                id.c_str(), b.samples, p50b, p99b, d.samples, p50d, p99d);
    EXPECT_GT(d.samples, 2000u) << id << ": 224 Hz for 10 s";
    EXPECT_EQ(d.gaps, 0u) << id;
    EXPECT_EQ(b.gaps, 0u) << id;
    // A writer held up by the stopped reader would add its whole stop (seconds), lose samples and
    // leave gaps; a loaded 2-core CI machine adds scheduling stalls (p99 ~820 ms seen with a build
    // beside ctest -j2), so the p99 bound sits between the two.
    EXPECT_LT(p50d, p50b + 10.0) << id;
    EXPECT_LT(p99d, std::max(3.0 * p99b, 2000.0)) << id;
    EXPECT_EQ(sub.status[id].sequence_gaps, 0u) << id;
    EXPECT_EQ(sub.status[id].link_state, compass_msg_STREAMING) << id;
  }
  // A clean stop does not wait long for the stopped reader's acks (writer linger is bounded).
  const auto t_stop = std::chrono::steady_clock::now();
  daemon.signal(SIGTERM);
  const auto st = daemon.wait(10s);
  EXPECT_TRUE(st && WIFEXITED(*st) && WEXITSTATUS(*st) == 0) << "compassd did not stop with a stopped subscriber";
  std::printf("compassd stopped %.2f s after SIGTERM with a SIGSTOPped subscriber\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t_stop).count());
  echo.signal(SIGCONT);
  echo.signal(SIGTERM);
  echo.wait(3s);
  fs::remove_all(dir);
}
