// compass-top against the real compassd --simulate 2 (loopback DDS, a domain of this process's
// own): --once and --json checked against what compassd publishes (read here by a subscriber of
// the test's own), the plain output without a terminal, and the full screen under tmux
// (send-keys / capture-pane): rows, 80x24 without wrapping, colour and NO_COLOR, sort, filter,
// select with the detail pane, a wide terminal, rows that go with the daemon, q.
#include "bridge/bridge_domain.hpp"
#include "bridge/enum_names.hpp"
#include "clients/fleet_readers/fleet_readers.hpp"

#include "../integration/child_process.hpp"
#include "../integration/test_env.hpp"
#include "run_command.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <type_traits>

namespace compass::test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

std::string str(const char* s) { return std::string(s); }

// What compassd publishes, newest per device, on the test's domain (read with the readers
// compass-top subscribes with).
class Published {
 public:
  explicit Published(dds_domainid_t domain)
      : domain_(bridge::BridgeDomainSettings{.domain_id = domain, .cyclone_config = {}}), readers_(domain_) {}
  void poll() { readers_.take_all(*this); }
  bool ready(const std::vector<std::string>& ids) {
    poll();
    for (const auto& id : ids)
      // Streaming for a while: the link load is measured and the newest status carries it.
      if (!status.count(id) || status[id].link_state != compass_msg_STREAMING || !(status[id].link_load > 0) ||
          !info.count(id) || !env.count(id))
        return false;
    return true;
  }
  // FleetReaders' sink: keeps the newest valid sample of the three topics the test compares.
  template <class T>
  void on_sample(const T& s, const dds_sample_info_t& i) {
    if (!i.valid_data) return;
    if constexpr (std::is_same_v<T, compass_msg_DeviceStatus>) status[s.device_id] = s;
    if constexpr (std::is_same_v<T, compass_msg_DeviceInfo>) info[s.device_id] = s;
    if constexpr (std::is_same_v<T, compass_msg_Environment>) env[s.device_id] = s;
  }
  std::map<std::string, compass_msg_DeviceStatus> status;
  std::map<std::string, compass_msg_DeviceInfo> info;
  std::map<std::string, compass_msg_Environment> env;

 private:
  bridge::BridgeDomain domain_;
  fleet::FleetReaders readers_;
};

std::vector<std::vector<std::string>> tokens(const std::string& text) {
  std::vector<std::vector<std::string>> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    std::istringstream f(line);
    std::vector<std::string> t;
    for (std::string w; f >> w;) t.push_back(w);
    if (!t.empty()) out.push_back(t);
  }
  return out;
}

// The index of the first line that contains needle, or -1.
int line_with(const std::vector<std::string>& lines, const std::string& needle) {
  for (size_t i = 0; i < lines.size(); ++i)
    if (lines[i].find(needle) != std::string::npos) return static_cast<int>(i);
  return -1;
}

std::string shell(const std::string& command) { return run_command(command).out; }

// A tmux server of the test's own (its socket in the scratch directory, no user configuration).
class Tmux {
 public:
  explicit Tmux(const std::string& dir) : socket_(dir + "/tmux.sock") {}
  ~Tmux() { run("kill-server"); }
  std::string run(const std::string& args) const {
    return shell("tmux -f /dev/null -S " + socket_ + " " + args + " 2>&1");
  }
  std::string capture(const std::string& session, bool escapes = false) const {
    return run("capture-pane -p " + std::string(escapes ? "-e " : "") + "-t " + target(session));
  }
  void keys(const std::string& session, const std::string& keys) const {
    run("send-keys -t " + target(session) + " " + keys);
  }
  // "=NAME:": exactly that session's current window (a bare name may resolve to another session's
  // window once there are two).
  static std::string target(const std::string& session) { return "=" + session + ":"; }

 private:
  std::string socket_;
};

// Polls the pane (every 100 ms) until pred holds on its text; the last capture is left in screen.
bool wait_screen(const Tmux& t, const std::string& session, std::string& screen,
                 const std::function<bool(const std::vector<std::string>&)>& pred, std::chrono::milliseconds timeout,
                 bool escapes = false) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    screen = t.capture(session, escapes);
    if (pred(lines_of(screen))) return true;
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(100ms);
  }
}

class TopE2E : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    setenv("CYCLONEDDS_URI", kLoopback.c_str(), 1);
    dir_ = new std::string(scratch_dir("compass-top-e2e"));
    // A domain and device ids of this process's own: other work trees may run tests at the same
    // time. The bridge tests take domains 1..200 (tests/bridge/loopback_env.hpp); rows of their
    // devices would shift the screen's lines, so this test keeps to 201..232.
    domain_ = static_cast<dds_domainid_t>(201 + getpid() % 32);
    host_ = new std::string("top" + std::to_string(getpid()));
    const std::string config = *dir_ + "/compassd.toml";
    std::ofstream(config) << "[dds]\ndomain = " << domain_ << "\n";
    daemon_ = new ChildProcess({kBin + "/compassd", "--simulate", "2", "--config", config, "--hostname", *host_,
                                "--sim-arg=--seed", "--sim-arg=5"},
                               *dir_ + "/compassd.out", *dir_ + "/compassd.err", {{"CYCLONEDDS_URI", kLoopback}});
  }
  static void TearDownTestSuite() {
    delete daemon_;
    fs::remove_all(*dir_);
    delete dir_;
    delete host_;
  }
  void SetUp() override {
    ASSERT_GT(daemon_->pid(), 0);
    ASSERT_TRUE(daemon_->running()) << read_file(*dir_ + "/compassd.err");
  }
  std::string id(int i) const { return *host_ + "/sim" + std::to_string(i); }
  std::string top_command(const std::string& extra_env = "") const {
    return "env -u NO_COLOR CYCLONEDDS_URI=" + kLoopback + " " + extra_env + " " + kBin + "/compass-top --domain " +
           std::to_string(domain_);
  }

  static std::string* dir_;
  static std::string* host_;
  static dds_domainid_t domain_;
  static ChildProcess* daemon_;
};
std::string* TopE2E::dir_ = nullptr;
std::string* TopE2E::host_ = nullptr;
dds_domainid_t TopE2E::domain_ = 0;
ChildProcess* TopE2E::daemon_ = nullptr;

TEST_F(TopE2E, OnceAndJsonAgreeWithWhatCompassdPublishes) {
  Published pub(domain_);
  ASSERT_TRUE(wait_until([&] { return pub.ready({id(0), id(1)}); }, 30s)) << read_file(*dir_ + "/compassd.err");
  std::map<std::string, uint64_t> frames_before;
  for (int i = 0; i < 2; ++i) frames_before[id(i)] = pub.status[id(i)].frames_ok;

  const std::string domain = std::to_string(domain_);
  ChildProcess once({kBin + "/compass-top", "--once", "--domain", domain, "--timeout", "15"}, *dir_ + "/once.out",
                    *dir_ + "/once.err");
  const auto once_status = once.wait(30s);
  ChildProcess json({kBin + "/compass-top", "--json", "--domain", domain, "--timeout", "15"}, *dir_ + "/json.out",
                    *dir_ + "/json.err");
  const auto json_status = json.wait(30s);
  ASSERT_TRUE(once_status && WIFEXITED(*once_status) && WEXITSTATUS(*once_status) == 0)
      << read_file(*dir_ + "/once.err");
  ASSERT_TRUE(json_status && WIFEXITED(*json_status) && WEXITSTATUS(*json_status) == 0)
      << read_file(*dir_ + "/json.err");
  pub.poll();

  // --once: a header of names, one line per device, device_id first; no escape codes.
  const std::string text = read_file(*dir_ + "/once.out");
  EXPECT_EQ(text.find('\x1b'), std::string::npos) << text;
  const auto table = tokens(text);
  ASSERT_GE(table.size(), 3u) << text;
  const auto& header = table[0];
  ASSERT_EQ(header[0], "device_id") << text;
  auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<size_t>(it - header.begin());
  };
  for (int i = 0; i < 2; ++i) {
    const auto row = std::find_if(table.begin() + 1, table.end(), [&](const auto& r) { return r[0] == id(i); });
    ASSERT_NE(row, table.end()) << id(i) << " missing\n" << text;
    ASSERT_EQ(row->size(), header.size()) << text;
    const auto& r = *row;
    const auto& st = pub.status[id(i)];
    const auto& info = pub.info[id(i)];
    const auto& env = pub.env[id(i)];
    EXPECT_EQ(r[column("link_state")], bridge::enum_name(st.link_state));
    EXPECT_EQ(r[column("calibration_state")], bridge::enum_name(st.calibration_state));
    EXPECT_EQ(r[column("in_run_calibration")], bridge::enum_name(st.in_run_calibration));
    EXPECT_NEAR(std::stod(r[column("imu_rate_hz")]), info.imu_rate_hz, 0.05);
    EXPECT_NEAR(std::stod(r[column("attitude_rate_hz")]), info.attitude_rate_hz, 0.05);
    EXPECT_NEAR(std::stod(r[column("imu_received_hz")]), info.imu_rate_hz, 0.2 * info.imu_rate_hz) << text;
    EXPECT_NEAR(std::stod(r[column("mag_received_hz")]), info.mag_rate_hz, 0.2 * info.mag_rate_hz) << text;
    // The barometer drifts slowly: the newest sample here and compass-top's agree closely.
    EXPECT_NEAR(std::stod(r[column("temperature_c")]), env.temperature_c, 0.5);
    EXPECT_NEAR(std::stod(r[column("pressure_pa")]), env.pressure_pa, 50.0);
    EXPECT_NEAR(std::stod(r[column("altitude_m")]), env.altitude_m, 5.0);
    EXPECT_NEAR(std::stod(r[column("link_load")]), st.link_load, 0.1);
    const double heading = std::stod(r[column("heading_magnetic_deg")]);
    EXPECT_GE(heading, 0.0);
    EXPECT_LT(heading, 360.0);
    EXPECT_EQ(r[column("source")], "HOST") << "host fusion runs by default";
    EXPECT_EQ(r[column("stopped")], "false");
  }

  // --json: an array of objects with the IDL member names.
  const auto j = nlohmann::json::parse(read_file(*dir_ + "/json.out"));
  ASSERT_TRUE(j.is_array());
  for (int i = 0; i < 2; ++i) {
    const auto it = std::find_if(j.begin(), j.end(), [&](const auto& o) { return o["device_id"] == id(i); });
    ASSERT_NE(it, j.end()) << id(i);
    const auto& o = *it;
    const auto& st = pub.status[id(i)];
    const auto& info = pub.info[id(i)];
    EXPECT_EQ(o["link_state"], bridge::enum_name(st.link_state));
    EXPECT_EQ(o["device_name"], str(info.device_name));
    EXPECT_EQ(o["hostname"], *host_);
    EXPECT_EQ(o["port"], str(st.port));
    EXPECT_EQ(o["firmware_version"], str(st.firmware_version));
    EXPECT_EQ(o["in_run_calibration"], bridge::enum_name(st.in_run_calibration));
    EXPECT_EQ(o["commands_accepted"], st.commands_accepted);
    EXPECT_EQ(o["calibration_id"], info.calibration_id);
    // Counters: what compass-top saw lies between what this test saw before and after it ran.
    EXPECT_GE(o["frames_ok"].get<uint64_t>(), frames_before[id(i)]);
    EXPECT_LE(o["frames_ok"].get<uint64_t>(), st.frames_ok);
    EXPECT_LE(o["crc_errors"].get<uint64_t>(), st.crc_errors);
    EXPECT_EQ(o["sequence_gaps_per_s"], 0.0) << "a clean simulated link";
    const bool true_heading = (o["flags"].get<uint32_t>() & compass_msg_ATTITUDE_TRUE_HEADING) != 0;
    EXPECT_EQ(o["heading_true_deg"].is_null(), !true_heading) << o.dump();
    EXPECT_TRUE(o["heading_magnetic_deg"].is_number()) << o.dump();
  }

  // --device by name selects; a device that is not there: the header alone, exit 1.
  ChildProcess one({kBin + "/compass-top", "--once", "--domain", domain, "--device", "sim1"}, *dir_ + "/one.out",
                   *dir_ + "/one.err");
  const auto one_status = one.wait(30s);
  ASSERT_TRUE(one_status && WIFEXITED(*one_status) && WEXITSTATUS(*one_status) == 0) << read_file(*dir_ + "/one.err");
  const auto one_table = tokens(read_file(*dir_ + "/one.out"));
  ASSERT_EQ(one_table.size(), 2u) << read_file(*dir_ + "/one.out");
  EXPECT_EQ(one_table[1][0], id(1));
  ChildProcess none({kBin + "/compass-top", "--once", "--domain", domain, "--device", "nosuch", "--timeout", "1"},
                    *dir_ + "/none.out", *dir_ + "/none.err");
  const auto none_status = none.wait(30s);
  ASSERT_TRUE(none_status && WIFEXITED(*none_status));
  EXPECT_EQ(WEXITSTATUS(*none_status), 1);
  const auto none_table = tokens(read_file(*dir_ + "/none.out"));
  ASSERT_EQ(none_table.size(), 1u);
  EXPECT_EQ(none_table[0], header);

  // Without a terminal and without --once: plain snapshots, no escape codes, until SIGTERM.
  ChildProcess plain({kBin + "/compass-top", "--domain", domain, "--refresh", "0.3"}, *dir_ + "/plain.out",
                     *dir_ + "/plain.err");
  ASSERT_TRUE(wait_until(
      [&] {
        const std::string p = read_file(*dir_ + "/plain.out");
        size_t n = 0;
        for (auto pos = p.find(id(1) + " STREAMING"); pos != std::string::npos;
             pos = p.find(id(1) + " STREAMING", pos + 1))
          ++n;
        return n >= 2;
      },
      20s))
      << read_file(*dir_ + "/plain.out") << read_file(*dir_ + "/plain.err");
  plain.signal(SIGTERM);
  const auto plain_status = plain.wait(10s);
  ASSERT_TRUE(plain_status && WIFEXITED(*plain_status) && WEXITSTATUS(*plain_status) == 0);
  EXPECT_EQ(read_file(*dir_ + "/plain.out").find('\x1b'), std::string::npos);
}

TEST_F(TopE2E, FullScreenUnderTmux) {
  if (shell("command -v tmux").empty()) GTEST_SKIP() << "tmux is not installed (tools/deps.sh installs it)";
  Tmux tmux(*dir_);
  const std::string exit_file = *dir_ + "/top.exit";
  tmux.run("new-session -d -s top -x 80 -y 24 '" + top_command() + "; echo $? > " + exit_file + "'");
  std::string screen;
  auto both_rows = [&](const std::vector<std::string>& l) {
    const int a = line_with(l, id(0)), b = line_with(l, id(1));
    return a >= 0 && b >= 0 && l[a].find("STREAMING") != std::string::npos &&
           l[b].find("STREAMING") != std::string::npos;
  };
  ASSERT_TRUE(wait_screen(tmux, "top", screen, both_rows, 30s)) << screen << read_file(*dir_ + "/compassd.err");

  // 80x24, nothing wrapped: the header on line 2, the rows right under it, the keys on the last line.
  auto lines = lines_of(screen);
  ASSERT_GE(lines.size(), 24u) << screen;
  EXPECT_EQ(lines[1].rfind(" DEVICE", 0), 0u) << screen;
  EXPECT_NE(lines[1].find("AGE"), std::string::npos) << screen;
  EXPECT_EQ(lines[1].find("ALT m"), std::string::npos) << "beyond 80 columns\n" << screen;
  EXPECT_EQ(lines[23].rfind("q quit", 0), 0u) << screen;
  EXPECT_EQ(line_with(lines, id(0)), 2) << screen;
  EXPECT_EQ(line_with(lines, id(1)), 3) << screen;
  EXPECT_EQ(lines[2].rfind(">" + id(0) + " STREAMING", 0), 0u) << "first row selected\n" << screen;
  EXPECT_EQ(lines[3].rfind(" " + id(1) + " STREAMING", 0), 0u) << screen;
  for (const auto& l : lines) EXPECT_LE(l.size(), 80u) << l;

  // Colour: the link state of the unselected row in green. Polled: on a loaded machine (sanitizer
  // builds under ctest -j2) the telemetry may pause past compass-top's 2 s "stopped" mark, which
  // shows the same cell in yellow until samples arrive again.
  std::string coloured_screen;
  const bool green = wait_screen(tmux, "top", coloured_screen, [&](const std::vector<std::string>& coloured) {
    const int row1 = line_with(coloured, id(1));
    return row1 >= 0 && coloured[static_cast<size_t>(row1)].find("\x1b[32mSTREAMING") != std::string::npos;
  }, 15s, true);
  EXPECT_TRUE(green) << coloured_screen;

  // Sort: r reverses (DEVICE descending): sim1 above sim0.
  tmux.keys("top", "r");
  ASSERT_TRUE(wait_screen(
      tmux, "top", screen, [&](const auto& l) { return line_with(l, id(1)) == 2 && line_with(l, id(0)) == 3; }, 10s))
      << screen;
  EXPECT_NE(lines_of(screen)[0].find("sort DEVICE desc"), std::string::npos) << screen;
  // > moves the sort to LINK; both are STREAMING, so device_id decides (ascending): sim0 on top
  // again, and selected (the selection is the first row until a device is picked).
  std::string selected1 = ">", selected0 = ">", pane_head = " ";
  selected1 += id(1);
  selected0 += id(0);
  pane_head += id(1);
  pane_head += "  esc closes";
  tmux.keys("top", "'>'");
  ASSERT_TRUE(wait_screen(
      tmux, "top", screen, [&](const auto& l) { return l[0].find("sort LINK desc") != std::string::npos; }, 10s))
      << screen;
  EXPECT_EQ(line_with(lines_of(screen), selected0), 2) << screen;

  // Select: Down picks sim1; Enter opens its detail pane (DeviceInfo, raw sensors, status).
  tmux.keys("top", "Down");
  ASSERT_TRUE(wait_screen(
      tmux, "top", screen, [&](const auto& l) { return line_with(l, selected1) == 3; }, 10s))
      << screen;
  tmux.keys("top", "Enter");
  ASSERT_TRUE(wait_screen(
      tmux, "top", screen, [&](const auto& l) { return line_with(l, pane_head) > 3; }, 10s))
      << screen;
  for (const char* label :
       {"info      name sim1", " firmware ", "imu       accel ", " gyro ", "mag       measured ", "link      frames "})
    EXPECT_GE(line_with(lines_of(screen), label), 0) << label << "\n" << screen;
  EXPECT_NE(screen.find("m/s2"), std::string::npos) << screen;
  const std::string detail_80 = screen;
  tmux.keys("top", "Escape");
  ASSERT_TRUE(wait_screen(
      tmux, "top", screen, [&](const auto& l) { return line_with(l, "esc closes") < 0; }, 10s))
      << screen;

  // Filter: "/sim1" Enter leaves sim1 alone; "/" Escape clears it.
  tmux.keys("top", "/ s i m 1 Enter");
  ASSERT_TRUE(wait_screen(
      tmux, "top", screen, [&](const auto& l) { return line_with(l, id(1)) >= 0 && line_with(l, id(0)) < 0; }, 10s))
      << screen;
  EXPECT_NE(lines_of(screen)[0].find("filter \"sim1\""), std::string::npos) << screen;
  tmux.keys("top", "/ Escape");
  ASSERT_TRUE(wait_screen(tmux, "top", screen, both_rows, 10s)) << screen;

  // A wide terminal shows every column.
  tmux.run("resize-window -t " + Tmux::target("top") + " -x 200 -y 40");
  ASSERT_TRUE(wait_screen(
      tmux, "top", screen, [&](const auto& l) { return l.size() > 1 && l[1].find("ALT m") != std::string::npos; }, 10s))
      << screen;
  for (const char* h : {"CAL", "RX HZ", "CFG HZ", "LOAD", "CRC/s", "GAP/s", "LOSS/s", "TEMP C", "hPa"})
    EXPECT_NE(lines_of(screen)[1].find(h), std::string::npos) << h << "\n" << screen;
  std::printf("--- 80x24 with the detail pane ---\n%s--- 200x40 ---\n%s", detail_80.c_str(), screen.c_str());

  // NO_COLOR: the same screen without colours.
  tmux.run("new-session -d -s plain -x 80 -y 24 '" + top_command("NO_COLOR=1") + "'");
  ASSERT_TRUE(wait_screen(tmux, "plain", screen, both_rows, 30s)) << screen;
  const std::string plain = tmux.capture("plain", true);
  for (const char* sgr : {"\x1b[31m", "\x1b[32m", "\x1b[33m", "\x1b[1;31m"})
    EXPECT_EQ(plain.find(sgr), std::string::npos) << plain;

  // A device that stops streaming (its simulator frozen) is shown as such: STALE from compassd,
  // the age of its last sample growing; and back when it resumes.
  std::vector<pid_t> children;
  for (const auto& task : fs::directory_iterator("/proc/" + std::to_string(daemon_->pid()) + "/task")) {
    std::istringstream in(read_file(task.path().string() + "/children"));
    for (pid_t p; in >> p;) children.push_back(p);
  }
  ASSERT_EQ(children.size(), 1u) << "compassd --simulate runs one compass-sim";
  const pid_t sim = children[0];
  ASSERT_EQ(kill(sim, SIGSTOP), 0);
  struct Resume {
    pid_t pid;
    ~Resume() { kill(pid, SIGCONT); }
  } resume{sim};
  auto stale = [&](const std::vector<std::string>& l) {
    const int a = line_with(l, id(0));
    return a >= 0 && l[static_cast<size_t>(a)].find("STALE") != std::string::npos &&
           l[static_cast<size_t>(a)].find(" 0.0s") == std::string::npos;
  };
  ASSERT_TRUE(wait_screen(tmux, "plain", screen, stale, 20s)) << screen;
  ASSERT_EQ(kill(sim, SIGCONT), 0);
  ASSERT_TRUE(wait_screen(tmux, "plain", screen, both_rows, 20s)) << screen;

  // q quits, exit status 0.
  tmux.keys("top", "q");
  ASSERT_TRUE(wait_until([&] { return fs::exists(exit_file) && !read_file(exit_file).empty(); }, 10s));
  EXPECT_EQ(read_file(exit_file), "0\n");

  // The devices go with their daemon.
  daemon_->signal(SIGTERM);
  ASSERT_TRUE(daemon_->wait(20s).has_value());
  ASSERT_TRUE(wait_screen(
      tmux, "plain", screen, [&](const auto& l) { return line_with(l, *host_) < 0; }, 15s))
      << screen;
  EXPECT_GE(line_with(lines_of(screen), "waiting for devices"), 0) << screen;
  tmux.keys("plain", "q");
}

}  // namespace
}  // namespace compass::test
