#include "columns.hpp"

#include "bridge/enum_names.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

namespace compass::top {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string str(const char* s, size_t n) { return std::string(s, strnlen(s, n)); }
template <size_t N>
std::string str(const char (&s)[N]) {
  return str(s, N);
}

int idx(Stream s) { return static_cast<int>(s); }

std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "-";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

double roll(const DeviceView& d) { return d.has_attitude ? d.attitude.roll_deg : kNaN; }
double pitch(const DeviceView& d) { return d.has_attitude ? d.attitude.pitch_deg : kNaN; }
double divergence(const DeviceView& d) { return d.has_status ? d.status.divergence_deg : kNaN; }
double link_load(const DeviceView& d) { return d.has_status ? d.status.link_load : kNaN; }
double temperature(const DeviceView& d) { return d.has_environment ? d.environment.temperature_c : kNaN; }
double pressure(const DeviceView& d) { return d.has_environment ? d.environment.pressure_pa : kNaN; }
double altitude(const DeviceView& d) { return d.has_environment ? d.environment.altitude_m : kNaN; }
double age(const DeviceView& d) { return d.sample_age_s; }
double crc_rate(const DeviceView& d) { return d.crc_errors_per_s; }
double gap_rate(const DeviceView& d) { return d.sequence_gaps_per_s; }
double loss_rate(const DeviceView& d) { return d.frames_lost_per_s; }
double link_number(const DeviceView& d) { return d.has_status ? static_cast<double>(d.status.link_state) : kNaN; }
double cal_number(const DeviceView& d) { return d.has_status ? static_cast<double>(d.status.calibration_state) : kNaN; }
double in_run_number(const DeviceView& d) {
  return d.has_status ? static_cast<double>(d.status.in_run_calibration) : kNaN;
}
double source_number(const DeviceView& d) { return d.has_attitude ? static_cast<double>(d.attitude.source) : kNaN; }
// Received over configured, the worst stream: 1 when every stream arrives at its rate.
double rate_ratio(const DeviceView& d) {
  double worst = kNaN;
  for (int i = 0; i < idx(Stream::kCount); ++i) {
    if (!(d.configured_hz[i] > 0)) continue;
    const double r = d.received_hz[i] / d.configured_hz[i];
    if (!(worst <= r)) worst = r;
  }
  return worst;
}

std::string link_text(const DeviceView& d) {
  return d.has_status ? bridge::enum_name(d.status.link_state) : "-";
}
std::string source_text(const DeviceView& d) {
  if (!d.has_attitude) return "-";
  return d.attitude.source == compass_msg_HOST ? "HOST" : "DEV";
}
std::string cal_text(const DeviceView& d) {
  return d.has_status ? bridge::enum_name(d.status.calibration_state) : "-";
}
std::string in_run_text(const DeviceView& d) {
  return d.has_status ? bridge::enum_name(d.status.in_run_calibration) : "-";
}
std::string rates_text(const double (&hz)[static_cast<int>(Stream::kCount)]) {
  std::string s;
  for (int i = 0; i < idx(Stream::kCount); ++i) {
    if (i > 0) s += '/';
    s += fixed(hz[i], 0);
  }
  return s;
}
std::string age_text(const DeviceView& d) {
  const double a = d.sample_age_s;
  if (!std::isfinite(a)) return "-";
  if (a < 10) return fixed(a, 1) + "s";
  if (a < 6000) return fixed(a, 0) + "s";
  return ">99m";
}
std::string percent(double ratio) { return std::isfinite(ratio) ? fixed(100 * ratio, 0) + "%" : "-"; }

Tone link_tone(const DeviceView& d) {
  if (!d.has_status) return Tone::kDim;
  switch (d.status.link_state) {
    case compass_msg_STREAMING: return d.stopped ? Tone::kWarn : Tone::kGood;
    case compass_msg_OPENING:
    case compass_msg_HANDSHAKE:
    case compass_msg_STALE: return Tone::kWarn;
    case compass_msg_DISCONNECTED:
    case compass_msg_INCOMPATIBLE: return Tone::kBad;
  }
  return Tone::kNormal;
}
Tone normal(const DeviceView&) { return Tone::kNormal; }
Tone divergence_tone(const DeviceView& d) {
  return d.has_status && d.status.divergence_warning ? Tone::kBad : Tone::kNormal;
}
Tone age_tone(const DeviceView& d) { return d.stopped ? Tone::kBad : Tone::kNormal; }
Tone cal_tone(const DeviceView& d) {
  if (!d.has_status) return Tone::kDim;
  if (d.status.calibration_state == compass_msg_FAILED) return Tone::kBad;
  if (d.status.calibration_state == compass_msg_NONE) return Tone::kWarn;
  return Tone::kNormal;
}
// The host's own estimate of the iron: a rejected one means the heading rests on the gyroscope.
Tone in_run_tone(const DeviceView& d) {
  if (!d.has_status) return Tone::kDim;
  switch (d.status.in_run_calibration) {
    case compass_msg_IN_RUN_CONVERGED: return Tone::kGood;
    case compass_msg_IN_RUN_REJECTED: return Tone::kWarn;
    case compass_msg_IN_RUN_OFF: return Tone::kDim;
    default: return Tone::kNormal;
  }
}
Tone rate_tone(const DeviceView& d) {
  const double r = rate_ratio(d);
  return std::isfinite(r) && r < 0.9 ? Tone::kWarn : Tone::kNormal;
}
Tone counter_tone_of(double per_s) { return per_s > 0 ? Tone::kWarn : Tone::kNormal; }
Tone crc_tone(const DeviceView& d) { return counter_tone_of(d.crc_errors_per_s); }
Tone gap_tone(const DeviceView& d) { return counter_tone_of(d.sequence_gaps_per_s); }
Tone loss_tone(const DeviceView& d) { return counter_tone_of(d.frames_lost_per_s); }
Tone load_tone(const DeviceView& d) { return link_load(d) > 0.9 ? Tone::kWarn : Tone::kNormal; }

}  // namespace

double heading_magnetic_deg(const DeviceView& d) { return d.has_attitude ? d.attitude.heading_magnetic_deg : kNaN; }
double heading_true_deg(const DeviceView& d) {
  if (!d.has_attitude || (d.attitude.flags & compass_msg_ATTITUDE_TRUE_HEADING) == 0) return kNaN;
  return d.attitude.heading_true_deg;
}
double heading_accuracy_deg(const DeviceView& d) {
  if (!d.has_attitude || (d.attitude.flags & compass_msg_ATTITUDE_HEADING_ACCURACY_UNKNOWN) != 0) return kNaN;
  return d.attitude.heading_accuracy_deg;
}

std::string printable(const std::string& s, bool no_space) {
  std::string out = s;
  for (char& c : out) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f || (no_space && u == ' ')) c = '?';
  }
  return out.empty() && no_space ? "?" : out;
}

const std::vector<Column>& screen_columns() {
  static const std::vector<Column> columns = {
      {"DEVICE", 0, Align::kLeft, [](const DeviceView& d) { return printable(d.device_id); }, nullptr, normal},
      {"LINK", 12, Align::kLeft, link_text, link_number, link_tone},
      {"HDG", 5, Align::kRight, [](const DeviceView& d) { return fixed(heading_magnetic_deg(d), 1); },
       heading_magnetic_deg, normal},
      {"TRUE", 5, Align::kRight, [](const DeviceView& d) { return fixed(heading_true_deg(d), 1); }, heading_true_deg,
       normal},
      {"SRC", 4, Align::kLeft, source_text, source_number, normal},
      {"ROLL", 6, Align::kRight, [](const DeviceView& d) { return fixed(roll(d), 1); }, roll, normal},
      {"PITCH", 5, Align::kRight, [](const DeviceView& d) { return fixed(pitch(d), 1); }, pitch, normal},
      {"ACC", 5, Align::kRight, [](const DeviceView& d) { return fixed(heading_accuracy_deg(d), 1); },
       heading_accuracy_deg, normal},
      {"DIV", 5, Align::kRight, [](const DeviceView& d) { return fixed(divergence(d), 1); }, divergence,
       divergence_tone},
      {"AGE", 5, Align::kRight, age_text, age, age_tone},
      {"CAL", 10, Align::kLeft, cal_text, cal_number, cal_tone},
      {"IN-RUN", 10, Align::kLeft, in_run_text, in_run_number, in_run_tone},
      {"RX HZ i/m/a/e", 15, Align::kLeft, [](const DeviceView& d) { return rates_text(d.received_hz); }, rate_ratio,
       rate_tone},
      {"CFG HZ", 15, Align::kLeft, [](const DeviceView& d) { return rates_text(d.configured_hz); }, nullptr, normal},
      {"LOAD", 4, Align::kRight, [](const DeviceView& d) { return percent(link_load(d)); }, link_load, load_tone},
      {"CRC/s", 5, Align::kRight, [](const DeviceView& d) { return fixed(d.crc_errors_per_s, 1); }, crc_rate, crc_tone},
      {"GAP/s", 5, Align::kRight, [](const DeviceView& d) { return fixed(d.sequence_gaps_per_s, 1); }, gap_rate,
       gap_tone},
      {"LOSS/s", 6, Align::kRight, [](const DeviceView& d) { return fixed(d.frames_lost_per_s, 1); }, loss_rate,
       loss_tone},
      {"TEMP C", 6, Align::kRight, [](const DeviceView& d) { return fixed(temperature(d), 1); }, temperature, normal},
      {"hPa", 7, Align::kRight, [](const DeviceView& d) { return fixed(pressure(d) / 100.0, 1); }, pressure, normal},
      {"ALT m", 7, Align::kRight, [](const DeviceView& d) { return fixed(altitude(d), 1); }, altitude, normal},
  };
  return columns;
}

std::vector<Field> device_fields(const DeviceView& d) {
  auto num = [](double v, int decimals = 1) { return FieldValue{v, decimals}; };
  auto text = [](std::string s) { return FieldValue{std::move(s)}; };
  auto count = [](uint64_t v) { return FieldValue{v}; };
  auto flag = [](bool v) { return FieldValue{v}; };
  auto known = [](bool have, std::string s) { return have ? FieldValue{std::move(s)} : FieldValue{}; };
  const compass_msg_DeviceStatus& st = d.status;
  const bool s = d.has_status;
  std::vector<Field> f = {
      {"device_id", text(d.device_id), true},
      {"link_state", known(d.has_status, link_text(d)), true},
      {"source", known(d.has_attitude, d.has_attitude ? bridge::enum_name(d.attitude.source) : ""), true},
      {"heading_magnetic_deg", num(heading_magnetic_deg(d), 2), true},
      {"heading_true_deg", num(heading_true_deg(d), 2), true},
      {"roll_deg", num(roll(d), 2), true},
      {"pitch_deg", num(pitch(d), 2), true},
      {"heading_accuracy_deg", num(heading_accuracy_deg(d), 2), true},
      {"divergence_deg", num(divergence(d), 2), true},
      {"calibration_state", known(d.has_status, cal_text(d)), true},
      {"in_run_calibration", known(d.has_status, in_run_text(d)), true},
      {"imu_received_hz", num(d.received_hz[idx(Stream::kImu)]), true},
      {"imu_rate_hz", num(d.configured_hz[idx(Stream::kImu)]), true},
      {"mag_received_hz", num(d.received_hz[idx(Stream::kMag)]), true},
      {"mag_rate_hz", num(d.configured_hz[idx(Stream::kMag)]), true},
      {"attitude_received_hz", num(d.received_hz[idx(Stream::kAttitude)]), true},
      {"attitude_rate_hz", num(d.configured_hz[idx(Stream::kAttitude)]), true},
      {"environment_received_hz", num(d.received_hz[idx(Stream::kEnvironment)]), true},
      {"environment_rate_hz", num(d.configured_hz[idx(Stream::kEnvironment)]), true},
      {"link_load", num(link_load(d), 3), true},
      {"crc_errors_per_s", num(d.crc_errors_per_s, 2), true},
      {"sequence_gaps_per_s", num(d.sequence_gaps_per_s, 2), true},
      {"frames_lost_per_s", num(d.frames_lost_per_s, 2), true},
      {"temperature_c", num(temperature(d), 2), true},
      {"pressure_pa", num(pressure(d), 1), true},
      {"altitude_m", num(altitude(d), 2), true},
      {"sample_age_s", num(d.sample_age_s, 2), true},
      {"stopped", flag(d.stopped), true},
      // JSON only: what the detail pane shows beside the table.
      {"device_name", text(d.has_info ? str(d.info.device_name) : ""), false},
      {"hostname", text(d.has_info ? str(d.info.hostname) : ""), false},
      {"port", text(s ? str(st.port) : ""), false},
      {"firmware_version", text(s && st.firmware_version[0] ? str(st.firmware_version)
                                                            : (d.has_info ? str(d.info.firmware_version) : "")),
       false},
      {"last_error", text(s ? str(st.last_error) : ""), false},
      {"duplicate_device_id", flag(s && st.duplicate_device_id), false},
      {"commands_accepted", flag(s && st.commands_accepted), false},
      {"divergence_warning", flag(s && st.divergence_warning), false},
      {"declination_deg", num(d.has_attitude ? d.attitude.declination_deg : kNaN, 2), false},
      {"flags", count(d.has_attitude ? d.attitude.flags : 0), false},
      {"bytes_received", count(s ? st.bytes_received : 0), false},
      {"frames_ok", count(s ? st.frames_ok : 0), false},
      {"crc_errors", count(s ? st.crc_errors : 0), false},
      {"sequence_gaps", count(s ? st.sequence_gaps : 0), false},
      {"frames_lost", count(s ? st.frames_lost : 0), false},
      {"reconnects", count(s ? st.reconnects : 0), false},
      {"calibration_id", count(d.has_info ? d.info.calibration_id : 0), false},
  };
  return f;
}

}  // namespace compass::top
