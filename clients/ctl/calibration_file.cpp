#include "calibration_file.hpp"

#include <cmath>
#include <limits>

namespace compass::ctl {

namespace {
// Every model member under its IDL name; compass_msg_Calibration and compass_msg_CommandRequest
// spell them the same.
template <class Sample, class F>
void for_each_model_member(Sample& s, F&& f) {
  f("hard_iron_ut", s.hard_iron_ut);
  f("soft_iron", s.soft_iron);
  f("mag_to_imu_wxyz", s.mag_to_imu_wxyz);
  f("gyro_bias_rad_s", s.gyro_bias_rad_s);
  f("accel_bias_m_s2", s.accel_bias_m_s2);
  f("accel_scale", s.accel_scale);
  f("fit_residual_ut", s.fit_residual_ut);
  f("coverage", s.coverage);
  f("accel_misalignment", s.accel_misalignment);
  f("gyro_matrix", s.gyro_matrix);
  f("accel_bias_tempco_m_s2_per_c", s.accel_bias_tempco_m_s2_per_c);
  f("gyro_bias_tempco_rad_s_per_c", s.gyro_bias_tempco_rad_s_per_c);
  f("reference_temperature_c", s.reference_temperature_c);
}

// JSON has no NaN: a model that was never fitted (fit_residual_ut NaN) stores null.
nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

bool read_number(const nlohmann::json& j, const std::string& name, double& out, std::string& error) {
  if (j.is_null()) {
    out = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  if (!j.is_number()) {
    error = name + ": expected a number";
    return false;
  }
  out = j.get<double>();
  return true;
}
}  // namespace

nlohmann::json calibration_to_json(const compass_msg_Calibration& c) {
  nlohmann::json model;
  for_each_model_member(c, [&](const char* name, const auto& v) {
    if constexpr (std::is_array_v<std::remove_reference_t<decltype(v)>>) {
      nlohmann::json a = nlohmann::json::array();
      for (double x : v) a.push_back(number(x));
      model[name] = a;
    } else {
      model[name] = number(v);
    }
  });
  char id[16];
  std::snprintf(id, sizeof id, "%08x", c.calibration_id);
  return {{"format", kCalibrationFileFormat}, {"device_id", c.device_id}, {"calibration_id", id}, {"model", model}};
}

bool calibration_from_json(const nlohmann::json& j, compass_msg_CommandRequest& request, std::string& error) {
  if (!j.is_object() || j.value("format", "") != kCalibrationFileFormat) {
    error = std::string("not a calibration file (no \"format\": \"") + kCalibrationFileFormat + "\")";
    return false;
  }
  const auto id_it = j.find("calibration_id");
  if (id_it == j.end() || !id_it->is_string() || id_it->get<std::string>().empty() || id_it->get<std::string>().size() > 8 ||
      id_it->get<std::string>().find_first_not_of("0123456789abcdefABCDEF") != std::string::npos) {
    error = "calibration_id: expected up to 8 hex digits as a string";
    return false;
  }
  request.calibration_id = static_cast<std::uint32_t>(std::stoul(id_it->get<std::string>(), nullptr, 16));
  const auto model_it = j.find("model");
  if (model_it == j.end() || !model_it->is_object()) {
    error = "model: missing or not an object";
    return false;
  }
  const nlohmann::json& model = *model_it;
  bool ok = true;
  for_each_model_member(request, [&](const char* name, auto& v) {
    if (!ok) return;
    const auto it = model.find(name);
    if (it == model.end()) {
      error = std::string("model.") + name + ": missing";
      ok = false;
      return;
    }
    if constexpr (std::is_array_v<std::remove_reference_t<decltype(v)>>) {
      constexpr std::size_t n = std::extent_v<std::remove_reference_t<decltype(v)>>;
      if (!it->is_array() || it->size() != n) {
        error = std::string("model.") + name + ": expected " + std::to_string(n) + " numbers";
        ok = false;
        return;
      }
      for (std::size_t i = 0; i < n && ok; ++i) ok = read_number((*it)[i], std::string("model.") + name, v[i], error);
    } else {
      ok = read_number(*it, std::string("model.") + name, v, error);
    }
  });
  if (ok) request.kind = compass_msg_SET_CALIBRATION;
  return ok;
}

}  // namespace compass::ctl
