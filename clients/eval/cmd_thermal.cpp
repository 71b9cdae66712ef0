// compass-eval thermal [--seed S] [--json] [--pipeline firmware|models] [--noise-realisation N]
//                     [--without ERROR_SOURCE]...
// The temperature calibration of one simulated unit in a climate chamber (the `thermal` profile:
// level and upside-down holds at -30..50 °C): the soaked rests found in the data, the fitted
// accelerometer and gyroscope bias tempcos per axis beside the unit's true ones, the fit's quality
// (residuals, span, rests, the quadratic check) and its pass/fail with reasons. Reference
// temperature: the ambient one the tumble calibration is done at. --noise-realisation: the chamber
// run's noise (default 1, the one `turntable --profile tempsweep` calibrates with; the test itself
// runs 0). Exit 0 when the fit passes.
#include <cmath>
#include <cstdio>
#include <memory>
#include <cstdlib>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "command_registry.hpp"
#include "sim_pipeline.hpp"
#include "thermal_calibration.hpp"

namespace compass::eval {
namespace {

constexpr double kMg = 9.80665e-3;
constexpr double kDps = 3.14159265358979323846 / 180.0;
constexpr const char* kAxis[3] = {"x", "y", "z"};

struct ThermalOptions {
  SimUnitOptions unit;
  std::uint32_t noise_realisation{chamber_noise_realisation(0)};  // as before a turntable test run
};

int run_thermal(const ThermalOptions& o) {
  const std::uint64_t seed = o.unit.seed;
  const bool json = o.unit.json, firmware = o.unit.firmware;
  sim::ErrorSpec errors = o.unit.errors;
  errors.noise_realisation = o.noise_realisation;
  sim::EnvironmentSettings env{};
  double unc = 0;
  if (!wmm_environment(env, unc)) {
    std::fprintf(stderr, "compass-eval thermal: WMM2025 refused the simulated place/date\n");
    return 1;
  }
  ThermalCalibration tc;
  std::string error;
  if (!run_thermal_calibration(seed, errors, env, firmware, env.ambient_temperature_c, tc, error)) {
    std::fprintf(stderr, "compass-eval thermal: %s\n", error.c_str());
    return 1;
  }
  const auto& f = tc.fit;
  const auto& q = f.quality;
  if (json) {
    for (const auto& r : tc.rests) {
      nlohmann::json row{{"rest", true}, {"temperature_c", r.temperature_c}, {"duration_s", r.duration_s},
                         {"samples", r.samples}, {"known", r.known}, {"specific_force_m_s2", r.known_specific_force_m_s2},
                         {"acc_mean_m_s2", r.acc_mean_m_s2}, {"gyro_mean_rad_s", r.gyro_mean_rad_s}};
      std::printf("%s\n", row.dump().c_str());
    }
    for (int a = 0; a < 3; ++a) {
      nlohmann::json row{{"axis", kAxis[a]},
                         {"acc_tempco_m_s2_per_c", f.acc[a].tempco_per_c},
                         {"acc_tempco_se_m_s2_per_c", f.acc[a].tempco_se_per_c},
                         {"acc_tempco_true_m_s2_per_c", tc.true_acc_tempco_m_s2_per_c[std::size_t(a)]},
                         {"acc_residual_m_s2", f.acc[a].residual_rms},
                         {"acc_quadratic_m_s2_per_c2", f.acc[a].quadratic_per_c2},
                         {"acc_quadratic_t", f.acc[a].quadratic_t},
                         {"acc_quadratic_warranted", f.acc[a].quadratic_warranted},
                         {"gyro_tempco_rad_s_per_c", f.gyro[a].tempco_per_c},
                         {"gyro_tempco_se_rad_s_per_c", f.gyro[a].tempco_se_per_c},
                         {"gyro_tempco_true_rad_s_per_c", tc.true_gyro_tempco_rad_s_per_c[std::size_t(a)]},
                         {"gyro_residual_rad_s", f.gyro[a].residual_rms},
                         {"gyro_quadratic_t", f.gyro[a].quadratic_t},
                         {"gyro_quadratic_warranted", f.gyro[a].quadratic_warranted}};
      std::printf("%s\n", row.dump().c_str());
    }
    nlohmann::json summary{{"summary", true},          {"seed", seed},
                           {"noise_realisation", errors.noise_realisation},
                           {"pass", f.pass},           {"reasons", f.reasons},
                           {"warnings", f.warnings},   {"reference_temperature_c", f.reference_temperature_c},
                           {"rests", q.rests},         {"rests_ignored", q.rests_ignored},
                           {"temperature_levels", q.temperature_levels},
                           {"orientation_groups", q.orientation_groups},
                           {"min_temperature_c", q.min_temperature_c}, {"max_temperature_c", q.max_temperature_c},
                           {"span_c", q.span_c},       {"acc_residual_m_s2", q.acc_residual_m_s2},
                           {"gyro_residual_rad_s", q.gyro_residual_rad_s}, {"samples", tc.samples},
                           {"chamber_s", tc.duration_s}};
    std::printf("%s\n", summary.dump().c_str());
    std::fflush(stdout);
    return f.pass ? 0 : 1;
  }
  std::printf("thermal calibration, seed %llu, pipeline %s: %.0f s chamber run, %zu IMU samples\n",
              static_cast<unsigned long long>(seed), firmware ? "firmware" : "models", tc.duration_s, tc.samples);
  std::printf("%zu rests (%zu ignored), %zu temperature levels %.1f..%.1f C (span %.1f C), %zu orientations, "
              "reference %.1f C\n\n",
              q.rests, q.rests_ignored, q.temperature_levels, q.min_temperature_c, q.max_temperature_c, q.span_c,
              q.orientation_groups, f.reference_temperature_c);
  std::printf("axis | acc tempco mg/C: fit  (se)       true    | resid mg | quad t | gyro tempco dps/C: fit  (se)        "
              "true    | resid dps | quad t\n");
  for (int a = 0; a < 3; ++a) {
    std::printf("%4s | %9.4f (%8.5f) %9.4f | %8.4f | %6.1f | %10.5f (%9.6f) %10.5f | %9.5f | %6.1f\n", kAxis[a],
                f.acc[a].tempco_per_c / kMg, f.acc[a].tempco_se_per_c / kMg,
                tc.true_acc_tempco_m_s2_per_c[std::size_t(a)] / kMg, f.acc[a].residual_rms / kMg, f.acc[a].quadratic_t,
                f.gyro[a].tempco_per_c / kDps, f.gyro[a].tempco_se_per_c / kDps,
                tc.true_gyro_tempco_rad_s_per_c[std::size_t(a)] / kDps, f.gyro[a].residual_rms / kDps,
                f.gyro[a].quadratic_t);
  }
  for (const auto& w : f.warnings) std::printf("  note: %s\n", w.c_str());
  const fusion::ThermalFitSettings limits;  // the fit's own checks (run_thermal_calibration uses these)
  std::printf("criteria: >= %zu rests at >= %zu temperature levels spanning >= %.0f C; residual per axis <= %.1f mg "
              "(accelerometer), <= %.3f deg/s (gyroscope); |tempco| <= %.1f mg/C and <= %.2f deg/s/C\n",
              limits.min_rests, limits.min_temperature_levels, limits.min_span_c, limits.max_acc_residual_m_s2 / kMg,
              limits.max_gyro_residual_rad_s / kDps, limits.max_acc_tempco_m_s2_per_c / kMg,
              limits.max_gyro_tempco_rad_s_per_c / kDps);
  std::printf("%s\n", f.pass ? "PASS" : "FAIL");
  for (const auto& r : f.reasons) std::printf("  %s\n", r.c_str());
  return f.pass ? 0 : 1;
}

std::function<int()> setup_thermal(CLI::App& app) {
  auto o = std::make_shared<ThermalOptions>();
  add_sim_unit_options(app, o->unit);
  app.add_option("--noise-realisation", o->noise_realisation,
                 "the chamber run's noise (default: the one turntable --profile tempsweep calibrates with)");
  return [o] { return run_thermal(*o); };
}

}  // namespace

COMPASS_EVAL_COMMAND(thermal, "the simulated unit's climate-chamber temperature calibration", setup_thermal);

}  // namespace compass::eval
