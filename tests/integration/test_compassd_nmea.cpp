// compassd's NMEA 0183 output end to end on loopback: compass-sim (still, over TCP) → compassd →
// UDP/TCP sentences, read by programs that are not ours: Debian's gpsd (its own instance, private
// ports) must report through gpspipe the true heading DDS publishes; Signal K's NMEA 0183 parser
// must read HDG and ROT as DDS says, and Signal K's own encoder must lay XDR out as we do. A TCP
// client that stops reading is dropped and does not hold up DDS publishing.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "child_process.hpp"
#include "subscriber.hpp"
#include "test_env.hpp"

using namespace compass::test;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;

double angle_diff_deg(double a, double b) { return std::fabs(std::fmod(a - b + 540.0, 360.0) - 180.0); }

// A port the kernel just handed out for `type` on loopback (then released for the program to take).
std::uint16_t free_port(int type) {
  const int fd = socket(AF_INET, type, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  close(fd);
  return ntohs(a.sin_port);
}

// A UDP socket on 127.0.0.1:port collecting datagrams.
class UdpReceiver {
 public:
  explicit UdpReceiver(std::uint16_t port) {
    fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(port);
    ok_ = bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  }
  ~UdpReceiver() { close(fd_); }
  bool ok() const { return ok_; }
  void poll() {
    char buf[2048];
    for (;;) {
      const ssize_t n = recv(fd_, buf, sizeof buf, 0);
      if (n < 0) return;
      datagrams.emplace_back(buf, static_cast<std::size_t>(n));
    }
  }
  std::vector<std::string> datagrams;

 private:
  int fd_ = -1;
  bool ok_ = false;
};

int tcp_connect(std::uint16_t port, int rcvbuf = 0) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (rcvbuf > 0) setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(port);
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

std::string checksum(const std::string& between) {
  unsigned char x = 0;
  for (char c : between) x ^= static_cast<unsigned char>(c);
  char buf[3];
  std::snprintf(buf, sizeof buf, "%02X", x);
  return buf;
}

std::vector<std::string> fields_of(const std::string& sentence) {
  std::vector<std::string> out;
  std::stringstream ss(sentence.substr(1, sentence.find('*') - 1));
  std::string f;
  while (std::getline(ss, f, ',')) out.push_back(f);
  if (!sentence.empty() && sentence[sentence.find('*') - 1] == ',') out.emplace_back();
  return out;
}

}  // namespace

class CompassdNmea : public ::testing::Test {
 public:
  void SetUp() override {
    dir = scratch_dir("compassd-nmea");
    host = "nmea" + std::to_string(getpid());
    id = host + "/n0";
    sim_port = free_port(SOCK_STREAM);
    sim = std::make_unique<ChildProcess>(
        std::vector<std::string>{kBin + "/compass-sim", "--devices", "1", "--profile", "stability60", "--seed", "11",
                                 "--link", "tcp:" + std::to_string(sim_port)},
        dir + "/sim.out", dir + "/sim.err");
    ASSERT_GT(sim->pid(), 0);
  }
  void TearDown() override { fs::remove_all(dir); }

  // compassd with one device on the simulator and the given [device.nmea] lines; declination known.
  void start_daemon(const std::string& nmea_lines) {
    const std::string config = dir + "/compassd.toml";
    std::ofstream(config)
        << "[dds]\ndomain = " << domain
        << "\n\n[location]\ndeclination_deg = -4.3\n\n[[device]]\nname = \"n0\"\nport = \"tcp:127.0.0.1:" << sim_port
        << "\"\n\n[device.nmea]\n"
        << nmea_lines;
    daemon = std::make_unique<ChildProcess>(
        std::vector<std::string>{kBin + "/compassd", "--config", config, "--hostname", host}, dir + "/compassd.out",
        dir + "/compassd.err", std::map<std::string, std::string>{{"CYCLONEDDS_URI", kLoopback}});
    ASSERT_GT(daemon->pid(), 0);
    ASSERT_TRUE(wait_until(
        [&] {
          sub.poll();
          return sub.host[id].size() > 50;
        },
        30s))
        << "DDS: " << sub.host[id].size() << " HOST and " << sub.device[id].size() << " DEVICE attitudes, "
        << sub.imus[id].size() << " IMU samples, status " << sub.status.count(id) << "\n"
        << read_file(dir + "/compassd.err") << read_file(dir + "/sim.err");
    // The host estimator converges for a few seconds after start; "still" means its heading has
    // settled: every sample of the last 3 s within 0.2° of the newest.
    ASSERT_TRUE(wait_until(
        [&] {
          sub.poll();
          auto& v = sub.host[id];
          if (v.empty() || v.back().device_time_us - v.front().device_time_us < 3'000'000) return false;
          const auto& last = v.back();
          for (auto it = v.rbegin(); it != v.rend() && last.device_time_us - it->device_time_us <= 3'000'000; ++it) {
            if (angle_diff_deg(last.heading_magnetic_deg, it->heading_magnetic_deg) >= 0.2) return false;
          }
          return true;
        },
        60s))
        << "the host heading did not settle";
  }

  // The newest HOST attitude.
  compass_msg_Attitude latest_host() {
    sub.poll();
    return sub.host[id].empty() ? compass_msg_Attitude{} : sub.host[id].back();
  }

  std::string dir, host, id;
  std::uint16_t sim_port = 0;
  std::unique_ptr<ChildProcess> sim, daemon;
  // A domain of this process's own: the shared loopback domain 0 may be crowded by other runs.
  const dds_domainid_t domain = static_cast<dds_domainid_t>(1 + getpid() % 200);
  // Made once CYCLONEDDS_URI names the loopback profile: no participant here may use the default.
  std::unique_ptr<Subscriber> subscriber = [this] {
    setenv("CYCLONEDDS_URI", kLoopback.c_str(), 1);
    return std::make_unique<Subscriber>(domain);
  }();
  Subscriber& sub = *subscriber;
};

// Every datagram is one well-formed sentence; the values are the DDS host attitude's.
TEST_F(CompassdNmea, UdpSentencesCarryTheHostAttitude) {
  const std::uint16_t port = free_port(SOCK_DGRAM);
  UdpReceiver rx(port);
  ASSERT_TRUE(rx.ok());
  ASSERT_NO_FATAL_FAILURE(start_daemon("udp = \"127.0.0.1:" + std::to_string(port) + "\"\nrate_hz = 10\n"));
  rx.poll();
  rx.datagrams.clear();
  std::map<std::string, int> seen;
  ASSERT_TRUE(wait_until(
      [&] {
        rx.poll();
        return rx.datagrams.size() >= 80;
      },
      20s))
      << rx.datagrams.size() << " datagrams\n"
      << read_file(dir + "/compassd.err");
  const compass_msg_Attitude a = latest_host();
  for (const auto& d : rx.datagrams) {
    ASSERT_LE(d.size(), 82u) << d;
    ASSERT_GE(d.size(), 10u) << d;
    ASSERT_EQ(d.front(), '$') << d;
    ASSERT_EQ(d.substr(d.size() - 2), "\r\n") << d;
    ASSERT_EQ(std::count(d.begin(), d.end(), '$'), 1) << "one sentence per datagram: " << d;
    const auto star = d.find('*');
    ASSERT_EQ(star, d.size() - 5) << d;
    EXPECT_EQ(d.substr(star + 1, 2), checksum(d.substr(1, star - 1))) << d;
    ASSERT_EQ(d.substr(1, 2), "HC") << d;
    ++seen[d.substr(3, 3)];
  }
  for (const char* s : {"HDG", "HDT", "XDR", "ROT"}) EXPECT_GT(seen[s], 10) << s;
  // The last set against the newest DDS sample: a still compass, so both say the same.
  const auto last = [&](const char* type) {
    for (auto it = rx.datagrams.rbegin(); it != rx.datagrams.rend(); ++it) {
      if (it->substr(3, 3) == type) return fields_of(*it);
    }
    return std::vector<std::string>{};
  };
  const auto hdg = last("HDG"), hdt = last("HDT"), xdr = last("XDR"), rot = last("ROT");
  ASSERT_EQ(hdg.size(), 6u);
  EXPECT_LT(angle_diff_deg(std::stod(hdg[1]), a.heading_magnetic_deg), 1.0) << hdg[1];
  EXPECT_EQ(hdg[4], "4.3");  // the configured declination, west
  EXPECT_EQ(hdg[5], "W");
  ASSERT_EQ(hdt.size(), 3u);
  EXPECT_LT(angle_diff_deg(std::stod(hdt[1]), a.heading_true_deg), 1.0) << hdt[1];
  EXPECT_EQ(hdt[2], "T");
  ASSERT_EQ(xdr.size(), 9u);
  EXPECT_NEAR(std::stod(xdr[2]), a.pitch_deg, 1.0);
  EXPECT_NEAR(std::stod(xdr[6]), a.roll_deg, 1.0);
  ASSERT_EQ(rot.size(), 3u);
  EXPECT_EQ(rot[2], "A");
  double worst_rot = 0.0;
  for (const auto& d : rx.datagrams) {
    if (d.substr(3, 3) == "ROT") worst_rot = std::max(worst_rot, std::fabs(std::stod(fields_of(d)[1])));
  }
  EXPECT_LT(worst_rot, 10.0) << "a still compass turning at " << worst_rot << " deg/min";
  std::printf("%zu datagrams; HDG %s vs DDS %.2f deg; HDT %s vs DDS %.2f deg; largest |ROT| %.1f deg/min\n",
              rx.datagrams.size(), hdg[1].c_str(), a.heading_magnetic_deg, hdt[1].c_str(), a.heading_true_deg,
              worst_rot);
}

// Its own gpsd on `source` (foreground, no waiting for clients, a control socket in our scratch
// directory, a private client port, never the system's socket-activated service); gpspipe -w must
// report ATT.heading (gpsd 3.22 maps HDT to it) within 1° of the DDS HOST true heading.
void expect_gpsd_heading(CompassdNmea& t, const std::string& source, const std::string& nmea_lines,
                         std::uint16_t gpsd_port) {
  ASSERT_TRUE(fs::exists(GPSD_EXECUTABLE) && fs::exists(GPSPIPE_EXECUTABLE))
      << "gpsd and gpspipe are needed (bash tools/deps.sh installs gpsd and gpsd-clients)";
  const std::string& dir = t.dir;
  std::unique_ptr<ChildProcess> gpsd;
  const auto start_gpsd = [&] {
    gpsd = std::make_unique<ChildProcess>(
        std::vector<std::string>{GPSD_EXECUTABLE, "-N", "-n", "-b", "-S", std::to_string(gpsd_port), "-F",
                                 dir + "/gpsd.sock", source},
        dir + "/gpsd.out", dir + "/gpsd.err",
        std::map<std::string, std::string>{{"LISTEN_FDS", ""}, {"LISTEN_PID", ""}});
  };
  // A UDP source must be bound before compassd sends; a pty must exist before gpsd opens it.
  const bool udp = source.rfind("udp://", 0) == 0;
  if (udp) start_gpsd();
  ASSERT_NO_FATAL_FAILURE(t.start_daemon(nmea_lines));
  if (!udp) start_gpsd();
  ASSERT_GT(gpsd->pid(), 0);
  ASSERT_TRUE(wait_until([&] { return tcp_connect(gpsd_port) >= 0 || !gpsd->running(); }, 10s));
  ChildProcess pipe({GPSPIPE_EXECUTABLE, "-w", "-n", "60", "127.0.0.1:" + std::to_string(gpsd_port)},
                    dir + "/gpspipe.out", dir + "/gpspipe.err");
  std::vector<nlohmann::json> atts;
  ASSERT_TRUE(wait_until(
      [&] {
        atts.clear();
        std::istringstream in(read_file(dir + "/gpspipe.out"));
        std::string line;
        while (std::getline(in, line)) {
          const auto j = nlohmann::json::parse(line, nullptr, false);
          if (j.is_object() && j.value("class", "") == "ATT" && j.contains("heading")) atts.push_back(j);
        }
        return atts.size() >= 5;
      },
      30s))
      << "gpspipe:\n"
      << read_file(dir + "/gpspipe.out") << read_file(dir + "/gpspipe.err") << "\ngpsd:\n"
      << read_file(dir + "/gpsd.err");
  const compass_msg_Attitude a = t.latest_host();
  ASSERT_TRUE(std::isfinite(a.heading_true_deg));
  for (const auto& att : atts) {
    const double heading = att["heading"].get<double>();
    EXPECT_LT(angle_diff_deg(heading, a.heading_true_deg), 1.0)
        << "gpsd ATT.heading " << heading << " vs DDS heading_true_deg " << a.heading_true_deg;
  }
  std::printf("gpsd on %s: ATT.heading %.2f deg, DDS HOST heading_true_deg %.2f deg (%zu ATT reports)\n",
              source.c_str(), atts.back()["heading"].get<double>(), a.heading_true_deg, atts.size());
}

TEST_F(CompassdNmea, GpsdReportsTheHeadingFromUdp) {
  const std::uint16_t nmea_port = free_port(SOCK_DGRAM);
  expect_gpsd_heading(*this, "udp://127.0.0.1:" + std::to_string(nmea_port),
                      "udp = \"127.0.0.1:" + std::to_string(nmea_port) + "\"\nrate_hz = 10\n", free_port(SOCK_STREAM));
}

// The pty link, as a program that reads a serial port opens it.
TEST_F(CompassdNmea, GpsdReportsTheHeadingFromThePty) {
  expect_gpsd_heading(*this, dir + "/run/nmea-n0", "pty = \"" + dir + "/run/nmea-{name}\"\nrate_hz = 10\n",
                      free_port(SOCK_STREAM));
}

// Signal K's parser reads HDG (magnetic heading, variation, true heading) and ROT as DDS has them;
// XDR, which it does not map, is laid out exactly as Signal K's own encoder writes it.
TEST_F(CompassdNmea, SignalKReadsTheSentences) {
  const std::string node_dir = NMEA_NODE_DIR;
  ASSERT_TRUE(fs::exists(node_dir + "/node_modules/@signalk/nmea0183-signalk"))
      << "run the nmea_npm_ci test first (ctest -R nmea sets it up)";
  const std::uint16_t port = free_port(SOCK_DGRAM);
  UdpReceiver rx(port);
  ASSERT_TRUE(rx.ok());
  ASSERT_NO_FATAL_FAILURE(
      start_daemon("udp = [\"127.0.0.1:" + std::to_string(port) + "\"]\nrate_hz = 20\ntalker = \"HC\"\n"));
  rx.poll();
  rx.datagrams.clear();
  ASSERT_TRUE(wait_until(
      [&] {
        rx.poll();
        return rx.datagrams.size() >= 80;
      },
      20s))
      << read_file(dir + "/compassd.err");
  const compass_msg_Attitude a = latest_host();
  {
    std::ofstream out(dir + "/sentences.nmea");
    for (const auto& d : rx.datagrams) out << d.substr(0, d.size() - 2) << "\n";
  }
  ChildProcess node({NODE_EXECUTABLE, SIGNALK_CHECK_JS, dir + "/sentences.nmea"}, dir + "/signalk.out",
                    dir + "/signalk.err", {{"NODE_PATH", node_dir + "/node_modules"}});
  const auto status = node.wait(60s);
  ASSERT_TRUE(status && WIFEXITED(*status) && WEXITSTATUS(*status) == 0) << read_file(dir + "/signalk.err");
  std::istringstream in(read_file(dir + "/signalk.out"));
  std::string line;
  std::map<std::string, int> checked;
  const double rad = kPi / 180.0;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    const std::string sentence = j["sentence"];
    ASSERT_FALSE(j.contains("error")) << j.dump();
    const auto& v = j["values"];
    const std::string type = sentence.substr(3, 3);
    if (type == "HDG") {
      EXPECT_NEAR(v["navigation.headingMagnetic"].get<double>() / rad, a.heading_magnetic_deg, 1.0) << sentence;
      EXPECT_NEAR(v["navigation.magneticVariation"].get<double>() / rad, -4.3, 1e-6) << sentence;
      EXPECT_LT(angle_diff_deg(v["navigation.headingTrue"].get<double>() / rad, a.heading_true_deg), 1.0) << sentence;
    } else if (type == "HDT") {
      EXPECT_LT(angle_diff_deg(v["navigation.headingTrue"].get<double>() / rad, a.heading_true_deg), 1.0) << sentence;
    } else if (type == "ROT") {
      // Our own field, read back by Signal K in rad/s (still: close to zero).
      const double ours_deg_min = std::stod(fields_of(sentence)[1]);
      ASSERT_TRUE(v.contains("navigation.rateOfTurn")) << sentence << " (status A expected on a still compass)";
      EXPECT_NEAR(v["navigation.rateOfTurn"].get<double>(), ours_deg_min * rad / 60.0, 1e-9) << sentence;
      EXPECT_LT(std::fabs(ours_deg_min), 10.0) << sentence;
    } else if (type == "XDR") {
      const std::string theirs = j["signalk_xdr"];
      EXPECT_EQ(sentence.substr(3, sentence.find('*') - 3), theirs.substr(3, theirs.find('*') - 3))
          << "ours " << sentence << ", Signal K's " << theirs;
      const auto f = fields_of(sentence);
      EXPECT_NEAR(std::stod(f[2]), a.pitch_deg, 1.0) << sentence;
      EXPECT_NEAR(std::stod(f[6]), a.roll_deg, 1.0) << sentence;
    }
    ++checked[type];
  }
  for (const char* s : {"HDG", "HDT", "XDR", "ROT"}) EXPECT_GT(checked[s], 10) << s;
}

// A client that connects and never reads is dropped once its queue is full; a reading client
// keeps getting sentences, and DDS publishing is not held up meanwhile.
TEST_F(CompassdNmea, SlowTcpClientIsDroppedWithoutDelayingDds) {
  const std::uint16_t port = free_port(SOCK_STREAM);
  ASSERT_NO_FATAL_FAILURE(start_daemon("tcp = \"127.0.0.1:" + std::to_string(port) + "\"\nrate_hz = 50\n"));
  int good = -1;
  ASSERT_TRUE(wait_until([&] { return (good = tcp_connect(port)) >= 0; }, 10s));
  const int slow = tcp_connect(port, 2048);
  ASSERT_GE(slow, 0);

  // Publishing latency: how long after compassd received a frame its HOST attitude reached us.
  const auto latencies_ms = [&](std::chrono::milliseconds span, std::size_t& good_bytes) {
    std::vector<double> out;
    sub.poll();
    sub.host[id].clear();
    const auto end = std::chrono::steady_clock::now() + span;
    while (std::chrono::steady_clock::now() < end) {
      char buf[4096];
      pollfd p{good, POLLIN, 0};
      if (::poll(&p, 1, 5) > 0) {
        const ssize_t n = recv(good, buf, sizeof buf, 0);
        if (n > 0) good_bytes += static_cast<std::size_t>(n);
      }
      const std::int64_t now = realtime_ns();
      sub.poll();
      for (const auto& a : sub.host[id]) out.push_back(static_cast<double>(now - a.host_receive_time_ns) / 1e6);
      sub.host[id].clear();
    }
    std::sort(out.begin(), out.end());
    return out;
  };
  std::size_t good_bytes = 0;
  const auto during = latencies_ms(8s, good_bytes);
  ASSERT_TRUE(
      wait_until([&] { return read_file(dir + "/compassd.err").find("too slow, dropped") != std::string::npos; }, 20s))
      << read_file(dir + "/compassd.err");
  // The slow client finds its connection closed once it reads what was sent before the drop.
  bool closed = false;
  ASSERT_TRUE(wait_until(
      [&] {
        char buf[4096];
        const ssize_t n = recv(slow, buf, sizeof buf, MSG_DONTWAIT);
        closed = n == 0 || (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK);
        return closed;
      },
      10s));
  std::size_t good_after = 0;
  latencies_ms(2s, good_after);
  EXPECT_GT(good_after, 1000u) << "the reading client still gets sentences";
  close(good);
  close(slow);

  ASSERT_GT(during.size(), 400u) << "HOST attitudes in 8 s while a client stalled";
  const double p99 = during[during.size() * 99 / 100], worst = during.back();
  std::printf(
      "HOST attitude publishing latency with a stalled NMEA client: %zu samples, median %.1f ms, p99 %.1f ms, max %.1f "
      "ms\n",
      during.size(), during[during.size() / 2], p99, worst);
  // A loop held up by the stalled client would stop publishing altogether once the socket buffers
  // are full; the bound leaves room for a loaded machine's scheduling.
  EXPECT_LT(p99, 1000.0);
  EXPECT_GT(good_bytes, 8u * 1024u);
}
