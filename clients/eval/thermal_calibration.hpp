// The temperature calibration of a simulated unit, as a climate-chamber procedure would do it: the
// `thermal` profile (level and upside-down holds at -30..50 °C) recorded through the same pipeline
// as the test (firmware core or drivers only), soaked rests found in the data, the bias tempcos
// fitted (bridge/fusion/thermal_fit). The chamber run draws its own noise realisation: the unit
// (its errors) is the same, the noise is not the test's.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bridge/fusion/thermal_fit.hpp"
#include "sim/environment.hpp"
#include "sim/error_model.hpp"

namespace compass::eval {

struct ThermalCalibration {
  std::vector<fusion::ThermalRest> rests;
  fusion::ThermalFitResult fit;
  std::size_t samples{0};                 // IMU samples recorded
  double duration_s{0};                   // simulated chamber time
  // The unit's true tempcos (from its drawn errors), for the report only.
  fusion::Vec3d true_acc_tempco_m_s2_per_c{}, true_gyro_tempco_rad_s_per_c{};
};

// The chamber run's noise realisation for a test run that uses `test_noise_realisation`.
inline std::uint32_t chamber_noise_realisation(std::uint32_t test_noise_realisation) {
  return test_noise_realisation + 1;
}

// reference_temperature_c: the temperature the unit's other calibration (the tumble) was done at.
// errors.noise_realisation is the chamber run's (see chamber_noise_realisation).
bool run_thermal_calibration(std::uint64_t seed, const sim::ErrorSpec& errors, const sim::EnvironmentSettings& env,
                             bool firmware, double reference_temperature_c, ThermalCalibration& out,
                             std::string& error);

}  // namespace compass::eval
