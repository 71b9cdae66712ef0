#include "thermal_calibration.hpp"

#include <optional>

#include "device_loop.hpp"
#include "sim/motion_profile.hpp"
#include "sim/sim_compass.hpp"
#include "sim/sim_time.hpp"
#include "sim_pipeline.hpp"

namespace compass::eval {
bool run_thermal_calibration(std::uint64_t seed, const sim::ErrorSpec& errors, const sim::EnvironmentSettings& env,
                             bool firmware, double reference_temperature_c, ThermalCalibration& out,
                             std::string& error) {
  out = {};
  SimRunSettings rs;
  rs.profile = sim::ProfileId::kThermal;
  rs.seed = seed;
  rs.errors = errors;
  rs.environment = env;
  const sim::MotionProfile profile(rs.profile, seed, env.ambient_temperature_c);
  rs.duration_s = profile.cycle_s() - 60.0;  // one pass, without the final ramp back to the start
  out.duration_s = rs.duration_s;

  std::vector<fusion::ThermalSample> samples;
  samples.reserve(std::size_t(rs.duration_s * 230));
  auto on_imu = [&](const SimImu& s) {
    if (s.saturated) return;
    fusion::ThermalSample t;
    t.time_us = s.t_dev_us;
    t.acc_m_s2 = s.acc_m_s2;
    t.gyro_rad_s = s.gyro_rad_s;
    t.temperature_c = s.temperature_c;  // the IMU's TEMP register as the host decodes it (NaN: none)
    samples.push_back(t);
  };
  auto on_mag = [](const SimMag&) {};
  const bool ran = firmware ? run_device_simulation(rs, std::nullopt, on_imu, on_mag, nullptr, nullptr, error)
                            : run_simulation(rs, on_imu, on_mag, nullptr, error);
  if (!ran) return false;
  out.samples = samples.size();

  fusion::ThermalRestSettings rest;
  rest.gravity_m_s2 = sim::kGravity_m_s2;
  out.rests = fusion::find_thermal_rests(samples, rest);
  fusion::assign_face_gravity(out.rests, sim::kGravity_m_s2);
  fusion::ThermalFitSettings fs;
  fs.reference_temperature_c = reference_temperature_c;
  out.fit = fusion::fit_thermal(out.rests, fs);

  // The truth, from the unit's drawn errors (bias change over 1 °C about the reference).
  sim::SimClock clock(0.0);
  sim::SimCompassSettings cs;
  cs.profile = rs.profile;
  cs.seed = seed;
  cs.environment = env;
  cs.errors = errors;
  const sim::SimCompass unit(cs, clock);
  const double t0 = reference_temperature_c;
  const sim::V3 a0 = unit.errors().acc_m_s2({0, 0, 0}, t0), a1 = unit.errors().acc_m_s2({0, 0, 0}, t0 + 1);
  const sim::V3 g0 = unit.errors().gyro_bias_rad_s(t0), g1 = unit.errors().gyro_bias_rad_s(t0 + 1);
  out.true_acc_tempco_m_s2_per_c = {a1.x - a0.x, a1.y - a0.y, a1.z - a0.z};
  out.true_gyro_tempco_rad_s_per_c = {g1.x - g0.x, g1.y - g0.y, g1.z - g0.z};
  return true;
}

}  // namespace compass::eval
