#include "calibration_recording.hpp"

#include <algorithm>
#include <cmath>

#include "device_loop.hpp"
#include "sim/sim_compass.hpp"
#include "sim/sim_time.hpp"

namespace compass::eval {

bool record_user_calibration(std::uint64_t seed, const sim::ErrorSpec& errors, const sim::EnvironmentSettings& env,
                             bool firmware, Recording& out, std::string& error) {
  out = {};
  std::uint64_t offset_us = 0;
  auto on_imu = [&](const SimImu& s) { out.imu.push_back({s.t_dev_us + offset_us, s.acc_m_s2, s.gyro_rad_s}); };
  auto on_mag = [&](const SimMag& s) { out.mag.push_back({s.t_dev_us + offset_us, s.mag_ut}); };
  const sim::MotionProfile cal(sim::ProfileId::kCalibration, seed, env.ambient_temperature_c);
  const struct {
    sim::ProfileId profile;
    double seconds;
  } parts[] = {{sim::ProfileId::kStability60, 10}, {sim::ProfileId::kCalibration, cal.cycle_s()}};
  for (const auto& part : parts) {
    SimRunSettings rs;
    rs.profile = part.profile;
    rs.seed = seed;
    rs.duration_s = part.seconds;
    rs.errors = errors;
    rs.environment = env;
    const bool ok = firmware ? run_device_simulation(rs, std::nullopt, on_imu, on_mag, nullptr, nullptr, error)
                             : run_simulation(rs, on_imu, on_mag, nullptr, error);
    if (!ok) return false;
    offset_us = out.imu.empty() ? 0 : out.imu.back().time_us + 5000;
  }
  return true;
}

UnitImuTruth unit_imu_truth(std::uint64_t seed, const sim::ErrorSpec& errors, const sim::EnvironmentSettings& env) {
  sim::SimClock clock(0.0);
  sim::SimCompassSettings cs;
  cs.profile = sim::ProfileId::kStability60;
  cs.seed = seed;
  cs.environment = env;
  cs.errors = errors;
  sim::SimCompass unit(cs, clock);
  UnitImuTruth t;
  const sim::M3& a = unit.errors().acc_matrix();
  const sim::V3 b = unit.errors().acc_bias_m_s2();
  t.acc_bias_m_s2 = {b.x, b.y, b.z};
  // The gyroscope's matrix has no accessor: probe a copy of the drawn errors with unit rates
  // (dt = 0: no bias walk) and take the bias out.
  sim::DeviceErrors probe = unit.errors();
  sim::Rng rng(1);
  const sim::V3 zero = probe.gyro_rad_s({0, 0, 0}, 25.0, 0.0, rng);
  const sim::V3 e[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int j = 0; j < 3; ++j) {
    const sim::V3 col = probe.gyro_rad_s(e[j], 25.0, 0.0, rng) - zero;
    t.gyro_matrix[0][j] = col.x;
    t.gyro_matrix[1][j] = col.y;
    t.gyro_matrix[2][j] = col.z;
    for (int i = 0; i < 3; ++i) t.acc_matrix[i][j] = a.m[i][j];
  }
  return t;
}

double correction_error(const fusion::Mat3d& c, const fusion::Mat3d& truth) {
  double worst = 0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double v = 0;
      for (int k = 0; k < 3; ++k) v += c[i][k] * truth[k][j];
      worst = std::max(worst, std::fabs(v - (i == j ? 1.0 : 0.0)));
    }
  }
  return worst;
}

}  // namespace compass::eval
