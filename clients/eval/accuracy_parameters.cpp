#include "accuracy_parameters.hpp"

#include <cmath>
#include <cstdlib>
#include <iterator>

namespace compass::eval {
namespace {

struct AccuracyParameter {
  const char* name;
  double fusion::HeadingAccuracySettings::*value;
};
constexpr AccuracyParameter kAccuracyParameters[] = {
    {"residual_to_heading", &fusion::HeadingAccuracySettings::residual_to_heading},
    {"in_run_alone_factor", &fusion::HeadingAccuracySettings::in_run_alone_factor},
    {"estimator_weight", &fusion::HeadingAccuracySettings::estimator_weight},
    {"innovation_tau_s", &fusion::HeadingAccuracySettings::innovation_tau_s},
    {"innovation_weight", &fusion::HeadingAccuracySettings::innovation_weight},
    {"rate_tau_s", &fusion::HeadingAccuracySettings::rate_tau_s},
    {"rate_weight_s", &fusion::HeadingAccuracySettings::rate_weight_s},
    {"field_tau_s", &fusion::HeadingAccuracySettings::field_tau_s},
    {"field_weight", &fusion::HeadingAccuracySettings::field_weight},
};

}  // namespace

bool set_accuracy_parameter(const std::string& text, fusion::HeadingAccuracySettings& settings, std::string* why) {
  const auto eq = text.find('=');
  const std::string name = text.substr(0, eq);
  for (const AccuracyParameter& p : kAccuracyParameters) {
    if (name != p.name) continue;
    char* end = nullptr;
    const std::string value = eq == std::string::npos ? "" : text.substr(eq + 1);
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0' || !std::isfinite(v) || v < 0) {
      *why = "--accuracy " + text + ": the value must be a number >= 0";
      return false;
    }
    settings.*p.value = v;
    return true;
  }
  *why = "--accuracy " + text + ": unknown parameter '" + name + "' (";
  for (const AccuracyParameter& p : kAccuracyParameters)
    *why += std::string(p.name) + (&p == std::end(kAccuracyParameters) - 1 ? ")" : ", ");
  return false;
}

}  // namespace compass::eval
