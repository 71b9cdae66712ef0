#include "clients/web/wire.hpp"

#include "bridge/sample_format.hpp"
#include "compass/version.hpp"

#include <charconv>
#include <cmath>

namespace compass::web {

void append_number(std::string& out, double v, int digits) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, digits);
  out.append(buf, r.ptr);
}

void append_string(std::string& out, const std::string& s) { out += nlohmann::json(s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace); }

namespace {

void append_ms(std::string& out, int64_t time_ns) { append_number(out, static_cast<double>(time_ns / 100000) / 10.0, 15); }

void append_attitude(std::string& out, const std::optional<compass_msg_Attitude>& a) {
  if (!a) {
    out += "null,null,null,null,null,null";
    return;
  }
  append_number(out, a->heading_magnetic_deg);
  out += ',';
  append_number(out, a->heading_true_deg);
  out += ',';
  append_number(out, a->roll_deg);
  out += ',';
  append_number(out, a->pitch_deg);
  out += ',';
  append_number(out, a->heading_accuracy_deg, 4);
  out += ',';
  out += std::to_string(a->flags);
}

nlohmann::ordered_json device_json(const DeviceView& v) {
  nlohmann::ordered_json j;
  j["id"] = v.device_id;
  if (v.status) j["status"] = bridge::to_json(*v.status);
  if (v.info) j["info"] = bridge::to_json(*v.info);
  if (v.calibration) j["calibration"] = bridge::to_json(*v.calibration);
  return j;
}

}  // namespace

std::string hello_message(bool commands, bool token_required) {
  nlohmann::ordered_json j{{"t", "hello"}, {"version", COMPASS_VERSION}, {"commands", commands}, {"token", token_required}};
  return j.dump();
}

std::string tick_message(const Fleet& fleet, const std::vector<std::string>& changed, const std::vector<std::string>& gone,
                         SteadyTime now) {
  std::string out = "{\"t\":\"tick\",\"now\":";
  append_ms(out, std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
  out += ",\"rows\":[";
  bool first = true;
  for (const auto& [id, v] : fleet.devices()) {
    if (!first) out += ',';
    first = false;
    out += '[';
    append_string(out, id);
    out += ',';
    append_attitude(out, v.host);
    out += ',';
    append_attitude(out, v.device);
    out += ',';
    if (v.env) {
      append_number(out, v.env->temperature_c, 4);
      out += ',';
      append_number(out, v.env->pressure_pa, 7);
      out += ',';
      append_number(out, v.env->altitude_m, 5);
    } else {
      out += "null,null,null";
    }
    out += ',';
    if (v.has_sample) append_number(out, std::chrono::duration<double>(now - v.last_sample).count(), 3);
    else out += "null";
    out += ']';
  }
  out += "],\"dev\":[";
  first = true;
  for (const auto& id : changed) {
    const DeviceView* v = fleet.find(id);
    if (!v) continue;
    if (!first) out += ',';
    first = false;
    out += device_json(*v).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  }
  out += "],\"gone\":[";
  first = true;
  for (const auto& id : gone) {
    if (!first) out += ',';
    first = false;
    append_string(out, id);
  }
  out += "]}";
  return out;
}

std::string series_message(const std::string& device_id, const SeriesBuffer& s) {
  std::string out = "{\"t\":\"series\",\"id\":";
  append_string(out, device_id);
  auto list = [&](const char* name, const auto& samples, auto&& row) {
    out += ",\"";
    out += name;
    out += "\":[";
    bool first = true;
    for (const auto& x : samples) {
      if (!first) out += ',';
      first = false;
      out += '[';
      append_ms(out, x.sample_time_ns);
      row(x);
      out += ']';
    }
    out += ']';
  };
  auto num = [&](double v, int digits = 6) {
    out += ',';
    append_number(out, v, digits);
  };
  list("att", s.attitude, [&](const compass_msg_Attitude& a) {
    out += a.source == compass_msg_HOST ? ",1" : ",0";
    num(a.heading_magnetic_deg);
    num(a.heading_true_deg);
    num(a.roll_deg);
    num(a.pitch_deg);
    num(a.heading_accuracy_deg, 4);
    out += ',' + std::to_string(a.flags);
  });
  list("imu", s.imu, [&](const compass_msg_RawImu& m) {
    for (double x : m.accel_m_s2) num(x, 5);
    for (double x : m.gyro_rad_s) num(x, 5);
    num(m.temperature_c, 4);
  });
  list("mag", s.mag, [&](const compass_msg_RawMag& m) {
    for (double x : m.field_measured_ut) num(x, 5);
    for (double x : m.field_calibrated_ut) num(x, 5);
  });
  list("env", s.env, [&](const compass_msg_Environment& e) {
    num(e.pressure_pa, 8);
    num(e.temperature_c, 4);
    num(e.altitude_m, 6);
  });
  out += '}';
  return out;
}

}  // namespace compass::web
