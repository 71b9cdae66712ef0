// What any program on the domain can do to compassd, without DDS Security, and what holds:
// 50,000 command requests with distinct keys grow compassd's memory by at most 5 MB and its log by
// at most 100 lines while attitude keeps flowing; a foreign writer of a device's attitude is
// counted in DeviceStatus.foreign_writers and logged once, and compassd keeps publishing; a
// command by a device name two daemons have is refused by both, by device_id it is executed;
// a rate set that would silence a device is refused; one client's burst is cut at its budget.
// Every compassd runs on loopback in a DDS domain of this test's own (picked from its pid).
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>

#include "bridge/bridge_domain.hpp"
#include "bridge/dds/reader.hpp"
#include "bridge/dds/writer.hpp"
#include "bridge/qos_profiles.hpp"
#include "child_process.hpp"
#include "subscriber.hpp"
#include "test_env.hpp"

using namespace compass;
using namespace compass::test;
using namespace std::chrono_literals;
namespace qp = compass::bridge::qos_profiles;

namespace {
const std::uint32_t kDomain = 20 + static_cast<std::uint32_t>(getpid()) % 200;

bridge::BridgeDomainSettings own_domain() {
  bridge::BridgeDomainSettings s;
  s.domain_id = static_cast<dds_domainid_t>(kDomain);
  s.cyclone_config = kLoopback;
  return s;
}

long rss_kb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

std::size_t count_lines(const std::string& text, const std::string& needle = "") {
  std::size_t n = 0, pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    if (needle.empty() || text.compare(pos, end - pos, needle) == 0 ||
        text.substr(pos, end - pos).find(needle) != std::string::npos)
      ++n;
    pos = end + 1;
  }
  return n;
}

// compassd --simulate 1 in this test's domain; `extra` goes into the configuration file.
struct Daemon {
  Daemon(const std::string& dir, const std::string& host, const std::vector<std::string>& flags = {},
         const std::string& extra = "")
      : err(dir + "/" + host + ".err") {
    const std::string cfg = dir + "/" + host + ".toml";
    std::ofstream(cfg) << "[dds]\ndomain = " << kDomain << "\n" << extra;
    std::vector<std::string> args = {kBin + "/compassd", "--simulate", "1", "--hostname", host, "--config", cfg};
    args.insert(args.end(), flags.begin(), flags.end());
    process = std::make_unique<ChildProcess>(args, dir + "/" + host + ".out", err,
                                             std::map<std::string, std::string>{{"CYCLONEDDS_URI", kLoopback}});
  }
  std::string log() const { return read_file(err); }
  std::string err;
  std::unique_ptr<ChildProcess> process;
};

struct Peer {
  Peer()
      : domain(own_domain()),
        attitude(domain.participant(), domain.attitude(), qp::telemetry_reader()),
        status(domain.participant(), domain.device_status(), qp::state_reader()),
        replies(domain.participant(), domain.command_reply(), qp::command_reader()),
        requests(domain.participant(), domain.command_request(), qp::command_writer()) {}
  bridge::BridgeDomain domain;
  dds::Reader<compass_msg_Attitude> attitude;
  dds::Reader<compass_msg_DeviceStatus> status;
  dds::Reader<compass_msg_CommandReply> replies;
  dds::Writer<compass_msg_CommandRequest> requests;

  std::map<std::string, std::uint64_t> attitudes;
  std::map<std::string, std::chrono::nanoseconds> last_attitude;  // newest host_receive_time_ns
  std::chrono::nanoseconds longest_gap{};
  std::map<std::string, compass_msg_DeviceStatus> last_status;
  std::vector<compass_msg_CommandReply> got_replies;

  void poll() {
    for (auto& s : attitude.take()) {
      if (!s.info.valid_data) continue;
      // Gaps by compassd's receive time: this process's own polling cadence must not count.
      const std::string id = s.data.device_id;
      const std::chrono::nanoseconds t(s.data.host_receive_time_ns);
      if (auto it = last_attitude.find(id); it != last_attitude.end() && t > it->second)
        longest_gap = std::max(longest_gap, t - it->second);
      last_attitude[id] = std::max(last_attitude[id], t);
      ++attitudes[id];
    }
    for (auto& s : status.take()) {
      if (s.info.valid_data) last_status[s.data.device_id] = s.data;
    }
    for (auto& s : replies.take()) {
      if (s.info.valid_data) got_replies.push_back(s.data);
    }
  }
  bool streaming(const std::string& id) {
    poll();
    auto it = last_status.find(id);
    return it != last_status.end() && it->second.link_state == compass_msg_STREAMING;
  }
  void send(const std::string& device, const std::string& client, std::uint32_t id, compass_msg_CommandKind kind) {
    (void)requests.write(command_request(device, client, id, kind));
  }
  std::vector<compass_msg_CommandReply> replies_to(const std::string& client, std::uint32_t id) const {
    std::vector<compass_msg_CommandReply> out;
    for (const auto& r : got_replies) {
      if (client == r.client_id && r.request_id == id) out.push_back(r);
    }
    return out;
  }
};
}  // namespace

TEST(PeerDefences, FloodOfDistinctRequestKeysStaysBounded) {
#if defined(__SANITIZE_ADDRESS__)
  // Under ASan the RSS is the sanitizer's shadow and quarantine, and the daemon runs several times
  // slower: the bound is measured by the Release build only.
  GTEST_SKIP() << "memory bound not measurable under AddressSanitizer";
#endif
  const std::string dir = scratch_dir("peer-flood");
  const std::string host = "fld" + std::to_string(getpid());
  const std::string id = host + "/sim0";
  Daemon d(dir, host);
  Peer peer;
  ASSERT_TRUE(wait_until([&] { return peer.streaming(id); }, 20s)) << d.log();
  // Let start-up allocations settle before the baseline.
  ASSERT_TRUE(wait_until([&] { peer.poll(); return peer.attitudes[id] > 200; }, 10s));
  std::this_thread::sleep_for(1s);
  const long rss_before = rss_kb(d.process->pid());
  const std::size_t lines_before = count_lines(d.log());
  ASSERT_GT(rss_before, 0);

  const std::uint64_t attitude_before = (peer.poll(), peer.attitudes[id]);
  peer.longest_gap = {};
  const auto t0 = std::chrono::steady_clock::now();
  constexpr std::uint32_t kRequests = 50000;
  // 5,000 requests a second: most of the flood reaches compassd (a faster sender only loses more of
  // its own requests in the reader's bounded queue).
  for (std::uint32_t i = 0; i < kRequests; ++i) {
    peer.send(id, "flood-" + std::to_string(i), i, compass_msg_GET_INFO);
    if (i % 500 == 499) {
      std::this_thread::sleep_for(100ms);
      peer.poll();
    }
    if (i % 10000 == 9999) std::printf("  after %u requests: RSS %ld kB\n", i + 1, rss_kb(d.process->pid()));
  }
  // compassd answers refusals within a budget (commands are disabled); wait until they stop coming.
  std::size_t seen = 0;
  auto quiet_since = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - quiet_since < 3s &&
         std::chrono::steady_clock::now() - t0 < 90s) {
    peer.poll();
    if (peer.got_replies.size() != seen) {
      seen = peer.got_replies.size();
      quiet_since = std::chrono::steady_clock::now();
    }
    std::this_thread::sleep_for(20ms);
  }
  const double flood_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const long rss_after = rss_kb(d.process->pid());
  const std::string log = d.log();
  const std::size_t lines = count_lines(log) - lines_before;
  const std::uint64_t attitudes = peer.attitudes[id] - attitude_before;
  std::printf("flood: %u requests, %zu replies, %.1f s; compassd RSS %ld -> %ld kB (+%ld kB); %zu log lines; "
              "%llu attitudes, longest gap %.0f ms\n",
              kRequests, peer.got_replies.size(), flood_s, rss_before, rss_after, rss_after - rss_before, lines,
              static_cast<unsigned long long>(attitudes),
              std::chrono::duration<double, std::milli>(peer.longest_gap).count());
  EXPECT_TRUE(d.process->running()) << log;
  // The instances compassd tracked and forgot (the newest count it logged): most of the flood arrived.
  std::uint64_t forgotten = 0;
  for (std::size_t pos = log.find(" forgotten so far"); pos != std::string::npos;
       pos = log.find(" forgotten so far", pos + 1)) {
    const std::size_t start = log.rfind(' ', pos - 1) + 1;
    forgotten = std::max<std::uint64_t>(forgotten, std::stoull(log.substr(start, pos - start)));
  }
  std::printf("compassd forgot %llu request instances\n", static_cast<unsigned long long>(forgotten));
  EXPECT_GE(forgotten, 25000u) << "the flood did not reach compassd";
  EXPECT_LT(peer.got_replies.size(), 5000u) << "every refusal was answered";
  EXPECT_LE(rss_after - rss_before, 5 * 1024) << "compassd grew by more than 5 MB";
  EXPECT_LE(lines, 100u) << log;
  EXPECT_NE(log.find("held back"), std::string::npos) << "the refusals' count is not in the log";
  // Attitude kept flowing: 100 Hz host + device attitude, at least a third of it, no second-long hole.
  EXPECT_GT(attitudes, static_cast<std::uint64_t>(flood_s * 100 / 3));
  EXPECT_LT(peer.longest_gap, 1s);
  EXPECT_TRUE(peer.streaming(id));
}

TEST(PeerDefences, ForeignWriterIsCountedAndLoggedOnceAndChangesNothing) {
  const std::string dir = scratch_dir("peer-foreign");
  const std::string host = "fgn" + std::to_string(getpid());
  const std::string id = host + "/sim0";
  Daemon d(dir, host);
  Peer peer;
  ASSERT_TRUE(wait_until([&] { return peer.streaming(id); }, 20s)) << d.log();
  EXPECT_EQ(peer.last_status[id].foreign_writers, 0u);
  {
    dds::Writer<compass_msg_Attitude> fake(peer.domain.participant(), peer.domain.attitude(), qp::telemetry_writer(100));
    compass_msg_Attitude a{};
    std::snprintf(a.device_id, sizeof a.device_id, "%s", id.c_str());
    a.source = compass_msg_DEVICE;
    a.heading_magnetic_deg = 123.456;
    for (int i = 0; i < 300; ++i) {
      (void)fake.write(a);
      std::this_thread::sleep_for(5ms);
      if (i % 20 == 0) peer.poll();
    }
    (void)fake.dispose(a);
    ASSERT_TRUE(wait_until([&] { peer.poll(); return peer.last_status[id].foreign_writers >= 1; }, 5s)) << d.log();
  }
  EXPECT_EQ(peer.last_status[id].foreign_writers, 1u);
  const std::string log = d.log();
  EXPECT_EQ(count_lines(log, "foreign writer"), 1u) << log;
  // compassd did not take the dispose as its own: its device keeps streaming and publishing.
  const std::uint64_t before = peer.attitudes[id];
  EXPECT_TRUE(wait_until([&] { peer.poll(); return peer.attitudes[id] > before + 50; }, 5s));
  EXPECT_TRUE(peer.streaming(id));
}

TEST(PeerDefences, AmbiguousNamesSilencingRatesAndBurstsAreRefused) {
  const std::string dir = scratch_dir("peer-commands");
  const std::string host_a = "cma" + std::to_string(getpid()), host_b = "cmb" + std::to_string(getpid());
  // Loopback-only: commands are executed without DDS Security.
  Daemon a(dir, host_a, {"--commands"}), b(dir, host_b, {"--commands"});
  Peer peer;
  ASSERT_TRUE(wait_until([&] { return peer.streaming(host_a + "/sim0") && peer.streaming(host_b + "/sim0"); }, 20s))
      << a.log() << b.log();
  // Each daemon needs the other's DeviceInfo (every few seconds; transient-local at discovery).
  std::this_thread::sleep_for(1s);
  const std::string me = "test:" + std::to_string(getpid());

  peer.send("sim0", me, 1, compass_msg_GET_INFO);
  ASSERT_TRUE(wait_until([&] { peer.poll(); return peer.replies_to(me, 1).size() >= 2; }, 10s)) << a.log() << b.log();
  std::set<std::string> answered;
  for (const auto& r : peer.replies_to(me, 1)) {
    EXPECT_EQ(r.result, compass_msg_INVALID_REQUEST);
    EXPECT_STREQ(r.message, "ambiguous name; use the device_id");
    answered.insert(r.device_id);
  }
  EXPECT_EQ(answered, (std::set<std::string>{host_a + "/sim0", host_b + "/sim0"}));

  peer.send(host_a + "/sim0", me, 2, compass_msg_GET_INFO);
  ASSERT_TRUE(wait_until([&] { peer.poll(); return !peer.replies_to(me, 2).empty(); }, 10s)) << a.log();
  std::this_thread::sleep_for(300ms);
  peer.poll();
  ASSERT_EQ(peer.replies_to(me, 2).size(), 1u);
  EXPECT_EQ(peer.replies_to(me, 2)[0].result, compass_msg_ACK) << peer.replies_to(me, 2)[0].message;
  // The accepted command is in the log with its sender and result.
  EXPECT_TRUE(wait_until([&] { return a.log().find("#2 from client_id " + me) != std::string::npos; }, 5s)) << a.log();
  EXPECT_NE(a.log().find(": ACK"), std::string::npos) << a.log();

  compass_msg_CommandRequest silent{};
  std::snprintf(silent.device_id, sizeof silent.device_id, "%s", (host_a + "/sim0").c_str());
  std::snprintf(silent.client_id, sizeof silent.client_id, "%s", me.c_str());
  silent.request_id = 3;
  silent.kind = compass_msg_SET_RATES;
  silent.imu_rate_hz = 100;  // attitude and status 0
  (void)peer.requests.write(silent);
  ASSERT_TRUE(wait_until([&] { peer.poll(); return !peer.replies_to(me, 3).empty(); }, 10s));
  EXPECT_EQ(peer.replies_to(me, 3)[0].result, compass_msg_INVALID_REQUEST);

  // One client's burst: 16 at once (the depth of a request instance); its budget lets 10 through
  // at most (the device's budget is 20), and it already spent some above.
  const std::string burst = me + ":burst";
  for (std::uint32_t i = 100; i < 116; ++i) peer.send(host_a + "/sim0", burst, i, compass_msg_GET_INFO);
  std::size_t limited = 0, acked = 0;  // acked: executed
  ASSERT_TRUE(wait_until([&] {
    peer.poll();
    limited = acked = 0;
    for (const auto& r : peer.got_replies) {
      if (burst != r.client_id) continue;
      if (r.result == compass_msg_INVALID_REQUEST && std::string(r.message).find("rate limited") == 0) ++limited;
      if (r.result != compass_msg_INVALID_REQUEST) ++acked;  // executed (the simulator may let one time out)
    }
    return limited + acked >= 16;
  }, 20s)) << limited << " limited, " << acked << " acked\n" << a.log();
  EXPECT_GE(limited, 6u);
  EXPECT_LE(acked, 10u);
  EXPECT_GE(acked, 5u);
  EXPECT_TRUE(peer.streaming(host_a + "/sim0"));
}
