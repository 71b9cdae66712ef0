#include "clients/web/metrics.hpp"

#include "bridge/enum_names.hpp"
#include "clients/web/wire.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <functional>
#include <limits>
#include <optional>

namespace compass::web {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The attitude a reader means by "the device's attitude": the host's estimate when there is one.
const compass_msg_Attitude* best_attitude(const DeviceView& v) {
  if (v.host) return &*v.host;
  if (v.device) return &*v.device;
  return nullptr;
}

double heading_accuracy(const DeviceView& v) {
  const auto* a = best_attitude(v);
  return a ? a->heading_accuracy_deg : kNaN;
}

double sample_age_s(const DeviceView& v, SteadyTime now) {
  return v.has_sample ? std::chrono::duration<double>(now - v.last_sample).count() : kNaN;
}

struct Family {
  const char* name;
  const char* type;
  const char* help;
  std::function<std::optional<double>(const DeviceView&)> value;  // nullopt: no sample for this device
};

template <class F>
std::function<std::optional<double>(const DeviceView&)> from_status(F f) {
  return [f](const DeviceView& v) -> std::optional<double> {
    if (!v.status) return std::nullopt;
    return static_cast<double>(f(*v.status));
  };
}

void append_value(std::string& out, double v) {
  if (std::isnan(v)) out += "NaN";
  else if (std::isinf(v)) out += v > 0 ? "+Inf" : "-Inf";
  else append_number(out, v, 17);
}

}  // namespace

std::string escape_label_value(const std::string& v) {
  std::string out;
  out.reserve(v.size());
  for (char c : v) {
    if (c == '\\') out += "\\\\";
    else if (c == '"') out += "\\\"";
    else if (c == '\n') out += "\\n";
    else out += c;
  }
  return out;
}

std::string prometheus_text(const Fleet& fleet, SteadyTime now) {
  using S = compass_msg_DeviceStatus;
  const Family families[] = {
      {"compass_frames_ok_total", "counter", "Frames received with a good CRC since the daemon started.",
       from_status([](const S& s) { return s.frames_ok; })},
      {"compass_crc_errors_total", "counter", "Frames discarded for a CRC mismatch.",
       from_status([](const S& s) { return s.crc_errors; })},
      {"compass_frames_lost_total", "counter", "Frames missing from the sequence numbers.",
       from_status([](const S& s) { return s.frames_lost; })},
      {"compass_sequence_gaps_total", "counter", "Breaks in the frame sequence numbers.",
       from_status([](const S& s) { return s.sequence_gaps; })},
      {"compass_reconnects_total", "counter", "Times the daemon reopened the serial link.",
       from_status([](const S& s) { return s.reconnects; })},
      {"compass_link_load_ratio", "gauge", "Received bytes over the line capacity, 0..1.",
       from_status([](const S& s) { return s.link_load; })},
      {"compass_divergence_degrees", "gauge", "Angle between the host and the device attitude.",
       from_status([](const S& s) { return s.divergence_deg; })},
      {"compass_heading_accuracy_degrees", "gauge", "1-sigma heading uncertainty of the host estimate (the device's without one).",
       [](const DeviceView& v) -> std::optional<double> {
         if (!best_attitude(v)) return std::nullopt;
         return heading_accuracy(v);
       }},
      {"compass_temperature_celsius", "gauge", "Barometer temperature.",
       [](const DeviceView& v) -> std::optional<double> {
         if (!v.env) return std::nullopt;
         return v.env->temperature_c;
       }},
      {"compass_pressure_pascals", "gauge", "Barometric pressure.",
       [](const DeviceView& v) -> std::optional<double> {
         if (!v.env) return std::nullopt;
         return v.env->pressure_pa;
       }},
      {"compass_sample_age_seconds", "gauge", "Time since the last telemetry sample arrived.",
       [now](const DeviceView& v) -> std::optional<double> {
         if (!v.has_sample) return std::nullopt;
         return sample_age_s(v, now);
       }},
  };
  std::string out;
  for (const Family& f : families) {
    out += "# HELP ";
    out += f.name;
    out += ' ';
    out += f.help;
    out += "\n# TYPE ";
    out += f.name;
    out += ' ';
    out += f.type;
    out += '\n';
    for (const auto& [id, v] : fleet.devices()) {
      const auto value = f.value(v);
      if (!value) continue;
      out += f.name;
      out += "{device_id=\"" + escape_label_value(id) + "\"} ";
      append_value(out, *value);
      out += '\n';
    }
  }
  out += "# HELP compass_link_state The serial link's state: 1 for the current state, 0 for the others.\n"
         "# TYPE compass_link_state gauge\n";
  for (const auto& [id, v] : fleet.devices()) {
    if (!v.status) continue;
    for (int st = compass_msg_OPENING; st <= compass_msg_INCOMPATIBLE; ++st) {
      out += "compass_link_state{device_id=\"" + escape_label_value(id) + "\",state=\"";
      out += bridge::enum_name(static_cast<compass_msg_LinkState>(st));
      out += v.status->link_state == st ? "\"} 1\n" : "\"} 0\n";
    }
  }
  return out;
}

std::string devices_json(const Fleet& fleet, SteadyTime now) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr); };
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const auto& [id, v] : fleet.devices()) {
    nlohmann::ordered_json j;
    j["device_id"] = id;
    j["device_name"] = v.info ? nlohmann::ordered_json(v.info->device_name) : nlohmann::ordered_json(nullptr);
    j["link_state"] = v.status ? nlohmann::ordered_json(bridge::enum_name(v.status->link_state)) : nlohmann::ordered_json(nullptr);
    if (v.status) {
      const auto& s = *v.status;
      j["frames_ok"] = s.frames_ok;
      j["crc_errors"] = s.crc_errors;
      j["frames_lost"] = s.frames_lost;
      j["sequence_gaps"] = s.sequence_gaps;
      j["reconnects"] = s.reconnects;
      j["link_load"] = num(s.link_load);
      j["divergence_deg"] = num(s.divergence_deg);
      j["divergence_warning"] = s.divergence_warning;
      j["calibration_state"] = bridge::enum_name(s.calibration_state);
      j["commands_accepted"] = s.commands_accepted;
    }
    const compass_msg_Attitude* a = best_attitude(v);
    j["attitude_source"] = a ? nlohmann::ordered_json(bridge::enum_name(a->source)) : nlohmann::ordered_json(nullptr);
    j["heading_magnetic_deg"] = num(a ? a->heading_magnetic_deg : kNaN);
    j["heading_true_deg"] = num(a && (a->flags & compass_msg_ATTITUDE_TRUE_HEADING) ? a->heading_true_deg : kNaN);
    j["roll_deg"] = num(a ? a->roll_deg : kNaN);
    j["pitch_deg"] = num(a ? a->pitch_deg : kNaN);
    j["heading_accuracy_deg"] = num(heading_accuracy(v));
    j["temperature_c"] = num(v.env ? v.env->temperature_c : kNaN);
    j["pressure_pa"] = num(v.env ? v.env->pressure_pa : kNaN);
    j["altitude_m"] = num(v.env ? v.env->altitude_m : kNaN);
    j["sample_age_s"] = num(sample_age_s(v, now));
    list.push_back(std::move(j));
  }
  return list.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace compass::web
