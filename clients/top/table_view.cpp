#include "table_view.hpp"

#include "columns.hpp"

#include "bridge/device_filter.hpp"
#include "bridge/enum_names.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

namespace compass::top {

namespace {

std::string str(const char* s, size_t n) { return std::string(s, strnlen(s, n)); }
template <size_t N>
std::string str(const char (&s)[N]) {
  return str(s, N);
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool is_continuation(char c) { return (static_cast<unsigned char>(c) & 0xC0) == 0x80; }

// One line of the frame: text with attributes, cut at the screen's width (never wrapped).
class Line {
 public:
  Line(int width, bool colour) : width_(width), colour_(colour) {}

  // Appends text in the attributes sgr ("" = none); what passes the width is dropped.
  void add(const std::string& text, const std::string& sgr = "") {
    if (used_ >= width_ || text.empty()) return;
    size_t end = 0;
    int cells = 0;
    while (end < text.size() && cells < width_ - used_) {
      ++end;
      while (end < text.size() && is_continuation(text[end])) ++end;
      ++cells;
    }
    // Under a base (the selected row's reverse video) only a cell's own attributes are switched.
    if (!sgr.empty()) out_ += "\x1b[" + (base_.empty() ? sgr : base_ + ";" + sgr) + "m";
    out_.append(text, 0, end);
    if (!sgr.empty()) out_ += base_.empty() ? "\x1b[0m" : "\x1b[0;" + base_ + "m";
    used_ += cells;
  }
  void pad(int n, const std::string& sgr = "") {
    if (n > 0) add(std::string(static_cast<size_t>(n), ' '), sgr);
  }
  void fill() { pad(width_ - used_); }
  // Attributes under everything added from now on (reverse video for the selected row).
  void set_base(const std::string& sgr) {
    base_ = sgr;
    if (!base_.empty()) out_ += "\x1b[" + base_ + "m";
  }
  std::string finish() {
    if (!base_.empty()) out_ += "\x1b[0m";
    return out_;
  }
  int used() const { return used_; }
  bool colour() const { return colour_; }

 private:
  int width_;
  bool colour_;
  int used_ = 0;
  std::string base_;
  std::string out_;
};

std::string tone_sgr(Tone t, bool colour) {
  if (!colour) return "";
  switch (t) {
    case Tone::kGood: return "32";
    case Tone::kWarn: return "33";
    case Tone::kBad: return "1;31";
    case Tone::kDim: return "2";
    case Tone::kNormal: break;
  }
  return "";
}

std::string cell(const std::string& text, int width, Align align) {
  const int w = visible_width(text);
  if (w >= width) return text;  // never cut a cell (DEVICE and LINK stay literal); the line is cut instead
  const std::string padding(static_cast<size_t>(width - w), ' ');
  return align == Align::kLeft ? text + padding : padding + text;
}

// The columns that fit, left to right; DEVICE and LINK always.
std::vector<size_t> fitting_columns(int width, int device_width) {
  const auto& cols = screen_columns();
  std::vector<size_t> out;
  int used = 1;  // the selection marker
  for (size_t i = 0; i < cols.size(); ++i) {
    const int w = i == 0 ? device_width : cols[i].width;
    const int need = (out.empty() ? 0 : 1) + w;
    if (i >= 2 && used + need > width) break;
    out.push_back(i);
    used += need;
  }
  return out;
}

int selected_index(const ViewState& state, const std::vector<DeviceView>& rows) {
  for (size_t i = 0; i < rows.size(); ++i)
    if (rows[i].device_id == state.selected) return static_cast<int>(i);
  return rows.empty() ? -1 : 0;
}

std::string fmt(const char* format, double v) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}
std::string vec3(const double (&v)[3], const char* format) {
  return fmt(format, v[0]) + " " + fmt(format, v[1]) + " " + fmt(format, v[2]);
}
std::string hex(unsigned v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%02x", v);
  return buf;
}
std::string u(uint64_t v) { return std::to_string(v); }

std::string flag_names(uint32_t flags) {
  static const std::pair<uint32_t, const char*> names[] = {
      {compass_msg_ATTITUDE_INITIALISING, "INITIALISING"},
      {compass_msg_ATTITUDE_MAG_DISTURBANCE, "MAG_DISTURBANCE"},
      {compass_msg_ATTITUDE_ACCEL_REJECTED, "ACCEL_REJECTED"},
      {compass_msg_ATTITUDE_MAG_UNAVAILABLE, "MAG_UNAVAILABLE"},
      {compass_msg_ATTITUDE_GYRO_BIAS_CONVERGED, "GYRO_BIAS_CONVERGED"},
      {compass_msg_ATTITUDE_AT_REST, "AT_REST"},
      {compass_msg_ATTITUDE_GYRO_SATURATED, "GYRO_SATURATED"},
      {compass_msg_ATTITUDE_TRUE_HEADING, "TRUE_HEADING"},
      {compass_msg_ATTITUDE_DIVERGENCE, "DIVERGENCE"},
      {compass_msg_ATTITUDE_HEADING_ACCURACY_UNKNOWN, "HEADING_ACCURACY_UNKNOWN"},
  };
  std::string s;
  for (const auto& [bit, name] : names) {
    if ((flags & bit) == 0) continue;
    if (!s.empty()) s += ',';
    s += name;
  }
  return s.empty() ? "-" : s;
}

// The detail pane of one device: DeviceInfo, the raw sensors and the whole status, as labelled
// groups of items that render() flows into the terminal's width.
struct PaneGroup {
  std::string label;
  std::vector<std::string> items;
};

std::vector<PaneGroup> detail_groups(const DeviceView& d) {
  std::vector<PaneGroup> g;
  const auto& i = d.info;
  const auto& s = d.status;
  if (d.has_info) {
    g.push_back({"info",
                 {"name " + printable(str(i.device_name)), "host " + printable(str(i.hostname)),
                  "publisher " + printable(str(i.publisher)), "firmware " + printable(str(i.firmware_version)),
                  "protocol " + u(i.protocol_major) + "." + u(i.protocol_minor), "port " + printable(str(i.port)),
                  "baud " + u(i.uart_baud), "boot " + u(i.boot_count), "reset " + u(i.reset_cause),
                  "uid " + printable(str(i.unique_id_hex))}});
    g.push_back({"sensors",
                 {"imu " + hex(i.imu_chip_id) + " rev " + hex(i.imu_revision), "mag " + hex(i.mag_chip_id),
                  "baro " + hex(i.baro_chip_id),
                  "ranges " + fmt("%.0f", i.accel_range_m_s2) + " m/s2 " + fmt("%.1f", i.gyro_range_rad_s) + " rad/s " +
                      fmt("%.0f", i.mag_range_ut) + " uT",
                  "estimator " + u(i.estimator_id), "calibration_id " + u(i.calibration_id)}});
  } else {
    g.push_back({"info", {"no DeviceInfo yet"}});
  }
  if (d.has_imu) {
    g.push_back(
        {"imu",
         {"accel " + vec3(d.imu.accel_m_s2, "%.3f") + " m/s2", "gyro " + vec3(d.imu.gyro_rad_s, "%.4f") + " rad/s",
          fmt("%.1f", d.imu.temperature_c) + " C", "saturation " + hex(d.imu.saturation_flags)}});
  } else {
    g.push_back({"imu", {"no raw_imu yet"}});
  }
  if (d.has_mag) {
    g.push_back({"mag",
                 {"measured " + vec3(d.mag.field_measured_ut, "%.2f") + " uT",
                  d.mag.calibrated ? "calibrated " + vec3(d.mag.field_calibrated_ut, "%.2f") + " uT"
                                   : std::string("no calibration in use")}});
  } else {
    g.push_back({"mag", {"no raw_mag yet"}});
  }
  if (d.has_attitude) {
    const auto& a = d.attitude;
    g.push_back({"attitude",
                 {bridge::enum_name(a.source),
                  "q " + fmt("%.4f", a.q_body_to_enu[0]) + " " + fmt("%.4f", a.q_body_to_enu[1]) + " " +
                      fmt("%.4f", a.q_body_to_enu[2]) + " " + fmt("%.4f", a.q_body_to_enu[3]),
                  "declination " + fmt("%.2f", a.declination_deg), "flags " + flag_names(a.flags)}});
  }
  if (d.has_environment) {
    g.push_back({"baro",
                 {fmt("%.1f", d.environment.pressure_pa) + " Pa", fmt("%.2f", d.environment.temperature_c) + " C",
                  fmt("%.1f", d.environment.altitude_m) + " m"}});
  }
  if (d.has_status) {
    g.push_back({"link",
                 {"frames " + u(s.frames_ok), "bytes " + u(s.bytes_received), "crc " + u(s.crc_errors),
                  "cobs " + u(s.cobs_errors), "resyncs " + u(s.resyncs), "gaps " + u(s.sequence_gaps),
                  "lost " + u(s.frames_lost), "unknown " + u(s.unknown_types), "bad_version " + u(s.bad_versions),
                  "short " + u(s.short_frames), "reconnects " + u(s.reconnects),
                  "drift " + fmt("%.1f", s.clock_drift_ppm) + " ppm"}});
    g.push_back({"device",
                 {"uptime " + fmt("%.0f", static_cast<double>(s.device_uptime_us) / 1e6) + " s",
                  "load " + fmt("%.0f", 100 * s.device_loop_load) + "%", "health " + hex(s.sensor_health),
                  "self_test " + hex(s.self_test), "i2c " + u(s.i2c_errors), "dropped " + u(s.dropped_samples),
                  "tx_dropped " + u(s.device_tx_frames_dropped), "rx_rejected " + u(s.device_rx_frames_rejected)}});
    std::vector<std::string> state = {std::string("calibration ") + bridge::enum_name(s.calibration_state),
                                      std::string("in-run ") + bridge::enum_name(s.in_run_calibration),
                                      s.commands_accepted ? "commands accepted" : "commands refused",
                                      "foreign_writers " + u(s.foreign_writers)};
    if (s.duplicate_device_id) state.push_back("DUPLICATE device_id");
    state.push_back("last_error " + (s.last_error[0] ? printable(str(s.last_error)) : std::string("-")));
    g.push_back({"state", state});
  } else {
    g.push_back({"link", {"no DeviceStatus yet"}});
  }
  return g;
}

// The groups flowed into lines of width: the label, then as many items as fit, two spaces apart.
// An item wider than a line gets a line of its own (and is cut there).
std::vector<std::pair<std::string, std::string>> flow(const std::vector<PaneGroup>& groups, int width) {
  constexpr int kLabel = 10;
  const int room = std::max(width - kLabel, 10);
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& grp : groups) {
    std::string line;
    bool first = true;
    for (const auto& item : grp.items) {
      if (!line.empty() && visible_width(line) + 2 + visible_width(item) > room) {
        out.push_back({first ? grp.label : "", line});
        first = false;
        line.clear();
      }
      if (!line.empty()) line += "  ";
      line += item;
    }
    if (!line.empty()) out.push_back({first ? grp.label : "", line});
  }
  return out;
}

}  // namespace

int visible_width(const std::string& line) {
  int w = 0;
  for (size_t i = 0; i < line.size(); ++i) {
    if (line[i] == '\x1b' && i + 1 < line.size() && line[i + 1] == '[') {
      i += 2;
      while (i < line.size() && !(line[i] >= '@' && line[i] <= '~')) ++i;
      continue;
    }
    if (!is_continuation(line[i])) ++w;
  }
  return w;
}

std::vector<DeviceView> visible_rows(const ViewState& state, std::vector<DeviceView> all) {
  const std::string needle = lower(state.filter);
  std::vector<DeviceView> rows;
  for (auto& d : all) {
    const std::string name = d.has_info ? str(d.info.device_name) : std::string();
    if (!bridge::device_matches(d.device_id, state.device, name)) continue;
    if (!needle.empty()) {
      const std::string port = d.has_status ? str(d.status.port) : std::string();
      const std::string link = d.has_status ? bridge::enum_name(d.status.link_state) : "";
      const std::string hay = lower(d.device_id + "\n" + name + "\n" + port + "\n" + link);
      if (hay.find(needle) == std::string::npos) continue;
    }
    rows.push_back(std::move(d));
  }
  const auto& cols = screen_columns();
  const Column& c = cols[std::min(state.sort_column, cols.size() - 1)];
  const bool desc = state.descending;
  std::stable_sort(rows.begin(), rows.end(), [&](const DeviceView& a, const DeviceView& b) {
    if (c.number != nullptr) {
      const double x = c.number(a), y = c.number(b);
      const bool xn = std::isnan(x), yn = std::isnan(y);
      if (xn != yn) return yn;  // unknown values last in either direction
      if (!xn && x != y) return desc ? x > y : x < y;
    } else {
      const std::string x = c.text(a), y = c.text(b);
      if (x != y) return desc ? x > y : x < y;
    }
    return a.device_id < b.device_id;
  });
  return rows;
}

bool apply_key(ViewState& st, Key key, char c, const std::vector<DeviceView>& rows) {
  if (st.editing_filter) {
    if (key == Key::kChar && static_cast<unsigned char>(c) >= 0x20 && c != 0x7f) st.filter += c;
    if (key == Key::kBackspace && !st.filter.empty()) st.filter.pop_back();
    if (key == Key::kEnter) st.editing_filter = false;
    if (key == Key::kEscape) {
      st.filter.clear();
      st.editing_filter = false;
    }
    return true;
  }
  const int n = static_cast<int>(rows.size());
  int sel = selected_index(st, rows);
  auto select = [&](int i) {
    if (n > 0) st.selected = rows[static_cast<size_t>(std::clamp(i, 0, n - 1))].device_id;
  };
  const size_t ncols = screen_columns().size();
  switch (key) {
    case Key::kUp: select(sel - 1); break;
    case Key::kDown: select(sel + 1); break;
    case Key::kPageUp: select(sel - 10); break;
    case Key::kPageDown: select(sel + 10); break;
    case Key::kHome: select(0); break;
    case Key::kEnd: select(n - 1); break;
    case Key::kEnter:
      if (n > 0) {
        select(sel);
        st.detail = !st.detail;
      }
      break;
    case Key::kEscape: st.detail = false; break;
    case Key::kChar:
      switch (c) {
        case 'q':
        case 'Q': return false;
        case 'k': select(sel - 1); break;
        case 'j': select(sel + 1); break;
        case '>':
        case 's': st.sort_column = (st.sort_column + 1) % ncols; break;
        case '<': st.sort_column = (st.sort_column + ncols - 1) % ncols; break;
        case 'r': st.descending = !st.descending; break;
        case '/': st.editing_filter = true; break;
        default: break;
      }
      break;
    default: break;
  }
  return true;
}

std::vector<std::string> render(const ViewState& st, const std::vector<DeviceView>& rows, int width, int height,
                                const FrameStyle& style) {
  width = std::max(width, 1);
  height = std::max(height, 1);
  const bool colour = style.colour;
  const auto& cols = screen_columns();
  std::vector<std::string> lines;

  // Top line: who, how many, the sort and the filter.
  {
    Line l(width, colour);
    const Column& sc = cols[std::min(st.sort_column, cols.size() - 1)];
    std::string t = style.title + "  " + std::to_string(rows.size()) + (rows.size() == 1 ? " device" : " devices") +
                    "  sort " + sc.header + (st.descending ? " desc" : " asc");
    if (!st.filter.empty()) t += "  filter \"" + printable(st.filter) + "\"";
    if (!st.device.empty()) t += "  device " + printable(st.device);
    l.add(t, colour ? "1" : "");
    lines.push_back(l.finish());
  }

  int device_width = 6;
  for (const auto& d : rows) device_width = std::max(device_width, visible_width(printable(d.device_id)));
  const std::vector<size_t> shown = fitting_columns(width, device_width);

  {
    Line l(width, colour);
    l.set_base("7");
    l.add(" ");
    for (size_t k = 0; k < shown.size(); ++k) {
      const Column& c = cols[shown[k]];
      if (k > 0) l.add(" ");
      const int w = shown[k] == 0 ? device_width : c.width;
      l.add(cell(c.header, w, c.align), shown[k] == st.sort_column ? "1" : "");
    }
    l.fill();
    lines.push_back(l.finish());
  }

  const int sel = selected_index(st, rows);
  const bool detail = st.detail && sel >= 0;
  std::vector<std::pair<std::string, std::string>> pane;
  if (detail) {
    pane = flow(detail_groups(rows[static_cast<size_t>(sel)]), width);
    // The table keeps a few rows (title, header, keys and the pane's head line aside).
    const int keep = std::min(static_cast<int>(rows.size()), 3);
    const int room = std::max(height - 4 - keep, 0);
    if (static_cast<int>(pane.size()) > room) pane.resize(static_cast<size_t>(room));
  }
  const int reserved = 3 + (detail ? 1 + static_cast<int>(pane.size()) : 0);
  const int area = std::max(height - reserved, detail ? 1 : 0);
  const int first = sel >= area ? sel - area + 1 : 0;

  if (rows.empty()) {
    Line l(width, colour);
    l.add(st.device.empty() && st.filter.empty() ? " waiting for devices on the DDS domain..." : " no device matches");
    lines.push_back(l.finish());
  }
  for (int r = first; r < static_cast<int>(rows.size()) && r < first + area; ++r) {
    const DeviceView& d = rows[static_cast<size_t>(r)];
    const bool is_sel = r == sel;
    Line l(width, colour);
    if (is_sel) l.set_base("7");
    l.add(is_sel ? ">" : " ");
    for (size_t k = 0; k < shown.size(); ++k) {
      const Column& c = cols[shown[k]];
      if (k > 0) l.add(" ");
      const int w = shown[k] == 0 ? device_width : c.width;
      l.add(cell(c.text(d), w, c.align), tone_sgr(c.tone(d), colour));
    }
    if (is_sel) l.fill();
    lines.push_back(l.finish());
  }
  while (static_cast<int>(lines.size()) < height - 1 - (detail ? 1 + static_cast<int>(pane.size()) : 0))
    lines.emplace_back();

  if (detail) {
    const DeviceView& d = rows[static_cast<size_t>(sel)];
    Line head(width, colour);
    head.set_base("7");
    head.add(" " + printable(d.device_id) + (d.stopped ? "  (no samples: stopped)" : "") + "  esc closes");
    head.fill();
    lines.push_back(head.finish());
    for (const auto& [label, text] : pane) {
      Line l(width, colour);
      l.add(cell(label, 9, Align::kLeft), colour ? "1" : "");
      l.add(" " + text);
      lines.push_back(l.finish());
    }
  }
  while (static_cast<int>(lines.size()) > height - 1) lines.pop_back();

  {
    Line l(width, colour);
    if (st.editing_filter) {
      l.add("filter: " + printable(st.filter) + "_   enter keeps it, esc clears it");
    } else {
      constexpr std::pair<const char*, const char*> kKeys[] = {
          {"q", " quit  "}, {"</>", " sort  "}, {"r", " reverse  "}, {"/", " filter  "}, {"up/down", " select  "},
          {"enter", " detail"}};
      for (const auto& [key, what] : kKeys) {
        l.add(key, colour ? "1" : "");
        l.add(what);
      }
    }
    lines.push_back(l.finish());
  }
  return lines;
}

}  // namespace compass::top
