// The embedding API of the compass firmware core: one Device per compass, built from the four things
// a platform provides (an I2C bus with the three sensors on it, a µs clock, the serial byte link, a
// parameter store) plus the MCU's identity. The STM32 image, the QEMU image and compass-sim all run
// exactly this code:
//
//   static compass::core::device::Device device(i2c, clock, uart, storage, identity);
//   device.init();                 // parameters, sensors, self-test, 0x00 + DEVICE_INFO unasked
//   for (;;) {
//     device.poll();               // never blocks: commands, due sensor reads, estimator, telemetry
//     if (device.reboot_requested()) platform_reset();   // REBOOT was ACKed and handed to the link
//   }
//
// No heap, no exceptions; all state lives in the Device object (several can run in one process).
// The private members may change between versions; the public API is the stable part.
#pragma once

#include <cstdint>

#include "core/ahrs/ahrs.hpp"
#include "core/bus/byte_transport.hpp"
#include "core/bus/clock.hpp"
#include "core/bus/i2c_bus.hpp"
#include "core/device/device_types.hpp"
#include "core/device/param_storage.hpp"
#include "core/device/params.hpp"
#include "core/device/rate_gate.hpp"
#include "core/device/retry_bus.hpp"
#include "core/device/sensor_slot.hpp"
#include "core/drivers/hp5806.hpp"
#include "core/drivers/qmc5883l.hpp"
#include "core/drivers/qmi8658c.hpp"
#include "core/thesis/thesis_estimator.hpp"
#include "protocol/codec.hpp"

namespace compass::core::device {

class Device {
 public:
  Device(bus::I2cBus& i2c, bus::Clock& clock, bus::ByteTransport& link, ParamStorage& storage,
         const DeviceIdentity& identity, Preset defaults = Preset::kMoving);
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;

  // Load parameters (defaults if blank or corrupt), count the boot, initialise and self-test the
  // sensors (a missing one is reported in STATUS, the rest keeps working), send 0x00 + DEVICE_INFO.
  void init();
  // One pass of the main loop; returns quickly (bounded by a few sensor reads and estimator updates).
  void poll();
  // Earliest device time (µs) at which poll() has something to do; a platform may sleep until then
  // or until a byte arrives. compass-sim steps simulated time with it.
  std::uint64_t next_due_us() const;
  // REBOOT was received and acknowledged; the platform resets (the Device never does).
  bool reboot_requested() const { return reboot_requested_; }

  // Read-only introspection (what STATUS and DEVICE_INFO report).
  const DeviceCounters& counters() const { return counters_; }
  const Params& params() const { return params_; }
  protocol::CalibrationState calibration_state() const { return calibration_state_; }
  // The current estimate (identity and kFlagInitialising while there is none).
  EstimatorOutput<float> attitude() const;

 private:
  struct CalibrationRun {
    protocol::CalibrationKind kind{protocol::CalibrationKind::kMagnetometer};
    std::uint64_t end_us{0};
    float min[3]{}, max[3]{};
    float sum[3]{}, sum_lo[3]{};  // compensated: sum + sum_lo as exact as a double accumulator
    float gyro_min[3]{}, gyro_max[3]{};
    std::uint32_t samples{0};
    std::uint8_t octants{0};
  };

  // device.cpp
  void load_params();
  void init_sensors(std::uint64_t now_us);
  void init_imu(bool self_test);
  void init_mag();
  void init_baro();
  void configure_streams();
  void select_estimator();
  void service_imu(std::uint64_t now_us);
  void service_mag(std::uint64_t now_us);
  void service_baro(std::uint64_t now_us);
  void service_timers(std::uint64_t now_us);
  void bus_error(SensorSlot& slot, std::uint32_t& counter, std::uint64_t now_us);
  void update_health(std::uint64_t now_us);
  Estimator<float>* estimator();
  const Estimator<float>* estimator() const;
  // device_commands.cpp
  void service_rx(std::uint64_t now_us);
  void handle_command(const protocol::Message& m, std::uint64_t now_us);
  protocol::ResultCode set_rates(const protocol::Rates& requested);
  bool save_params();
  void calibration_sample_mag(const float mag_ut[3]);
  void calibration_sample_gyro(const float gyro_rad_s[3]);
  void finish_calibration(std::uint64_t now_us);
  // device_telemetry.cpp
  template <typename T>
  bool send(const T& payload, std::uint64_t t_us, std::uint8_t flags = 0);
  bool send_device_info(std::uint8_t flags);
  bool send_status(std::uint64_t now_us);
  bool send_calibration();
  bool send_ack(const protocol::Header& command, protocol::ResultCode result);

  bus::I2cBus& i2c_;
  bus::Clock& clock_;
  bus::ByteTransport& link_;
  ParamStorage& storage_;
  DeviceIdentity identity_;
  Preset preset_;
  Params params_{};
  DeviceCounters counters_{};
  bool reboot_requested_{false};

  RetryBus bus_;  // what the drivers use (declared before them)
  drivers::Qmi8658c imu_;
  drivers::Qmc5883l mag_;
  drivers::Hp5806 baro_;
  SensorSlot imu_slot_{}, mag_slot_{}, baro_slot_{};
  std::uint32_t last_imu_counter_{0};
  bool have_imu_counter_{false};
  bool mag_first_sample_{true};  // a DOR before the first read is no loss
  float last_imu_temp_c_{25.f};

  thesis::ThesisEstimator<float> thesis_{};
  ahrs::Ahrs<float> ahrs_{};
  EstimatorOutput<float> last_output_{};
  // The newest calibrated field sample, handed to the estimator with the next IMU sample: the
  // estimator's attitude then already includes the gyro up to (or past) the field's instant, as on
  // the host, instead of lagging up to one IMU period behind it (which the latency learning cannot
  // undo, it only looks back).
  SensorReading<float> pending_mag_{};

  RateGate imu_gate_{}, mag_gate_{}, attitude_gate_{}, env_gate_{}, status_gate_{}, info_gate_{};
  protocol::CalibrationState calibration_state_{protocol::CalibrationState::kNone};
  CalibrationRun calibration_run_{};
  std::uint32_t calibration_counter_{0};

  protocol::Encoder encoder_{};
  protocol::Decoder decoder_{};
  std::uint64_t rx_rejected_seen_{0};
  std::uint64_t busy_us_{0};
  std::uint64_t load_window_start_us_{0};
};

}  // namespace compass::core::device
