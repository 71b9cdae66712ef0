// The ARM image feeding the real daemon: build/firmware/compass-qemu.elf under qemu-system-arm -M
// stm32vldiscovery -serial pty, compassd configured with that pty at 230400 baud, and what a DDS
// subscriber sees: the device STREAMING, its DEVICE_INFO, and the device's own attitude (source
// DEVICE, a unit quaternion) from the emulated firmware's estimator.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>

#include "../integration/child_process.hpp"
#include "../integration/subscriber.hpp"
#include "../integration/test_env.hpp"
#include "qemu_runner.hpp"

using namespace compass::test;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

TEST(QemuCompassd, TheEmulatedDevicesAttitudeReachesDds) {
  const auto qemu = compass::testing::find_qemu();
  if (!qemu) GTEST_SKIP() << "qemu-system-arm not installed";
  const std::string image = std::string(COMPASS_FIRMWARE_DIR) + "/compass-qemu.elf";
  if (!fs::exists(image)) GTEST_SKIP() << image << " not built (configure with COMPASS_FIRMWARE=ON and arm-none-eabi-gcc)";
  setenv("CYCLONEDDS_URI", kLoopback.c_str(), 1);
  const std::string dir = scratch_dir("qemu-compassd");

  ChildProcess vm({*qemu, "-M", "stm32vldiscovery", "-display", "none", "-monitor", "none", "-serial", "pty", "-kernel", image},
                  dir + "/qemu.out", dir + "/qemu.err");
  // QEMU names the pty it made: "char device redirected to /dev/pts/N (label serial0)".
  std::string pty;
  const std::regex redirected("char device redirected to (/dev/pts/[0-9]+)");
  ASSERT_TRUE(wait_until([&] {
    std::smatch m;
    const std::string said = read_file(dir + "/qemu.out") + read_file(dir + "/qemu.err");
    if (std::regex_search(said, m, redirected)) pty = m[1];
    return !pty.empty() || !vm.running();
  }, 20s)) << read_file(dir + "/qemu.err");
  ASSERT_FALSE(pty.empty()) << "QEMU: " << read_file(dir + "/qemu.out") << read_file(dir + "/qemu.err");

  const std::string id = "qemu" + std::to_string(getpid()) + "/qemu0";
  const std::string config = dir + "/compassd.toml";
  std::ofstream(config) << "[[device]]\nname = \"qemu0\"\ndevice_id = \"" << id << "\"\nport = \"" << pty
                        << "\"\nbaud = 230400\n";
  ChildProcess daemon({kBin + "/compassd", "--config", config}, dir + "/compassd.out", dir + "/compassd.err",
                      {{"CYCLONEDDS_URI", kLoopback}});
  Subscriber sub;
  // The status comes once a second: wait for one that counts the frames behind those attitudes.
  ASSERT_TRUE(wait_until([&] { return sub.streaming(id) && sub.device[id].size() >= 50 && sub.status[id].frames_ok > 100; }, 60s))
      << "status " << (sub.status.count(id) ? static_cast<int>(sub.status[id].link_state) : -1) << ", "
      << sub.device[id].size() << " device attitudes\n"
      << read_file(dir + "/compassd.err");
  EXPECT_TRUE(vm.running());
  EXPECT_TRUE(daemon.running());
  ASSERT_TRUE(sub.info.count(id));
  EXPECT_GT(sub.info[id].accel_scale_m_s2, 0.0);
  for (const auto& a : sub.device[id]) {
    EXPECT_EQ(a.source, compass_msg_DEVICE);
    const double* q = a.q_body_to_enu;
    const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    EXPECT_NEAR(norm, 1.0, 1e-3);
  }
  const auto& st = sub.status[id];
  EXPECT_EQ(st.crc_errors, 0u);
  EXPECT_GT(st.frames_ok, 100u);
  std::printf("compassd from QEMU on %s: %zu device attitudes, %llu frames, %llu CRC errors\n", pty.c_str(),
              sub.device[id].size(), static_cast<unsigned long long>(st.frames_ok),
              static_cast<unsigned long long>(st.crc_errors));
  daemon.signal(SIGTERM);
  const auto stopped = daemon.wait(10s);
  EXPECT_TRUE(stopped && WIFEXITED(*stopped) && WEXITSTATUS(*stopped) == 0);
  vm.signal(SIGKILL);
  vm.wait(5s);
  fs::remove_all(dir);
}
