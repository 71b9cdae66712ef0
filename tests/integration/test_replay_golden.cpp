// Regression through the real daemon, as gpsfake does it for gpsd: a checked-in capture
// (data/sim0-seed42.ccap) is played by compass-replay through a pty into compassd, and what
// compass-echo --json prints must equal the checked-in golden output (data/sim0-seed42.golden.jsonl)
// once the wall-clock parts are removed (receive and sample times, host, pid, pty path; the
// DeviceStatus stream). Host fusion's own attitudes (source HOST) are the estimator's business
// (bridge/fusion, tested there): here only their presence is checked, so an estimator change does
// not break the daemon's regression. COMPASS_UPDATE_GOLDEN=1 rewrites the golden file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "child_process.hpp"
#include "test_env.hpp"

using namespace compass::test;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {
const std::string kData = COMPASS_SOURCE_DIR "/tests/integration/data/";

void round_floats(nlohmann::json& j) {
  if (j.is_number_float()) {
    const double v = j.get<double>();
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    j = std::stod(buf);
  } else if (j.is_array() || j.is_object()) {
    for (auto& e : j) round_floats(e);
  }
}

// The run-independent part of compass-echo's output, one sorted line per sample.
std::vector<std::string> normalise(const std::string& text, std::size_t* host_attitudes) {
  static const char* volatile_keys[] = {"host_receive_time_ns", "sample_time_ns", "hostname", "publisher", "port"};
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    auto j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
      out.push_back("unparsable: " + line);
      continue;
    }
    if (j.value("topic", "") == "device_status") continue;
    if (j.value("topic", "") == "attitude" && j.value("source", "") == "HOST") {
      ++*host_attitudes;
      continue;
    }
    for (const char* k : volatile_keys) j.erase(k);
    if (j.contains("device_id")) j["device_id"] = "golden/sim0";
    round_floats(j);
    out.push_back(j.dump());
  }
  std::sort(out.begin(), out.end());
  return out;
}
}  // namespace

TEST(ReplayGolden, CaptureThroughTheDaemonGivesTheGoldenEcho) {
  const std::string dir = scratch_dir("compassd-replay");
  const std::string config = dir + "/compassd.toml";
  // The device id carries the pid (other work trees may run this test on the same loopback
  // domain); the golden file says golden/sim0.
  const std::string device_id = "golden" + std::to_string(getpid()) + "/sim0";
  std::ofstream(config) << "[[device]]\nname = \"sim0\"\ndevice_id = \"" << device_id << "\"\nport = \"" << dir << "/replay0\"\n";
  const std::map<std::string, std::string> env = {{"CYCLONEDDS_URI", kLoopback}};
  ChildProcess daemon({kBin + "/compassd", "--config", config}, dir + "/compassd.out", dir + "/compassd.err", env);
  ChildProcess echo({kBin + "/compass-echo", "--topic", "all", "--json", "--device", device_id}, dir + "/echo.jsonl",
                    dir + "/echo.err", env);
  // The daemon publishes the (DISCONNECTED) status every second: once the echo prints it, it is subscribed.
  ASSERT_TRUE(wait_until([&] { return read_file(dir + "/echo.jsonl").find("device_status") != std::string::npos; }, 10s))
      << read_file(dir + "/compassd.err") << read_file(dir + "/echo.err");
  // The telemetry topics match on their own schedule, later than the status on a loaded machine.
  std::this_thread::sleep_for(1500ms);
  ChildProcess replay({kBin + "/compass-replay", kData + "sim0-seed42.ccap", "--pty", "--link", dir + "/replay0", "--hold", "1"},
                      dir + "/replay.out", dir + "/replay.err");
  const auto st = replay.wait(30s);
  ASSERT_TRUE(st);
  EXPECT_EQ(WEXITSTATUS(*st), 0) << read_file(dir + "/replay.err");
  // The echo may still be printing the tail of the replay: stop it once its telemetry (not the
  // status it prints every second) has been still for a second (a loaded machine delays it; a
  // fixed pause lost the last samples there).
  const auto telemetry_lines = [&] {
    std::stringstream in(read_file(dir + "/echo.jsonl"));
    std::size_t n = 0;
    for (std::string line; std::getline(in, line);) n += line.find("\"device_status\"") == std::string::npos;
    return n;
  };
  std::size_t printed = 0;
  wait_until([&] {
    const std::size_t now = telemetry_lines();
    const bool still = now == printed;
    printed = now;
    if (still) return true;
    std::this_thread::sleep_for(1s);
    return false;
  }, 15s);
  echo.signal(SIGTERM);
  echo.wait(3s);
  daemon.signal(SIGTERM);
  daemon.wait(5s);

  std::size_t host_attitudes = 0;
  const auto got = normalise(read_file(dir + "/echo.jsonl"), &host_attitudes);
  EXPECT_GT(host_attitudes, 100u) << "host fusion published nothing";
  const std::string golden_path = kData + "sim0-seed42.golden.jsonl";
  if (std::getenv("COMPASS_UPDATE_GOLDEN") != nullptr) {
    std::ofstream out(golden_path);
    for (const auto& l : got) out << l << '\n';
    GTEST_SKIP() << "golden output rewritten: " << golden_path << " (" << got.size() << " lines)";
  }
  std::vector<std::string> want;
  {
    std::ifstream in(golden_path);
    for (std::string l; std::getline(in, l);) {
      if (!l.empty()) want.push_back(l);
    }
  }
  ASSERT_GT(want.size(), 100u) << golden_path;
  std::vector<std::string> missing, extra;
  std::set_difference(want.begin(), want.end(), got.begin(), got.end(), std::back_inserter(missing));
  std::set_difference(got.begin(), got.end(), want.begin(), want.end(), std::back_inserter(extra));
  EXPECT_TRUE(missing.empty() && extra.empty())
      << missing.size() << " golden lines missing, " << extra.size() << " unexpected lines\nfirst missing: "
      << (missing.empty() ? "" : missing.front()) << "\nfirst unexpected: " << (extra.empty() ? "" : extra.front());
  fs::remove_all(dir);
}
