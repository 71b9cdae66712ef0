// compass-eval calibration [--seed S] [--json]
// The thesis's Table 5.1 in simulation: one simulated unit (h-device's datasheet-based error
// models, drawn with seed S) does the user's calibration (six faces, a tumble with rests); min/max
// (the thesis's method, magnetometer only) and the full procedure (six-face accelerometer matrix,
// ellipsoid fit with alignment, gyroscope bias and matrix) each calibrate it; then the heading error
// at the 12 level headings of the static12 turntable profile, before and after, with the fits'
// quality figures and how far the fitted IMU matrices are from the unit's true ones.
// --without NAME switches one of the simulator's error sources off (repeatable), to find out which
// figure dominates a result. --pipeline firmware (default) runs the real firmware core under the
// models and takes its RAW_IMU/RAW_MAG frames; models reads the models with the drivers directly.
#include <cmath>
#include <cstdio>
#include <memory>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "bridge/fusion/calibration_procedure.hpp"
#include "calibration_recording.hpp"
#include "command_registry.hpp"
#include "device_loop.hpp"
#include "sim_pipeline.hpp"

namespace compass::eval {
namespace {

// SEED_NOTES: the thesis's measured heading errors before/after min/max at 0, 30, ..., 330°.
constexpr double kThesisBefore[12] = {-4.38, -12.46, -6.76, -5.62, 4.37, 11.55, 8.67, 3.26, 7.64, 1.56, -1.08, -2.53};
constexpr double kThesisAfter[12] = {0.49, -0.62, 0.58, -0.43, 0.26, 0.33, -0.65, 0.42, -0.36, -0.57, 0.34, 0.44};
constexpr double kTargetAfterDeg = 0.2;

struct LevelPose {
  double truth_heading_mag_deg{0};
  fusion::Vec3d acc{0, 0, 0}, mag{0, 0, 0};  // raw means over the last seconds of the hold
  int n_acc{0}, n_mag{0};
};

nlohmann::json quality_json(const fusion::CalibrationReport& r) {
  const auto& q = r.mag.quality;
  nlohmann::json j{{"residual_ut", q.residual_ut},
                   {"max_residual_ut", q.max_residual_ut},
                   {"coverage", q.coverage.fraction},
                   {"gaps", q.coverage.gaps},
                   {"field_strength_ut", q.field_strength_ut},
                   {"wmm_field_ut", q.expected_field_ut},
                   {"field_error", q.field_error},
                   {"axis_ratio", q.axis_ratio},
                   {"samples", q.samples},
                   {"alignment_solved", r.alignment.solved},
                   {"alignment_deg", r.alignment.rotation_angle_deg},
                   {"alignment_dip_deg", r.alignment.dip_deg},
                   {"alignment_residual_deg", r.alignment.residual_deg},
                   {"alignment_residual_before_deg", r.alignment.residual_before_deg},
                   {"gyro_bias_rad_s", r.model.gyro_bias_rad_s},
                   {"acc_bias_m_s2", r.model.acc_bias_m_s2},
                   {"acc_scale", r.model.acc_scale},
                   {"acc_misalignment", r.model.acc_misalignment},
                   {"six_face_used", r.six_face_used},
                   {"six_face_residual_m_s2", r.acc_full.residual_m_s2},
                   {"six_face_check_residual_m_s2", r.acc_full.check_residual_m_s2},
                   {"gyro_matrix_used", r.gyro_matrix_used},
                   {"gyro_matrix", r.model.gyro_matrix},
                   {"gyro_fit_residual_deg", r.gyro_fit.residual_deg},
                   {"gyro_fit_residual_before_deg", r.gyro_fit.residual_before_deg},
                   {"gyro_fit_moves", r.gyro_fit.moves},
                   {"gyro_fit_iterations", r.gyro_fit.iterations},
                   {"heading_error_after_estimate_deg", r.heading_error_after_deg},
                   {"warnings", r.warnings}};
  return j;
}

int run_calibration_cmd(const SimUnitOptions& o) {
  const std::uint64_t seed = o.seed;
  const bool json = o.json;
  const bool firmware = o.firmware;
  const sim::ErrorSpec errors = o.errors;
  sim::EnvironmentSettings env{};
  double decl_unc = 0;
  if (!wmm_environment(env, decl_unc)) {
    std::fprintf(stderr, "compass-eval calibration: WMM2025 refused the simulated place/date\n");
    return 1;
  }

  // 1. The user's calibration: 10 s still, then the `calibration` profile (six faces, a tumble with
  // short rests).
  Recording rec;
  std::string error;
  if (!record_user_calibration(seed, errors, env, firmware, rec, error)) {
    std::fprintf(stderr, "compass-eval calibration: %s\n", error.c_str());
    return 1;
  }
  fusion::CalibrationSettings cs;
  cs.mag.expected_field_ut = env.field_ut;
  cs.rest.gravity_m_s2 = 9.80665;  // the simulator's gravity
  fusion::CalibrationSettings mm_settings = cs;
  mm_settings.method = fusion::MagMethod::kMinMax;
  mm_settings.acc_from_tumble = false;  // the thesis calibrated the magnetometer only
  mm_settings.gyro_bias = false;
  const fusion::CalibrationReport minmax = fusion::run_calibration(rec.imu, rec.mag, mm_settings);
  const fusion::CalibrationReport ellipsoid = fusion::run_calibration(rec.imu, rec.mag, cs);

  // 2. The 12 level headings (static12's first sweep), means over the last 3 s of each 5 s hold.
  SimRunSettings turn;
  turn.profile = sim::ProfileId::kStatic12;
  turn.seed = seed;
  turn.duration_s = 12 * 8.0;
  turn.errors = errors;
  turn.environment = env;
  LevelPose poses[12];
  auto in_window = [](const SimTruth& t) {
    if (!t.holding || t.position_index >= 12) return false;
    const double into = t.t_s - 8.0 * t.position_index;
    return into >= 2.0 && into < 4.9;
  };
  auto on_imu = [&](const SimImu& s) {
    if (!in_window(s.truth)) return;
    LevelPose& p = poses[s.truth.position_index];
    for (int i = 0; i < 3; ++i) p.acc[i] += s.acc_m_s2[i];
    ++p.n_acc;
    const Hpr h = hpr_deg(s.truth.q_body_to_enu);
    p.truth_heading_mag_deg = h.heading_deg - env.declination_deg;
  };
  auto on_mag = [&](const SimMag& s) {
    if (!in_window(s.truth)) return;
    LevelPose& p = poses[s.truth.position_index];
    for (int i = 0; i < 3; ++i) p.mag[i] += s.mag_ut[i];
    ++p.n_mag;
  };
  if (!(firmware ? run_device_simulation(turn, std::nullopt, on_imu, on_mag, nullptr, nullptr, error)
                 : run_simulation(turn, on_imu, on_mag, nullptr, error))) {
    std::fprintf(stderr, "compass-eval calibration: %s\n", error.c_str());
    return 1;
  }

  struct Row {
    double before, after_minmax, after_ellipsoid;
  };
  Row rows[12];
  double worst_mm = 0, worst_el = 0, worst_before = 0;
  const fusion::CalibrationModel identity{};
  fusion::CalibrationModel mm_model = minmax.model;  // min/max: magnetometer only, raw accelerometer
  for (int k = 0; k < 12; ++k) {
    LevelPose& p = poses[k];
    if (p.n_acc == 0 || p.n_mag == 0) {
      std::fprintf(stderr, "compass-eval calibration: no samples at heading %d\n", 30 * k);
      return 1;
    }
    for (int i = 0; i < 3; ++i) {
      p.acc[i] /= p.n_acc;
      p.mag[i] /= p.n_mag;
    }
    auto err = [&](const fusion::CalibrationModel& m) {
      const double h = fusion::tilt_compensated_heading_deg(fusion::apply_acc(m, p.acc), fusion::apply_mag(m, p.mag));
      return std::remainder(h - p.truth_heading_mag_deg, 360.0);
    };
    rows[k] = {err(identity), err(mm_model), err(ellipsoid.model)};
    worst_before = std::fmax(worst_before, std::fabs(rows[k].before));
    worst_mm = std::fmax(worst_mm, std::fabs(rows[k].after_minmax));
    worst_el = std::fmax(worst_el, std::fabs(rows[k].after_ellipsoid));
  }

  std::vector<std::string> reasons;
  if (!ellipsoid.pass) {
    for (const auto& r : ellipsoid.reasons) reasons.push_back("ellipsoid fit: " + r);
  }
  if (worst_el > kTargetAfterDeg) {
    char b[160];
    std::snprintf(b, sizeof b, "ellipsoid: largest heading error after calibration %.3f deg > %.2f deg", worst_el,
                  kTargetAfterDeg);
    reasons.emplace_back(b);
  }
  const bool pass = reasons.empty();

  if (json) {
    for (int k = 0; k < 12; ++k) {
      std::printf("%s\n", nlohmann::json{{"method", "minmax"}, {"heading_deg", 30 * k}, {"error_before_deg", rows[k].before},
                                         {"error_after_deg", rows[k].after_minmax}}.dump().c_str());
    }
    for (int k = 0; k < 12; ++k) {
      std::printf("%s\n", nlohmann::json{{"method", "ellipsoid"}, {"heading_deg", 30 * k}, {"error_before_deg", rows[k].before},
                                         {"error_after_deg", rows[k].after_ellipsoid}}.dump().c_str());
    }
    nlohmann::json summary{{"summary", true},
                           {"seed", seed},
                           {"pass", pass},
                           {"reasons", reasons},
                           {"max_abs_error_before_deg", worst_before},
                           {"max_abs_error_after_minmax_deg", worst_mm},
                           {"max_abs_error_after_ellipsoid_deg", worst_el},
                           {"target_after_deg", kTargetAfterDeg},
                           {"ellipsoid", quality_json(ellipsoid)},
                           {"minmax", quality_json(minmax)},
                           {"minmax_fit_pass", minmax.pass},
                           {"minmax_reasons", minmax.reasons}};
    std::printf("%s\n", summary.dump().c_str());
    std::fflush(stdout);
    return pass ? 0 : 1;
  }

  std::printf("Heading error at 12 level headings, seed %llu, pipeline %s (Table 5.1; degrees, estimate - truth)\n",
              static_cast<unsigned long long>(seed), firmware ? "firmware" : "models");
  std::printf("paper = the thesis's published Table 5.1 (its real unit, min/max calibration); simulated = this\n"
              "run: the uncalibrated unit, the thesis's min/max method, and the full ellipsoid procedure\n");
  std::printf("%8s | %8s %8s | %8s %10s %10s\n", "heading", "paper", "paper", "sim.", "sim. thesis", "sim.");
  std::printf("%8s | %8s %8s | %8s %10s %10s\n", "", "before", "after", "before", "min/max", "ellipsoid");
  for (int k = 0; k < 12; ++k) {
    std::printf("%8d | %8.2f %8.2f | %8.2f %10.3f %10.3f\n", 30 * k, kThesisBefore[k], kThesisAfter[k], rows[k].before,
                rows[k].after_minmax, rows[k].after_ellipsoid);
  }
  std::printf("%8s | %8.2f %8.2f | %8.2f %10.3f %10.3f\n", "max|e|", 12.46, 0.65, worst_before, worst_mm, worst_el);
  const auto& q = ellipsoid.mag.quality;
  std::printf("\nEllipsoid fit: residual %.3f uT (max %.3f), coverage %.0f %%, field %.2f uT vs WMM %.2f uT (%+.1f %%),"
              " axis ratio %.3f\n",
              q.residual_ut, q.max_residual_ut, 100 * q.coverage.fraction, q.field_strength_ut, q.expected_field_ut,
              100 * q.field_error, q.axis_ratio);
  std::printf("Alignment: %s, %.2f deg correction, dip %.2f deg, dip misfit %.3f deg (before %.3f deg)\n",
              ellipsoid.alignment.solved ? "fitted" : "not fitted", ellipsoid.alignment.rotation_angle_deg,
              ellipsoid.alignment.dip_deg, ellipsoid.alignment.residual_deg, ellipsoid.alignment.residual_before_deg);
  std::printf("Gyro bias %.4f %.4f %.4f rad/s; acc bias %.3f %.3f %.3f m/s^2, scale %.4f %.4f %.4f\n",
              ellipsoid.model.gyro_bias_rad_s[0], ellipsoid.model.gyro_bias_rad_s[1], ellipsoid.model.gyro_bias_rad_s[2],
              ellipsoid.model.acc_bias_m_s2[0], ellipsoid.model.acc_bias_m_s2[1], ellipsoid.model.acc_bias_m_s2[2],
              ellipsoid.model.acc_scale[0], ellipsoid.model.acc_scale[1], ellipsoid.model.acc_scale[2]);
  const UnitImuTruth truth = unit_imu_truth(seed, errors, env);
  fusion::Mat3d acc_correction{};  // misalignment * diag(scale)
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) acc_correction[i][j] = ellipsoid.model.acc_misalignment[i][j] * ellipsoid.model.acc_scale[j];
  std::printf("Accelerometer: %s; six-face residual %.4f m/s^2, check on %zu other rests %.4f m/s^2;"
              " max|A*C_true - I| %.2e (identity %.2e)\n",
              ellipsoid.six_face_used ? "six-face full matrix" : "tumble ellipsoid (bias, scale)",
              ellipsoid.acc_full.residual_m_s2, ellipsoid.acc_full.check_rests, ellipsoid.acc_full.check_residual_m_s2,
              correction_error(acc_correction, truth.acc_matrix), correction_error(fusion::kIdentity3, truth.acc_matrix));
  std::printf("Gyroscope matrix: %s; %zu moves (%zu skipped), residual %.3f deg RMS (max %.3f, %.3f with identity);"
              " max|G*G_true - I| %.2e (identity %.2e)\n",
              ellipsoid.gyro_matrix_used ? "fitted" : "not fitted", ellipsoid.gyro_fit.moves,
              ellipsoid.gyro_fit.moves_skipped, ellipsoid.gyro_fit.residual_deg, ellipsoid.gyro_fit.max_residual_deg,
              ellipsoid.gyro_fit.residual_before_deg, correction_error(ellipsoid.model.gyro_matrix, truth.gyro_matrix),
              correction_error(fusion::kIdentity3, truth.gyro_matrix));
  std::printf("Min/max fit: residual %.3f uT (the baseline's sphere is not round: no cross-axis terms)\n",
              minmax.mag.quality.residual_ut);
  for (const auto& w : ellipsoid.warnings) std::printf("warning: %s\n", w.c_str());
  std::printf("\ncriteria: the ellipsoid fit passes its quality checks; |heading error| after the ellipsoid "
              "calibration <= %.2f deg at all 12 headings\n",
              kTargetAfterDeg);
  std::printf("%s\n", pass ? "PASS" : "FAIL");
  for (const auto& r : reasons) std::printf("  %s\n", r.c_str());
  return pass ? 0 : 1;
}

std::function<int()> setup_calibration(CLI::App& app) {
  auto o = std::make_shared<SimUnitOptions>();
  add_sim_unit_options(app, *o);
  return [o] { return run_calibration_cmd(*o); };
}

}  // namespace

COMPASS_EVAL_COMMAND(calibration, "the user's calibration of the simulated unit and heading errors at 12 headings (thesis Table 5.1)",
                     setup_calibration);

}  // namespace compass::eval
