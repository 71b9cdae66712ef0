// The whole device pipeline in simulation: h-device's register-level models under the real
// firmware core (core::device::Device: drivers, calibration, the float ahrs estimator, telemetry),
// its serial byte stream decoded by the protocol decoder, and the samples turned into SI with
// DEVICE_INFO's scales, as compassd does. A calibration is sent as a SET_CALIBRATION frame.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "protocol/messages.hpp"
#include "sim_pipeline.hpp"

namespace compass::eval {

struct DeviceAttitude {
  std::uint64_t t_dev_us{0};
  double q_body_to_magnetic_enu[4]{1, 0, 0, 0};  // as the device sends it (no declination)
  std::uint16_t flags{0};
  SimTruth truth{};                              // the simulator's truth at t_dev_us
};

struct DeviceLoopCounters {
  std::uint64_t frames_ok{0}, crc_errors{0}, raw_imu{0}, raw_mag{0}, attitude{0}, acks{0}, nacks{0};
  std::uint32_t calibration_id_reported{0};      // from DEVICE_INFO / CALIBRATION after SET_CALIBRATION
};

// Runs the firmware on the simulated unit for settings.duration_s; sends `calibration` first when
// given. Returns false with `error` when the device never reported DEVICE_INFO.
bool run_device_simulation(const SimRunSettings& settings, const std::optional<protocol::CalibrationModel>& calibration,
                           const std::function<void(const SimImu&)>& on_imu,
                           const std::function<void(const SimMag&)>& on_mag,
                           const std::function<void(const DeviceAttitude&)>& on_attitude, DeviceLoopCounters* counters,
                           std::string& error);

}  // namespace compass::eval
