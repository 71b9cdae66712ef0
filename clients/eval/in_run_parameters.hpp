// compass-eval's --in-run NAME=VALUE: one in-run calibration parameter of the host fusion set for a
// study (leave-one-out, a sweep on the scenarios); without it the frozen defaults run.
#pragma once

#include <string>

#include "bridge/fusion/in_run_calibration_settings.hpp"

namespace compass::eval {

inline constexpr const char* kInRunParameterHelp =
    "set an in-run calibration parameter, NAME=VALUE (spread_threshold, change_time_s, max_hold_s, "
    "converged_sigma, residual_limit_ut, residual_limit_calibrated_ut, update_threshold, "
    "update_threshold_calibrated, sample_spacing_deg, history_s, prior_sigma_calibrated, improvement_ratio, "
    "history_samples, history_samples_calibrated, min_samples, min_samples_change); for studies, the defaults are "
    "the frozen ones";

// NAME=VALUE into `settings`; false with *why set when the name or the value is not one.
bool set_in_run_parameter(const std::string& text, fusion::InRunCalibrationSettings& settings, std::string* why);

}  // namespace compass::eval
