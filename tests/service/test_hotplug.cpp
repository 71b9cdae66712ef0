// Hotplug: links appearing in a watched directory that does not exist yet (as udev's
// /dev/compass/by-serial/ before the first compass) become devices named after the link, streaming
// over DDS; a link that goes ends its session; a configured device wins over a link that resolves
// to the same pty. The links point to fake devices on ptys; the daemon runs in-process.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>

#include "bridge/bridge_domain.hpp"
#include "bridge/dds/reader.hpp"
#include "bridge/qos_profiles.hpp"
#include "fake_device.hpp"
#include "pty_pair.hpp"
#include "run_io.hpp"
#include "../bridge/loopback_env.hpp"
#include "../integration/subscriber.hpp"
#include "service/daemon.hpp"
#include "service/hotplug_watch.hpp"

using namespace compass::service;
using compass::test::PtyDevice;
using compass::test::run_until;
namespace asio = boost::asio;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {
const std::string kHost = "hotplug" + std::to_string(getpid());

// The integration tests' subscriber; streaming here also means the status instance is alive.
struct StatusSubscriber : compass::test::Subscriber {
  bool streaming(const std::string& id) { return compass::test::Subscriber::streaming(id) && !gone.count(id); }
};

class Hotplug : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { compass::test::use_loopback_dds(); }
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("compassd-hotplug-" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};
}  // namespace

TEST(HotplugDevices, LinksBecomeDefaultDevicesUnlessConfigured) {
  const fs::path dir = fs::temp_directory_path() / ("compassd-hotplug-unit-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "ttyUSB0").put('x');
  fs::create_symlink(dir / "ttyUSB0", dir / "by-id-link");
  const std::vector<HotplugLink> present = {{"A123", (dir / "serial/A123").string(), (dir / "ttyUSB1").string()},
                                            {"B456", (dir / "serial/B456").string(), (dir / "ttyUSB0").string()},
                                            {"bow", (dir / "serial/bow").string(), (dir / "ttyUSB2").string()}};
  DeviceConfig configured;
  configured.name = "mast";
  configured.port = (dir / "by-id-link").string();  // resolves to ttyUSB0, like B456
  DeviceConfig named;
  named.name = "bow";
  named.port = "/dev/ttyS9";
  DeviceConfig defaults;
  defaults.baud = 115200;
  const auto devices = hotplug_devices(present, {configured, named}, defaults, "hostA");
  ASSERT_EQ(devices.size(), 1u);
  EXPECT_EQ(devices[0].name, "A123");
  EXPECT_EQ(devices[0].port, (dir / "serial/A123").string());
  EXPECT_EQ(devices[0].device_id, "hostA/A123");
  EXPECT_EQ(devices[0].baud, 115200u);
  fs::remove_all(dir);
}

TEST_F(Hotplug, WatchFollowsADirectoryCreatedLater) {
  asio::io_context io;
  const fs::path watched = dir_ / "compass/by-serial";
  std::vector<std::vector<HotplugLink>> changes;
  HotplugWatch watch(io, watched.string(), [&](const std::vector<HotplugLink>& p) { changes.push_back(p); });
  std::string error;
  ASSERT_TRUE(watch.start(error)) << error;
  EXPECT_TRUE(watch.present().empty());
  std::ofstream(dir_ / "tty0").put('x');
  fs::create_directories(watched);
  fs::create_symlink(dir_ / "tty0", watched / "S1");
  ASSERT_TRUE(run_until(io, [&] { return watch.present().size() == 1; }, 5s));
  EXPECT_EQ(watch.present()[0].name, "S1");
  EXPECT_EQ(watch.present()[0].target, fs::canonical(dir_ / "tty0").string());
  fs::create_symlink(dir_ / "missing", watched / "dangling");  // resolves to nothing: not a device
  fs::remove(watched / "S1");
  ASSERT_TRUE(run_until(io, [&] { return watch.present().empty(); }, 5s));
  // The whole tree goes and comes back (udev removes empty directories).
  fs::remove_all(dir_ / "compass");
  fs::create_directories(watched);
  fs::create_symlink(dir_ / "tty0", watched / "S2");
  ASSERT_TRUE(run_until(io, [&] { return watch.present().size() == 1 && watch.present()[0].name == "S2"; }, 5s));
  EXPECT_GE(changes.size(), 3u);
}

TEST_F(Hotplug, DaemonOpensASessionPerLinkAndEndsItWhenTheLinkGoes) {
  asio::io_context io;
  PtyDevice a(io), b(io);
  a.dev.stream(10ms);
  b.dev.stream(10ms);
  const fs::path watched = dir_ / "compass/by-serial";
  // b is configured through a link of its own; a hot-plugged link to the same pty must not open it twice.
  fs::create_symlink(b.pty.slave_path(), dir_ / "bow-link");
  Config cfg;
  DeviceConfig bow;
  bow.name = "bow";
  bow.device_id = kHost + "/bow";
  bow.port = (dir_ / "bow-link").string();
  cfg.devices = {bow};
  cfg.hotplug.enabled = true;
  cfg.hotplug.directory = watched.string();
  DaemonOptions opts;
  opts.handle_signals = false;
  opts.hostname = kHost;
  Daemon daemon(io, cfg, opts);
  ASSERT_TRUE(daemon.start());
  EXPECT_EQ(daemon.device_count(), 1u);
  StatusSubscriber sub;

  fs::create_directories(watched);
  fs::create_symlink(a.pty.slave_path(), watched / "FT1234");
  fs::create_symlink(b.pty.slave_path(), watched / "FT5678");
  ASSERT_TRUE(run_until(io, [&] { return sub.streaming(kHost + "/FT1234") && sub.streaming(kHost + "/bow"); }, 10s))
      << daemon.status_text();
  ASSERT_NE(daemon.device("FT1234"), nullptr);
  EXPECT_EQ(daemon.device("FT5678"), nullptr) << "the configured bow has that pty";
  EXPECT_EQ(daemon.device_count(), 2u);

  fs::remove(watched / "FT1234");
  ASSERT_TRUE(run_until(io, [&] { sub.poll(); return daemon.device("FT1234") == nullptr && sub.gone.count(kHost + "/FT1234"); }, 5s));
  EXPECT_TRUE(sub.streaming(kHost + "/bow"));

  // A reload that drops bow frees its pty for the hot-plugged link.
  Config next = cfg;
  next.devices.clear();
  daemon.apply(next);
  ASSERT_TRUE(run_until(io, [&] { return sub.streaming(kHost + "/FT5678"); }, 10s)) << daemon.status_text();
  EXPECT_EQ(daemon.device_count(), 1u);
  daemon.stop();
}
