// compass-eval broad FILE.csv[.gz]... [--estimator host|device|thesis|thesis_static]
// Runs an estimator over BROAD trials (declination 0, identity calibration: BROAD's field is
// calibrated and its y axis points to magnetic north) and prints one JSON line per trial, then
// the mean. host = the AHRS in double, device = the AHRS in float (as on the MCU).
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "broad_trial.hpp"
#include "command_registry.hpp"
#include "core/ahrs/ahrs.hpp"
#include "core/thesis/thesis_estimator.hpp"

namespace compass::eval {
namespace {

TrialScore score_with(std::string_view estimator, const BroadTrial& trial) {
  using namespace compass::core;
  if (estimator == "host") {
    ahrs::Ahrs<double> e(broad_ahrs_settings());
    return run_trial(e, trial);
  }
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
  return nlohmann::json{{"trial", trial},
                        {"estimator", estimator},
                        {"samples", s.samples},
                        {"total_rmse_deg", s.total_rmse_deg},
                        {"heading_rmse_deg", s.heading_rmse_deg},
                        {"inclination_rmse_deg", s.inclination_rmse_deg},
                        {"ns_per_sample", s.ns_per_sample}};
}

int run_broad(std::span<char* const> args) {
  std::string estimator = "host";
  std::vector<std::string> files;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string_view a = args[i];
    if (a == "--estimator") {
      if (i + 1 >= args.size()) {
        std::fprintf(stderr, "compass-eval broad: --estimator needs a value\n");
        return 2;
      }
      estimator = args[++i];
    } else if (a.starts_with("--estimator=")) {
      estimator = std::string(a.substr(12));
    } else if (a.starts_with("--")) {
      std::fprintf(stderr, "compass-eval broad: unknown option '%s'\n", args[i]);
      return 2;
    } else {
      files.emplace_back(a);
    }
  }
  if (estimator != "host" && estimator != "device" && estimator != "thesis" && estimator != "thesis_static") {
    std::fprintf(stderr, "compass-eval broad: unknown estimator '%s' (host|device|thesis|thesis_static)\n",
                 estimator.c_str());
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
    const TrialScore s = score_with(estimator, trial);
    std::printf("%s\n", to_json(trial.name, estimator, s).dump().c_str());
    std::fflush(stdout);
    sum.samples += s.samples;
    sum.total_rmse_deg += s.total_rmse_deg;
    sum.heading_rmse_deg += s.heading_rmse_deg;
    sum.inclination_rmse_deg += s.inclination_rmse_deg;
    sum.ns_per_sample += s.ns_per_sample;
    ++trials;
  }
  if (trials > 0) {
    const double n = double(trials);
    TrialScore mean = sum;
    mean.total_rmse_deg /= n;
    mean.heading_rmse_deg /= n;
    mean.inclination_rmse_deg /= n;
    mean.ns_per_sample /= n;
    nlohmann::json j = to_json("mean", estimator, mean);
    j["trials"] = trials;
    std::printf("%s\n", j.dump().c_str());
  }
  return status;
}

}  // namespace

COMPASS_EVAL_COMMAND(broad, "FILE.csv[.gz]... [--estimator host|device|thesis|thesis_static]", run_broad);

}  // namespace compass::eval
