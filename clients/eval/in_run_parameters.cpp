#include "in_run_parameters.hpp"

#include "study_parameter.hpp"

namespace compass::eval {
namespace {

// The in-run calibration's parameters --in-run may set, for studies such as leave-one-out (the
// defaults are the frozen ones).
using InRunParameter = StudyParameter<fusion::InRunCalibrationSettings>;
constexpr InRunParameter kInRunParameters[] = {
    {"spread_threshold", &fusion::InRunCalibrationSettings::spread_threshold, nullptr},
    {"still_rate_deg_s", &fusion::InRunCalibrationSettings::still_rate_deg_s, nullptr},
    {"still_settle_s", &fusion::InRunCalibrationSettings::still_settle_s, nullptr},
    {"step_threshold", &fusion::InRunCalibrationSettings::step_threshold, nullptr},
    {"step_time_s", &fusion::InRunCalibrationSettings::step_time_s, nullptr},
    {"step_misfit_ratio", &fusion::InRunCalibrationSettings::step_misfit_ratio, nullptr},
    {"change_time_s", &fusion::InRunCalibrationSettings::change_time_s, nullptr},
    {"max_hold_s", &fusion::InRunCalibrationSettings::max_hold_s, nullptr},
    {"converged_sigma", &fusion::InRunCalibrationSettings::converged_sigma, nullptr},
    {"residual_limit_ut", &fusion::InRunCalibrationSettings::residual_limit_ut, nullptr},
    {"residual_limit_calibrated_ut", &fusion::InRunCalibrationSettings::residual_limit_calibrated_ut, nullptr},
    {"update_threshold", &fusion::InRunCalibrationSettings::update_threshold, nullptr},
    {"update_threshold_calibrated", &fusion::InRunCalibrationSettings::update_threshold_calibrated, nullptr},
    {"sample_spacing_deg", &fusion::InRunCalibrationSettings::sample_spacing_deg, nullptr},
    {"history_s", &fusion::InRunCalibrationSettings::history_s, nullptr},
    {"prior_sigma_calibrated", &fusion::InRunCalibrationSettings::prior_sigma_calibrated, nullptr},
    {"improvement_ratio", &fusion::InRunCalibrationSettings::improvement_ratio, nullptr},
    {"history_samples", nullptr, &fusion::InRunCalibrationSettings::history_samples},
    {"history_samples_calibrated", nullptr, &fusion::InRunCalibrationSettings::history_samples_calibrated},
    {"min_samples", nullptr, &fusion::InRunCalibrationSettings::min_samples},
    {"min_samples_change", nullptr, &fusion::InRunCalibrationSettings::min_samples_change},
};

}  // namespace

std::string in_run_parameter_help() {
  return "set an in-run calibration parameter, NAME=VALUE (" + study_parameter_names(kInRunParameters) +
         "); for studies, the defaults are the frozen ones";
}

bool set_in_run_parameters(const std::vector<std::string>& texts, fusion::InRunCalibrationSettings& settings, std::string* why) {
  return set_study_parameters("--in-run", texts, kInRunParameters, settings, why);
}

}  // namespace compass::eval
