#include "bridge/ros2_diagnostics.hpp"

#include "bridge/enum_names.hpp"
#include "bridge/ros2_twins.hpp"
#include "bridge/sample_fields.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <type_traits>

namespace compass::bridge::ros2 {

namespace {

template <class T>
std::string text(const T& v) {
  if constexpr (std::is_enum_v<T>) {
    return enum_name(v);
  } else if constexpr (std::is_same_v<T, bool>) {
    return v ? "true" : "false";
  } else if constexpr (std::is_floating_point_v<T>) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
  } else {
    return std::to_string(v);
  }
}

template <size_t N>
std::string text(const char (&v)[N]) {
  return std::string(v, strnlen(v, N));
}

char* c_str(const std::string& s) { return const_cast<char*>(s.c_str()); }

}  // namespace

Diagnosis diagnose(const compass_msg_DeviceStatus& s, const std::string& ns) {
  Diagnosis d;
  d.name = "compassd: " + ns;
  d.hardware_id = text(s.device_id);
  std::vector<std::string> reasons;
  auto raise = [&](uint8_t level, std::string why) {
    d.level = std::max(d.level, level);
    reasons.push_back(std::move(why));
  };
  const std::string last_error = text(s.last_error);
  switch (s.link_state) {
    case compass_msg_STREAMING: break;
    case compass_msg_OPENING: raise(kDiagnosticWarn, "opening the link"); break;
    case compass_msg_HANDSHAKE: raise(kDiagnosticWarn, "waiting for the device's handshake"); break;
    case compass_msg_STALE: raise(kDiagnosticStale, "no data from the device"); break;
    case compass_msg_DISCONNECTED:
      raise(kDiagnosticError, last_error.empty() ? "disconnected" : "disconnected: " + last_error);
      break;
    case compass_msg_INCOMPATIBLE:
      raise(kDiagnosticError, last_error.empty() ? "incompatible device" : "incompatible device: " + last_error);
      break;
  }
  if (s.duplicate_device_id) raise(kDiagnosticError, "another daemon publishes this device id");
  if (s.divergence_warning) raise(kDiagnosticWarn, "host and device attitude differ by " + text(s.divergence_deg) + " deg");
  if (s.calibration_state == compass_msg_NONE) raise(kDiagnosticWarn, "not calibrated");
  if (s.calibration_state == compass_msg_FAILED) raise(kDiagnosticWarn, "calibration failed");
  if (s.in_run_calibration == compass_msg_IN_RUN_REJECTED) raise(kDiagnosticWarn, "in-run calibration rejected");
  if (s.foreign_writers > 0) raise(kDiagnosticWarn, text(s.foreign_writers) + " foreign writer(s) on this device");
  if (reasons.empty()) reasons.emplace_back("streaming");
  for (const auto& r : reasons) d.message += (d.message.empty() ? "" : "; ") + r;

  fields::for_each_field(s, [&](const char* key, const auto& value) {
    if (std::strcmp(key, "device_id") != 0) d.values.emplace_back(key, text(value));
  });
  return d;
}

DiagnosticArrayMessage::DiagnosticArrayMessage(const Diagnosis& d, int64_t stamp_ns) {
  values_.reserve(d.values.size());
  for (const auto& [key, value] : d.values) values_.push_back({c_str(key), c_str(value)});
  status_.level_ = d.level;
  status_.name_ = c_str(d.name);
  status_.message_ = c_str(d.message);
  status_.hardware_id_ = c_str(d.hardware_id);
  status_.values_._length = status_.values_._maximum = static_cast<uint32_t>(values_.size());
  status_.values_._buffer = values_.data();
  status_.values_._release = false;
  msg_.header_.stamp_ = ros_time(stamp_ns);
  static char empty[] = "";
  msg_.header_.frame_id_ = empty;
  msg_.status_._length = msg_.status_._maximum = 1;
  msg_.status_._buffer = &status_;
  msg_.status_._release = false;
}

}  // namespace compass::bridge::ros2
