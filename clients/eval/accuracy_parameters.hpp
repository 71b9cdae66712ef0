// compass-eval's --accuracy NAME=VALUE: one parameter of the host fusion's stated heading accuracy
// set for a study (leave-one-out, a sweep on the scenarios); without it the frozen defaults run.
#pragma once

#include <string>

#include "bridge/fusion/heading_accuracy.hpp"

namespace compass::eval {

inline constexpr const char* kAccuracyParameterHelp =
    "set a stated-heading-accuracy parameter, NAME=VALUE (residual_to_heading, in_run_alone_factor, "
    "estimator_weight, innovation_tau_s, innovation_weight, rate_tau_s, rate_weight_s, field_tau_s, field_weight); "
    "for studies, the defaults are the frozen ones";

// NAME=VALUE into `settings`; false with *why set when the name or the value is not one.
bool set_accuracy_parameter(const std::string& text, fusion::HeadingAccuracySettings& settings, std::string* why);

}  // namespace compass::eval
