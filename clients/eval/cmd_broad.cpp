// compass-eval broad FILE.csv[.gz]... [--estimator host|device|thesis|thesis_static] [--in-run NAME=VALUE]...
//                    [--accuracy NAME=VALUE]... [--trace-dir DIR] [--add-hard-iron=X,Y,Z [--hard-iron-window=T0,T1]]
// Runs an estimator over BROAD trials (declination 0, identity calibration: BROAD's field is
// calibrated and its y axis points to magnetic north) and prints one JSON line per trial, then
// the mean. host = the host fusion as compassd runs it (the AHRS in double, in-run calibration,
// heading accuracy; input declared calibrated), device = the AHRS in float (as on the MCU).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "accuracy_parameters.hpp"
#include "broad_trial.hpp"
#include "in_run_parameters.hpp"
#include "command_registry.hpp"
#include "core/ahrs/ahrs.hpp"
#include "core/thesis/thesis_estimator.hpp"

namespace compass::eval {
namespace {

TrialScore score_with(std::string_view estimator, const BroadTrial& trial, const fusion::InRunCalibrationSettings& in_run,
                      const fusion::HeadingAccuracySettings& accuracy, const std::string& trace_path,
                      std::string& trace_error) {
  using namespace compass::core;
  if (estimator == "host") return run_host_trial(trial, in_run, accuracy, trace_path, &trace_error);
  if (estimator == "device") {
    ahrs::Ahrs<float> e(broad_ahrs_settings());
    return run_trial(e, trial);
  }
  thesis::ThesisSettings<double> settings;
  settings.mode = estimator == "thesis" ? thesis::ThesisMode::kGyroIntegration : thesis::ThesisMode::kStatic;
  thesis::ThesisEstimator<double> e(settings);
  return run_trial(e, trial);
}

nlohmann::json to_json(const std::string& trial, std::string_view estimator, const TrialScore& s) {
  nlohmann::json j{{"trial", trial},
                        {"estimator", estimator},
                        {"samples", s.samples},
                        {"total_rmse_deg", s.total_rmse_deg},
                        {"heading_rmse_deg", s.heading_rmse_deg},
                        {"inclination_rmse_deg", s.inclination_rmse_deg},
                        {"heading_within_1sigma", s.heading_within_1sigma},
                        {"ns_per_sample", s.ns_per_sample}};
  // The in-run calibration's consistency statistic (host only; not in the mean row).
  if (std::isfinite(s.spread_p50)) {
    j["spread_p50"] = s.spread_p50;
    j["spread_p99"] = s.spread_p99;
    j["in_run_generation"] = s.in_run_generation;
    j["in_run_hard_iron_ut"] = {s.in_run_hard_iron_ut[0], s.in_run_hard_iron_ut[1], s.in_run_hard_iron_ut[2]};
  }
  return j;
}

struct BroadOptions {
  std::string estimator{"host"};
  std::vector<std::string> files;
  std::vector<std::string> in_run;  // NAME=VALUE
  std::vector<std::string> accuracy;  // NAME=VALUE
  std::string trace_dir;
  // µT, sensor frame, added to every magnetometer sample: the trial as it would read with a magnet
  // attached to the sensor (a body-fixed offset the stored calibration does not know).
  std::vector<double> add_hard_iron_ut;
  std::vector<double> hard_iron_window_s;  // T0, T1: the magnet is on for T0 <= t < T1 only
};

void add_hard_iron(BroadTrial& trial, const std::vector<double>& offset_ut, const std::vector<double>& window_s) {
  for (auto& s : trial.samples) {
    if (!window_s.empty() && (s.t_s < window_s[0] || s.t_s >= window_s[1])) continue;
    for (int i = 0; i < 3; ++i) s.mag_ut[i] += offset_ut[i];
  }
}

int run_broad(const BroadOptions& o) {
  const std::string& estimator = o.estimator;
  const std::vector<std::string>& files = o.files;
  if (estimator != "host" && estimator != "device" && estimator != "thesis" && estimator != "thesis_static") {
    std::fprintf(stderr, "compass-eval broad: unknown estimator '%s' (host|device|thesis|thesis_static)\n",
                 estimator.c_str());
    return 2;
  }
  if (!o.trace_dir.empty() && estimator != "host") {
    std::fprintf(stderr, "compass-eval broad: --trace-dir needs --estimator host\n");
    return 2;
  }
  fusion::InRunCalibrationSettings in_run;
  fusion::HeadingAccuracySettings accuracy;
  std::string why;
  if (!set_in_run_parameters(o.in_run, in_run, &why) || !set_accuracy_parameters(o.accuracy, accuracy, &why)) {
    std::fprintf(stderr, "compass-eval broad: %s\n", why.c_str());
    return 2;
  }
  if (files.empty()) {
    std::fprintf(stderr, "compass-eval broad: no trial files given\n");
    return 2;
  }
  TrialScore sum;
  std::size_t trials = 0;
  int status = 0;
  for (const auto& path : files) {
    BroadTrial trial;
    std::string error;
    if (!load_broad_trial(path, trial, error)) {
      std::fprintf(stderr, "compass-eval broad: %s\n", error.c_str());
      status = 1;
      continue;
    }
    if (!o.add_hard_iron_ut.empty()) add_hard_iron(trial, o.add_hard_iron_ut, o.hard_iron_window_s);
    const std::string trace = o.trace_dir.empty() ? std::string() : o.trace_dir + "/" + trial.name + "_host.csv";
    std::string trace_error;
    const TrialScore s = score_with(estimator, trial, in_run, accuracy, trace, trace_error);
    if (!trace_error.empty()) {
      std::fprintf(stderr, "compass-eval broad: %s\n", trace_error.c_str());
      status = 1;
    }
    std::printf("%s\n", to_json(trial.name, estimator, s).dump().c_str());
    std::fflush(stdout);
    sum.samples += s.samples;
    sum.total_rmse_deg += s.total_rmse_deg;
    sum.heading_rmse_deg += s.heading_rmse_deg;
    sum.inclination_rmse_deg += s.inclination_rmse_deg;
    sum.heading_within_1sigma += s.heading_within_1sigma;
    sum.ns_per_sample += s.ns_per_sample;
    ++trials;
  }
  if (trials > 0) {
    const double n = double(trials);
    TrialScore mean = sum;
    mean.total_rmse_deg /= n;
    mean.heading_rmse_deg /= n;
    mean.inclination_rmse_deg /= n;
    mean.heading_within_1sigma /= n;
    mean.ns_per_sample /= n;
    nlohmann::json j = to_json("mean", estimator, mean);
    j["trials"] = trials;
    std::printf("%s\n", j.dump().c_str());
  }
  return status;
}

std::function<int()> setup_broad(CLI::App& app) {
  auto o = std::make_shared<BroadOptions>();
  app.add_option("FILE", o->files, "BROAD trials, .csv or .csv.gz (one JSON line each, then the mean)")->required();
  app.add_option("--estimator", o->estimator,
                 "host: the host fusion as compassd runs it (AHRS in double, in-run calibration); device: the same in float (as on the MCU); thesis: the thesis's gyro "
                 "integration from its static solution; thesis_static: its rotation-matrix solution alone")
      ->capture_default_str();
  app.add_option("--in-run", o->in_run, "host: " + in_run_parameter_help());
  app.add_option("--accuracy", o->accuracy, "host: " + accuracy_parameter_help());
  app.add_option("--trace-dir", o->trace_dir,
                 "host: also write DIR/<trial>_host.csv: per scored sample t_s, total_deg, heading_deg, "
                 "inclination_deg, heading_sigma_deg");
  app.add_option("--add-hard-iron", o->add_hard_iron_ut,
                 "X,Y,Z µT (sensor frame; negative values as --add-hard-iron=-1,0,0) added to every magnetometer sample: the trial as it would read with "
                 "a magnet attached to the sensor, unknown to the stored calibration")
      ->expected(3)
      ->delimiter(',');
  app.add_option("--hard-iron-window", o->hard_iron_window_s,
                 "T0,T1 s: --add-hard-iron applies only for T0 <= t < T1 (the magnet attached, then taken off)")
      ->expected(2)
      ->delimiter(',')
      ->needs("--add-hard-iron");
  return [o] { return run_broad(*o); };
}

}  // namespace

COMPASS_EVAL_COMMAND(broad, "score an estimator on BROAD trials, one JSON line per trial", setup_broad);

}  // namespace compass::eval
