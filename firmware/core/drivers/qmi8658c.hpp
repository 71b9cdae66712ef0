// QMI8658C 6-axis IMU driver (register map: SENSORS.md §2). Probes both addresses, soft reset with
// completion check, one self-test of accelerometer and gyroscope at start-up (§2.6; the trigger bits
// are cleared afterwards for streaming), 6DOF with address auto-increment, data-ready by STATUS0,
// and one burst of sample counter, temperature, accelerometer and gyroscope per sample.
#pragma once

#include <cstdint>

#include "core/bus/clock.hpp"
#include "core/bus/i2c_bus.hpp"
#include "core/drivers/driver_result.hpp"

namespace compass::core::drivers {

struct ImuSettings {
  std::uint8_t acc_range_code{2};   // CTRL2 aFS: 0 ±2 g, 1 ±4 g, 2 ±8 g, 3 ±16 g
  std::uint8_t gyro_range_code{6};  // CTRL3 gFS, datasheet mapping: 0 ±16 dps .. 6 ±1024 dps
  std::uint8_t odr_code{5};         // CTRL2/3 ODR: 4 = 448.4 Hz, 5 = 224.2 Hz, 6 = 112.1 Hz (6DOF)
  std::uint8_t ctrl5_lpf{0x77};     // CTRL5: both LPFs on, mode 11 (13.37 % of ODR: 30 Hz at 224.2 Hz)
};

namespace qmi8658c {
inline constexpr std::uint8_t kAddressPrimary = 0x6B, kAddressAlternate = 0x6A;  // SA0 polarity varies
inline constexpr std::uint8_t kRegWhoAmI = 0x00, kRegRevision = 0x01;
inline constexpr std::uint8_t kRegCtrl1 = 0x02, kRegCtrl2 = 0x03, kRegCtrl3 = 0x04, kRegCtrl5 = 0x06;
inline constexpr std::uint8_t kRegCtrl6 = 0x07, kRegCtrl7 = 0x08;
inline constexpr std::uint8_t kRegStatusInt = 0x2D, kRegStatus0 = 0x2E;
inline constexpr std::uint8_t kRegTimestamp = 0x30;  // 24-bit sample counter, then TEMP, AX..GZ
inline constexpr std::uint8_t kRegResetDone = 0x4D;  // reads 0x80 when the soft reset has completed
inline constexpr std::uint8_t kRegSelfTest = 0x51;   // dVX..dVZ: self-test results (Rev A)
inline constexpr std::uint8_t kRegReset = 0x60;
inline constexpr std::uint8_t kWhoAmI = 0x05, kResetCommand = 0xB0, kResetDoneValue = 0x80;
inline constexpr std::uint8_t kCtrl1AutoIncrement = 0x40;  // ADDR_AI = 1, BE = 0
inline constexpr std::uint8_t kSelfTestBit = 0x80;         // aST / gST trigger
inline constexpr std::uint8_t kCtrl7AccGyro = 0x03;
inline constexpr std::uint8_t kStatus0Acc = 0x01, kStatus0Gyro = 0x02;
inline constexpr std::uint32_t kResetTimeoutUs = 20000;    // done within 15 ms (ZA)
inline constexpr std::uint32_t kSelfTestTimeoutUs = 100000;
inline constexpr std::size_t kSampleBurst = 17;            // 0x30..0x40
constexpr float odr_hz(std::uint8_t code) {
  // 6DOF effective rates (Rev A): 7174.4 Hz >> code
  return code <= 8 ? 7174.4f / static_cast<float>(1u << code) : 0.f;
}
constexpr float acc_counts_per_g(std::uint8_t code) { return 16384.f / static_cast<float>(1u << (code & 3u)); }
constexpr float gyro_counts_per_dps(std::uint8_t code) { return 2048.f / static_cast<float>(1u << (code & 7u)); }
constexpr float acc_full_scale_g(std::uint8_t code) { return static_cast<float>(2u << (code & 3u)); }
constexpr float gyro_full_scale_dps(std::uint8_t code) { return static_cast<float>(16u << (code & 7u)); }
inline constexpr float kTempCountsPerC = 256.f;
// Low-frequency group delay of the gyroscope low-pass (CTRL5 gLPF_EN, gLPF_MODE), in samples: the
// filter taken as first order at its bandwidth (2.66/3.63/5.39/13.37 % of ODR, SENSORS.md §2.4),
// y += a (x - y) with a = 1 - exp(-2 pi f), delays by (1 - a) / a = 1 / (exp(2 pi f) - 1) samples.
constexpr float gyro_lpf_delay_samples(std::uint8_t ctrl5) {
  constexpr float kDelay[4] = {5.4972f, 3.9034f, 2.4810f, 0.75958f};
  return (ctrl5 & 0x10u) != 0 ? kDelay[(ctrl5 >> 5) & 3u] : 0.f;
}
// The same in seconds at an ODR code; what the estimator's output is extrapolated over.
constexpr float gyro_delay_s(std::uint8_t ctrl5, std::uint8_t odr_code) {
  return odr_hz(odr_code) > 0.f ? gyro_lpf_delay_samples(ctrl5) / odr_hz(odr_code) : 0.f;
}
}  // namespace qmi8658c

struct ImuSample {
  std::int16_t acc_counts[3]{};
  std::int16_t gyro_counts[3]{};
  std::int16_t temp_counts{0};        // 256 per °C
  std::uint32_t sample_counter{0};    // the chip's 24-bit TIMESTAMP
  bool acc_saturated{false};
  bool gyro_saturated{false};
};

struct ImuSelfTest {
  bool run{false};
  bool acc_passed{false};
  bool gyro_passed{false};
  float acc_mg[3]{};
  float gyro_dps[3]{};
};

class Qmi8658c {
 public:
  Qmi8658c(bus::I2cBus& bus, bus::Clock& clock) : bus_(bus), clock_(clock) {}
  // Probe, soft reset, CTRL1, (self-test if asked), then the streaming configuration with read-back.
  DriverResult init(const ImuSettings& settings, bool run_self_test);
  // Poll STATUS0; when the accelerometer and gyroscope both have new data, read the burst.
  DriverResult read_if_ready(ImuSample& out);
  float acc_counts_per_g() const { return qmi8658c::acc_counts_per_g(settings_.acc_range_code); }
  float gyro_counts_per_dps() const { return qmi8658c::gyro_counts_per_dps(settings_.gyro_range_code); }
  float odr_hz() const { return qmi8658c::odr_hz(settings_.odr_code); }
  std::uint8_t address() const { return address_; }
  std::uint8_t chip_id() const { return who_am_i_; }
  std::uint8_t revision() const { return revision_; }
  const ImuSelfTest& self_test() const { return self_test_; }
  const ImuSettings& settings() const { return settings_; }

 private:
  DriverResult wait_register(std::uint8_t reg, std::uint8_t mask, std::uint8_t value, std::uint32_t timeout_us);
  DriverResult run_self_test_of(bool gyro);
  DriverResult write(std::uint8_t reg, std::uint8_t value);

  bus::I2cBus& bus_;
  bus::Clock& clock_;
  ImuSettings settings_{};
  ImuSelfTest self_test_{};
  std::uint8_t address_{qmi8658c::kAddressPrimary};
  std::uint8_t who_am_i_{0};
  std::uint8_t revision_{0};
};

}  // namespace compass::core::drivers
