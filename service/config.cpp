// TOML → Config with every problem collected (not just the first), each naming file, key and reason.
#include "service/config.hpp"

#include "bridge/ros2_names.hpp"

#include <arpa/inet.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "service/nmea_sentence.hpp"
#include "service/device_defaults.hpp"

namespace compass::service {

double StreamRates::slowest_period_s() const {
  double slowest = 0.0;
  for (double hz : {raw_imu_hz, raw_mag_hz, attitude_hz, environment_hz, status_hz}) {
    if (hz > 0.0) slowest = std::max(slowest, 1.0 / hz);
  }
  return slowest;
}

const char* in_run_calibration_name(InRunCalibration mode) {
  switch (mode) {
    case InRunCalibration::kOff: return "off";
    case InRunCalibration::kHost: return "host";
    case InRunCalibration::kDevice: return "device";
  }
  return "host";
}

std::string local_hostname() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0 || buf[0] == '\0') return "localhost";
  return buf;
}

bool parse_tcp_port(const std::string& port, std::string& host, std::uint16_t& tcp_port) {
  if (port.rfind("tcp:", 0) != 0) return false;
  const std::string rest = port.substr(4);
  const auto colon = rest.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 >= rest.size()) return false;
  host = rest.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  const std::string num = rest.substr(colon + 1);
  unsigned value = 0;
  auto [ptr, ec] = std::from_chars(num.data(), num.data() + num.size(), value);
  if (ec != std::errc{} || ptr != num.data() + num.size() || value == 0 || value > 65535) return false;
  tcp_port = static_cast<std::uint16_t>(value);
  return true;
}

bool parse_nmea_endpoint(const std::string& text, NmeaEndpoint& out) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 >= text.size()) return false;
  std::string address = text.substr(0, colon);
  const bool bracketed = address.size() > 2 && address.front() == '[' && address.back() == ']';
  if (bracketed) address = address.substr(1, address.size() - 2);
  unsigned char buf[16];
  const bool v4 = !bracketed && inet_pton(AF_INET, address.c_str(), buf) == 1;
  const bool v6 = bracketed && inet_pton(AF_INET6, address.c_str(), buf) == 1;
  if (!v4 && !v6) return false;
  const std::string num = text.substr(colon + 1);
  unsigned value = 0;
  auto [ptr, ec] = std::from_chars(num.data(), num.data() + num.size(), value);
  if (ec != std::errc{} || ptr != num.data() + num.size() || value == 0 || value > 65535) return false;
  out.text = text;
  out.address = address;
  out.port = static_cast<std::uint16_t>(value);
  return true;
}

namespace {

// The bounds of the IDL strings these settings travel in (idl/compass.idl): a longer value would be
// cut on the wire, and two device_ids differing only past the bound would become one instance.
constexpr std::size_t kDeviceIdMax = 127;
constexpr std::size_t kDeviceNameMax = 63;
constexpr std::size_t kRos2NamespaceMax = 63;
constexpr std::size_t kPortMax = 255;

constexpr std::array<std::uint32_t, 8> kBauds = {9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600};

// Collects errors and reads typed values, reporting the key path and the source position.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  void error(const toml::node* node, const std::string& key, const std::string& problem) {
    std::ostringstream out;
    out << file_;
    std::string position;
    if (node != nullptr && node->source().begin.line != 0) {
      position = ':' + std::to_string(node->source().begin.line) + ':' + std::to_string(node->source().begin.column);
      // A wrong [device_defaults] value reaches every device that takes it: say so once.
      if (!reported_.insert(position + problem).second) return;
    }
    out << position << ": " << key << ": " << problem;
    errors_.push_back(out.str());
  }

  // Reports keys of `table` not in `known`.
  void check_keys(const toml::table& table, const std::string& prefix,
                  std::initializer_list<std::string_view> known) {
    for (const auto& [key, node] : table) {
      if (std::find(known.begin(), known.end(), key.str()) == known.end()) {
        error(&node, join(prefix, key.str()), "unknown key");
      }
    }
  }

  static std::string join(const std::string& prefix, std::string_view key) {
    return prefix.empty() ? std::string(key) : prefix + "." + std::string(key);
  }

  bool get_string(const toml::table& t, const std::string& prefix, std::string_view key, std::string& out) {
    const toml::node* node = t.get(key);
    if (node == nullptr) return false;
    if (const auto* s = node->as_string()) {
      out = s->get();
      return true;
    }
    error(node, join(prefix, key), std::string("expected a string, got ") + type_name(*node));
    return false;
  }

  bool get_bool(const toml::table& t, const std::string& prefix, std::string_view key, bool& out) {
    const toml::node* node = t.get(key);
    if (node == nullptr) return false;
    if (const auto* b = node->as_boolean()) {
      out = b->get();
      return true;
    }
    error(node, join(prefix, key), std::string("expected true or false, got ") + type_name(*node));
    return false;
  }

  // Integers are accepted where a number is expected.
  bool get_number(const toml::table& t, const std::string& prefix, std::string_view key, double& out,
                  double lo, double hi, const char* unit) {
    const toml::node* node = t.get(key);
    if (node == nullptr) return false;
    double value = 0.0;
    if (const auto* f = node->as_floating_point()) {
      value = f->get();
    } else if (const auto* i = node->as_integer()) {
      value = static_cast<double>(i->get());
    } else {
      error(node, join(prefix, key), std::string("expected a number, got ") + type_name(*node));
      return false;
    }
    if (!std::isfinite(value) || value < lo || value > hi) {
      std::ostringstream msg;
      msg << value << " is out of range [" << lo << ", " << hi << "] " << unit;
      error(node, join(prefix, key), msg.str());
      return false;
    }
    out = value;
    return true;
  }

  bool get_integer(const toml::table& t, const std::string& prefix, std::string_view key, std::int64_t& out,
                   std::int64_t lo, std::int64_t hi) {
    const toml::node* node = t.get(key);
    if (node == nullptr) return false;
    const auto* i = node->as_integer();
    if (i == nullptr) {
      error(node, join(prefix, key), std::string("expected an integer, got ") + type_name(*node));
      return false;
    }
    if (i->get() < lo || i->get() > hi) {
      error(node, join(prefix, key),
            std::to_string(i->get()) + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
      return false;
    }
    out = i->get();
    return true;
  }

  const toml::table* get_table(const toml::table& t, const std::string& prefix, std::string_view key) {
    const toml::node* node = t.get(key);
    if (node == nullptr) return nullptr;
    if (const auto* table = node->as_table()) return table;
    error(node, join(prefix, key), std::string("expected a table, got ") + type_name(*node));
    return nullptr;
  }

  static const char* type_name(const toml::node& node) {
    switch (node.type()) {
      case toml::node_type::string: return "a string";
      case toml::node_type::integer: return "an integer";
      case toml::node_type::floating_point: return "a number";
      case toml::node_type::boolean: return "a boolean";
      case toml::node_type::table: return "a table";
      case toml::node_type::array: return "an array";
      default: return "a date/time";
    }
  }

  std::vector<std::string>& errors() { return errors_; }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
  std::vector<std::string> errors_;
  std::set<std::string> reported_;  // position + problem of each error so far
};

std::string too_long(const std::string& value, std::size_t max, const char* why) {
  return "is " + std::to_string(value.size()) + " characters long; at most " + std::to_string(max) + " (" + why + ")";
}

bool valid_name(const std::string& name) {
  if (name.empty() || name.size() > kDeviceNameMax) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  });
}

void parse_rates(Reader& r, const toml::table& t, const std::string& prefix, StreamRates& rates) {
  r.check_keys(t, prefix, {"raw_imu_hz", "raw_mag_hz", "attitude_hz", "environment_hz", "status_hz"});
  r.get_number(t, prefix, "raw_imu_hz", rates.raw_imu_hz, 0.0, 1000.0, "Hz");
  r.get_number(t, prefix, "raw_mag_hz", rates.raw_mag_hz, 0.0, 200.0, "Hz");
  r.get_number(t, prefix, "attitude_hz", rates.attitude_hz, 0.0, 1000.0, "Hz");
  r.get_number(t, prefix, "environment_hz", rates.environment_hz, 0.0, 128.0, "Hz");
  r.get_number(t, prefix, "status_hz", rates.status_hz, 0.0, 10.0, "Hz");
  if (rates.slowest_period_s() == 0.0) r.error(&t, prefix, "every stream is switched off (all rates are 0)");
}

void parse_nmea_endpoint_node(Reader& r, const toml::node& node, const std::string& key, NmeaEndpoint& out) {
  const auto* s = node.as_string();
  if (s == nullptr) {
    r.error(&node, key, std::string("expected a string \"ADDRESS:PORT\", got ") + Reader::type_name(node));
  } else if (!parse_nmea_endpoint(s->get(), out)) {
    r.error(&node, key,
            "\"" + s->get() + "\" is not ADDRESS:PORT (a numeric IPv4 address or [IPv6], PORT 1-65535)");
  }
}

void parse_nmea(Reader& r, const toml::table& t, const std::string& prefix, const std::string& device_name,
                NmeaConfig& out) {
  out.enabled = true;
  r.check_keys(t, prefix, {"udp", "tcp", "pty", "rate_hz", "talker", "sentences"});
  if (const toml::node* udp = t.get("udp")) {
    if (const auto* list = udp->as_array()) {
      for (std::size_t i = 0; i < list->size(); ++i) {
        NmeaEndpoint e;
        parse_nmea_endpoint_node(r, *list->get(i), prefix + ".udp[" + std::to_string(i) + "]", e);
        if (e.port != 0) out.udp.push_back(e);
      }
      if (list->empty()) r.error(udp, prefix + ".udp", "an empty list (leave the key out for no UDP output)");
    } else {
      NmeaEndpoint e;
      parse_nmea_endpoint_node(r, *udp, prefix + ".udp", e);
      if (e.port != 0) out.udp.push_back(e);
    }
  }
  if (const toml::node* tcp = t.get("tcp")) {
    NmeaEndpoint e;
    parse_nmea_endpoint_node(r, *tcp, prefix + ".tcp", e);
    if (e.port != 0) out.tcp = e;
  }
  if (r.get_string(t, prefix, "pty", out.pty)) {
    if (out.pty.empty() || out.pty.front() != '/') {
      r.error(t.get("pty"), prefix + ".pty", "\"" + out.pty + "\" is not an absolute path");
    }
    for (auto at = out.pty.find("{name}"); at != std::string::npos; at = out.pty.find("{name}", at)) {
      out.pty.replace(at, 6, device_name);
      at += device_name.size();
    }
  }
  r.get_number(t, prefix, "rate_hz", out.rate_hz, 0.1, 50.0, "Hz");
  if (r.get_string(t, prefix, "talker", out.talker)) {
    const bool ok = out.talker.size() == 2 && std::all_of(out.talker.begin(), out.talker.end(), [](char c) {
      return c >= 'A' && c <= 'Z';
    });
    if (!ok) r.error(t.get("talker"), prefix + ".talker", "\"" + out.talker + "\" is not two upper-case letters");
  }
  if (const toml::node* node = t.get("sentences")) {
    const auto* list = node->as_array();
    if (list == nullptr) {
      r.error(node, prefix + ".sentences", std::string("expected a list of names, got ") + Reader::type_name(*node));
    } else {
      out.sentences.clear();
      for (std::size_t i = 0; i < list->size(); ++i) {
        const std::string key = prefix + ".sentences[" + std::to_string(i) + "]";
        const auto* name = list->get(i)->as_string();
        if (name == nullptr || !nmea::sentence_from_name(name->get())) {
          r.error(list->get(i), key, "not one of \"HDG\", \"HDT\", \"XDR\", \"ROT\"");
        } else if (std::find(out.sentences.begin(), out.sentences.end(), name->get()) != out.sentences.end()) {
          r.error(list->get(i), key, "\"" + name->get() + "\" is listed twice");
        } else {
          out.sentences.push_back(name->get());
        }
      }
      if (list->empty()) r.error(node, prefix + ".sentences", "empty (leave [nmea] out for no NMEA output)");
    }
  }
  if (out.udp.empty() && !out.tcp && out.pty.empty() && !t.contains("udp") && !t.contains("tcp") &&
      !t.contains("pty")) {
    r.error(&t, prefix, "no output: give udp, tcp or pty");
  }
}

void parse_device(Reader& r, const toml::table& t, const std::string& prefix, const std::string& hostname,
                  DeviceConfig& dev) {
  r.check_keys(t, prefix,
               {"name", "device_id", "port", "baud", "rates", "estimator", "mounting", "ros2_namespace", "ros2_source",
                "capture", "nmea", "in_run_calibration"});
  if (!r.get_string(t, prefix, "name", dev.name)) {
    if (t.get("name") == nullptr) r.error(&t, prefix + ".name", "missing (every device needs a name)");
  } else if (dev.name.size() > kDeviceNameMax) {
    r.error(t.get("name"), prefix + ".name", too_long(dev.name, kDeviceNameMax, "the bound of DeviceInfo.device_name"));
  } else if (!valid_name(dev.name)) {
    r.error(t.get("name"), prefix + ".name",
            "\"" + dev.name + "\" is not a valid name (1-" + std::to_string(kDeviceNameMax) +
                " of letters, digits, '_', '-', '.')");
  }
  // Without a port the device waits for a device of its name to appear at run time (simulated).
  const bool has_port = r.get_string(t, prefix, "port", dev.port);
  if (!has_port) {
    dev.port.clear();
  } else if (dev.port.size() > kPortMax) {
    r.error(t.get("port"), prefix + ".port", too_long(dev.port, kPortMax, "the bound of DeviceStatus.port"));
  } else if (dev.port.rfind("tcp:", 0) == 0) {
    dev.port_kind = PortKind::kTcp;
    if (!parse_tcp_port(dev.port, dev.tcp_host, dev.tcp_port)) {
      r.error(t.get("port"), prefix + ".port", "\"" + dev.port + "\" is not of the form tcp:HOST:PORT (PORT 1-65535)");
    }
  } else if (dev.port.empty() || dev.port.front() != '/') {
    r.error(t.get("port"), prefix + ".port", "\"" + dev.port + "\" is neither an absolute tty path nor tcp:HOST:PORT");
  }
  std::int64_t baud = dev.baud;
  if (r.get_integer(t, prefix, "baud", baud, 1, 10'000'000)) {
    if (std::find(kBauds.begin(), kBauds.end(), static_cast<std::uint32_t>(baud)) == kBauds.end()) {
      r.error(t.get("baud"), prefix + ".baud",
              std::to_string(baud) + " is not a supported rate (9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600)");
    } else {
      dev.baud = static_cast<std::uint32_t>(baud);
    }
  }
  if (const auto* rates = r.get_table(t, prefix, "rates")) parse_rates(r, *rates, prefix + ".rates", dev.rates);
  std::string estimator;
  if (r.get_string(t, prefix, "estimator", estimator)) {
    if (estimator != "thesis" && estimator != "ahrs" && estimator != "none") {
      r.error(t.get("estimator"), prefix + ".estimator", "\"" + estimator + "\" is not one of thesis, ahrs, none");
    } else {
      dev.estimator = estimator;
    }
  }
  if (const auto* m = r.get_table(t, prefix, "mounting")) {
    const std::string mp = prefix + ".mounting";
    r.check_keys(*m, mp, {"roll_deg", "pitch_deg", "yaw_deg"});
    r.get_number(*m, mp, "roll_deg", dev.mounting.roll_deg, -180.0, 180.0, "deg");
    r.get_number(*m, mp, "pitch_deg", dev.mounting.pitch_deg, -90.0, 90.0, "deg");
    r.get_number(*m, mp, "yaw_deg", dev.mounting.yaw_deg, -180.0, 360.0, "deg");
  }
  if (r.get_string(t, prefix, "ros2_namespace", dev.ros2_namespace) && !dev.ros2_namespace.empty()) {
    std::string why;
    if (dev.ros2_namespace.size() > kRos2NamespaceMax) {
      r.error(t.get("ros2_namespace"), prefix + ".ros2_namespace",
              too_long(dev.ros2_namespace, kRos2NamespaceMax, "the bound of DeviceInfo.ros2_namespace"));
    } else if (auto ns = bridge::ros2::normalize_namespace(dev.ros2_namespace, why)) {
      dev.ros2_namespace = *ns;
    } else {
      r.error(t.get("ros2_namespace"), prefix + ".ros2_namespace",
              "\"" + dev.ros2_namespace + "\" is not a ROS 2 namespace: it " + why);
    }
  }
  std::string ros2_source;
  if (r.get_string(t, prefix, "ros2_source", ros2_source)) {
    if (ros2_source == "host") {
      dev.ros2_source = Ros2Source::kHost;
    } else if (ros2_source == "device") {
      dev.ros2_source = Ros2Source::kDevice;
    } else {
      r.error(t.get("ros2_source"), prefix + ".ros2_source", "\"" + ros2_source + "\" is not one of host, device");
    }
  }
  std::string in_run;
  if (r.get_string(t, prefix, "in_run_calibration", in_run)) {
    bool known = false;
    for (InRunCalibration mode : {InRunCalibration::kOff, InRunCalibration::kHost, InRunCalibration::kDevice}) {
      if (in_run != in_run_calibration_name(mode)) continue;
      dev.in_run_calibration = mode;
      known = true;
    }
    if (!known) {
      r.error(t.get("in_run_calibration"), prefix + ".in_run_calibration",
              "\"" + in_run + "\" is not one of off, host, device");
    }
  }
  r.get_bool(t, prefix, "capture", dev.capture);
  if (const auto* n = r.get_table(t, prefix, "nmea")) parse_nmea(r, *n, prefix + ".nmea", dev.name, dev.nmea);
  if (r.get_string(t, prefix, "device_id", dev.device_id)) {
    if (dev.device_id.empty()) {
      r.error(t.get("device_id"), prefix + ".device_id", "empty (leave it out for \"<hostname>/<name>\")");
    } else if (dev.device_id.size() > kDeviceIdMax) {
      r.error(t.get("device_id"), prefix + ".device_id", too_long(dev.device_id, kDeviceIdMax, "the bound of the DDS key"));
    }
  } else if (!dev.name.empty()) {
    dev.device_id = hostname + "/" + dev.name;
    if (dev.device_id.size() > kDeviceIdMax) {
      r.error(t.get("name"), prefix + ".device_id",
              "the default \"" + dev.device_id + "\" " + too_long(dev.device_id, kDeviceIdMax, "the bound of the DDS key") +
                  "; set a shorter device_id");
    }
  }
}

// [device_defaults] on its own, so its mistakes are reported even when no [[device]] takes them.
void check_device_defaults(Reader& r, const toml::table& root, const std::string& text, const std::string& source_name,
                           const std::string& hostname) {
  const toml::table* defaults = r.get_table(root, "", "device_defaults");
  if (defaults == nullptr) return;
  for (std::string_view key : kPerDeviceOnlyKeys) {
    if (const toml::node* node = defaults->get(key)) r.error(node, "device_defaults." + std::string(key), "not a default (each device has its own)");
  }
  toml::table probe{{"name", "device"}, {"port", "/dev/null"}};
  toml::table fresh = toml::parse(text, source_name);
  take_device_defaults(probe, *fresh["device_defaults"].as_table(), "device");
  DeviceConfig ignored;
  parse_device(r, probe, "device_defaults", hostname, ignored);
}

// A fresh parse of the file's [device_defaults] (toml++ keeps source positions only on moved nodes).
void take_defaults_from(const std::string& text, const std::string& source_name, toml::table& device) {
  toml::table fresh = toml::parse(text, source_name);
  toml::table* defaults = fresh["device_defaults"].as_table();
  if (defaults == nullptr) return;
  const toml::node* name = device.get("name");
  take_device_defaults(device, *defaults, name != nullptr && name->is_string() ? name->as_string()->get() : "");
}

void parse_location(Reader& r, const toml::table& t, LocationConfig& loc) {
  const std::string p = "location";
  r.check_keys(t, p, {"latitude_deg", "longitude_deg", "height_m", "declination_deg"});
  const bool has_lat = t.contains("latitude_deg"), has_lon = t.contains("longitude_deg");
  const bool has_dec = t.contains("declination_deg");
  if (has_dec && (has_lat || has_lon || t.contains("height_m"))) {
    r.error(t.get("declination_deg"), p + ".declination_deg",
            "give either a position (latitude_deg, longitude_deg, height_m) or a declination, not both");
    return;
  }
  if (has_dec) {
    if (r.get_number(t, p, "declination_deg", loc.declination_deg, -180.0, 180.0, "deg")) {
      loc.kind = LocationKind::kDeclination;
    }
    return;
  }
  if (!has_lat && !has_lon) {
    if (t.contains("height_m")) r.error(t.get("height_m"), p + ".height_m", "given without latitude_deg and longitude_deg");
    return;
  }
  // Every problem of the position at once: a value out of range is reported beside a missing one.
  bool ok = has_lat == has_lon;
  if (!ok) r.error(&t, has_lat ? p + ".longitude_deg" : p + ".latitude_deg", "missing (a position needs both latitude_deg and longitude_deg)");
  if (has_lat) ok = r.get_number(t, p, "latitude_deg", loc.latitude_deg, -90.0, 90.0, "deg") && ok;
  if (has_lon) ok = r.get_number(t, p, "longitude_deg", loc.longitude_deg, -180.0, 180.0, "deg") && ok;
  if (t.contains("height_m")) ok = r.get_number(t, p, "height_m", loc.height_m, -1000.0, 850000.0, "m") && ok;
  if (ok) loc.kind = LocationKind::kPosition;
}

}  // namespace

std::string port_identity(const DeviceConfig& d) {
  if (d.port_kind == PortKind::kTcp) {
    std::string host = d.tcp_host;
    std::transform(host.begin(), host.end(), host.begin(), [](unsigned char c) { return std::tolower(c); });
    return "tcp:" + host + ":" + std::to_string(d.tcp_port);
  }
  // The device node a path leads to, through any links (/dev/serial/by-id/...): one tty, one port.
  struct stat st {};
  if (::stat(d.port.c_str(), &st) == 0 && (S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode))) {
    return "rdev:" + std::to_string(major(st.st_rdev)) + ":" + std::to_string(minor(st.st_rdev));
  }
  // Not there (yet): the path with its links resolved as far as they exist and "//", "." removed.
  std::error_code ec;
  const auto canonical = std::filesystem::weakly_canonical(d.port, ec);
  return (ec ? std::filesystem::path(d.port).lexically_normal() : canonical).string();
}

namespace {

void validate_unique(Reader& r, const toml::array* devices, const Config& cfg) {
  std::set<std::string> names, ids, nmea_listeners;
  std::map<std::string, std::string> ports;  // identity → the port as first written
  for (std::size_t i = 0; i < cfg.devices.size(); ++i) {
    const auto& d = cfg.devices[i];
    const toml::node* node = devices != nullptr ? devices->get(i) : nullptr;
    const std::string prefix = "device[" + std::to_string(i) + "]";
    if (!d.name.empty() && !names.insert(d.name).second) r.error(node, prefix + ".name", "\"" + d.name + "\" is used by an earlier device");
    if (!d.device_id.empty() && !ids.insert(d.device_id).second) {
      r.error(node, prefix + ".device_id", "\"" + d.device_id + "\" is used by an earlier device");
    }
    // Two devices cannot listen on one TCP port or own one pty link.
    if (d.nmea.tcp && !nmea_listeners.insert("tcp " + d.nmea.tcp->address + " " + std::to_string(d.nmea.tcp->port)).second) {
      r.error(node, prefix + ".nmea.tcp", "\"" + d.nmea.tcp->text + "\" is used by an earlier device");
    }
    if (!d.nmea.pty.empty() && !nmea_listeners.insert("pty " + d.nmea.pty).second) {
      r.error(node, prefix + ".nmea.pty",
              "\"" + d.nmea.pty + "\" is used by an earlier device (put {name} in the path)");
    }
    if (d.port.empty()) continue;
    const auto [earlier, inserted] = ports.emplace(port_identity(d), d.port);
    if (inserted) continue;
    r.error(node, prefix + ".port",
            "\"" + d.port + "\" is used by an earlier device" +
                (earlier->second == d.port ? std::string() : " (as \"" + earlier->second + "\", the same port)"));
  }
}

}  // namespace

ConfigResult parse_config_text(const std::string& text, const std::string& source_name, const std::string& hostname) {
  ConfigResult result;
  Reader r(source_name);
  toml::table root;
  try {
    root = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    std::ostringstream out;
    out << source_name << ':' << e.source().begin.line << ':' << e.source().begin.column
        << ": (syntax): " << e.description();
    result.errors.push_back(out.str());
    return result;
  }
  Config cfg;
  cfg.source_file = source_name;
  r.check_keys(root, "", {"device", "device_defaults", "dds", "location", "cross_check", "commands", "capture", "logging",
                          "hotplug"});
  check_device_defaults(r, root, text, source_name, hostname);
  const bool has_defaults = root.get("device_defaults") != nullptr && root.get("device_defaults")->is_table();
  if (has_defaults) cfg.defaults_text = text;

  toml::array* devices = nullptr;
  if (toml::node* node = root.get("device")) {
    devices = node->as_array();
    if (devices == nullptr) {
      r.error(node, "device", "expected an array of tables ([[device]])");
    } else {
      for (std::size_t i = 0; i < devices->size(); ++i) {
        const std::string prefix = "device[" + std::to_string(i) + "]";
        auto* t = devices->get(i)->as_table();
        if (t == nullptr) {
          r.error(devices->get(i), prefix, "expected a table");
          continue;
        }
        if (has_defaults) take_defaults_from(text, source_name, *t);
        DeviceConfig dev;
        parse_device(r, *t, prefix, hostname, dev);
        cfg.devices.push_back(std::move(dev));
      }
    }
  }
  if (const auto* dds = r.get_table(root, "", "dds")) {
    r.check_keys(*dds, "dds", {"domain", "profile", "security"});
    std::int64_t domain = 0;
    if (r.get_integer(*dds, "dds", "domain", domain, 0, 232)) cfg.dds.domain = static_cast<std::uint32_t>(domain);
    if (r.get_string(*dds, "dds", "profile", cfg.dds.profile_uri) && cfg.dds.profile_uri.empty()) {
      r.error(dds->get("profile"), "dds.profile", "empty (leave it out to use $CYCLONEDDS_URI)");
    }
    if (r.get_string(*dds, "dds", "security", cfg.dds.security_dir)) {
      if (cfg.dds.security_dir.empty() || cfg.dds.security_dir.front() != '/') {
        r.error(dds->get("security"), "dds.security",
                "\"" + cfg.dds.security_dir + "\" is not an absolute path (a compass-pki identity directory)");
      } else if (dds->get("profile") != nullptr) {
        r.error(dds->get("security"), "dds.security",
                "set together with dds.profile; the identity directory brings its own profile, keep one of them");
      }
    }
  }
  if (const auto* loc = r.get_table(root, "", "location")) parse_location(r, *loc, cfg.location);
  if (const auto* cc = r.get_table(root, "", "cross_check")) {
    r.check_keys(*cc, "cross_check", {"threshold_deg", "hold_s"});
    r.get_number(*cc, "cross_check", "threshold_deg", cfg.cross_check.threshold_deg, 0.1, 180.0, "deg");
    r.get_number(*cc, "cross_check", "hold_s", cfg.cross_check.hold_s, 0.0, 3600.0, "s");
  }
  if (const auto* cmd = r.get_table(root, "", "commands")) {
    r.check_keys(*cmd, "commands", {"enabled", "allow_unauthenticated"});
    r.get_bool(*cmd, "commands", "enabled", cfg.commands_enabled);
    r.get_bool(*cmd, "commands", "allow_unauthenticated", cfg.commands_allow_unauthenticated);
  }
  if (const auto* cap = r.get_table(root, "", "capture")) {
    r.check_keys(*cap, "capture", {"directory"});
    if (r.get_string(*cap, "capture", "directory", cfg.capture_dir) &&
        (cfg.capture_dir.empty() || cfg.capture_dir.front() != '/')) {
      r.error(cap->get("directory"), "capture.directory", "\"" + cfg.capture_dir + "\" is not an absolute path");
    }
  }
  if (const auto* hp = r.get_table(root, "", "hotplug")) {
    r.check_keys(*hp, "hotplug", {"enabled", "directory"});
    r.get_bool(*hp, "hotplug", "enabled", cfg.hotplug.enabled);
    if (r.get_string(*hp, "hotplug", "directory", cfg.hotplug.directory) &&
        (cfg.hotplug.directory.empty() || cfg.hotplug.directory.front() != '/')) {
      r.error(hp->get("directory"), "hotplug.directory", "\"" + cfg.hotplug.directory + "\" is not an absolute path");
    }
  }
  if (const auto* log = r.get_table(root, "", "logging")) {
    r.check_keys(*log, "logging", {"level"});
    if (r.get_string(*log, "logging", "level", cfg.logging.level)) {
      static const std::set<std::string> levels = {"trace", "debug", "info", "warn", "error", "critical", "off"};
      std::string lower = cfg.logging.level;
      std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
      if (levels.count(lower)) {
        cfg.logging.level = lower;
      } else {
        r.error(log->get("level"), "logging.level",
                "\"" + cfg.logging.level + "\" is not one of trace, debug, info, warn, error, critical, off");
      }
    }
  }
  validate_unique(r, devices, cfg);
  const auto waiting = std::stable_partition(cfg.devices.begin(), cfg.devices.end(), [](const DeviceConfig& d) { return !d.port.empty(); });
  cfg.waiting_devices.assign(std::make_move_iterator(waiting), std::make_move_iterator(cfg.devices.end()));
  cfg.devices.erase(waiting, cfg.devices.end());
  result.errors = std::move(r.errors());
  if (result.errors.empty()) result.config = std::move(cfg);
  return result;
}

std::optional<DeviceConfig> appearing_device(const Config& cfg, const std::string& name, const std::string& port,
                                             const std::string& hostname, std::vector<std::string>& errors) {
  for (const DeviceConfig& d : cfg.waiting_devices) {
    if (d.name != name) continue;
    DeviceConfig dev = d;
    dev.port = port;
    dev.port_kind = PortKind::kTty;
    if (port.rfind("tcp:", 0) == 0 && parse_tcp_port(port, dev.tcp_host, dev.tcp_port)) dev.port_kind = PortKind::kTcp;
    return dev;
  }
  Reader r(cfg.source_file.empty() ? "(no configuration file)" : cfg.source_file);
  toml::table t{{"name", name}, {"port", port}};
  if (!cfg.defaults_text.empty()) {
    try {
      take_defaults_from(cfg.defaults_text, cfg.source_file, t);
    } catch (const toml::parse_error&) {
      // parsed once already when the configuration was loaded; cannot fail now
    }
  }
  DeviceConfig dev;
  parse_device(r, t, "device_defaults (for " + name + ")", hostname, dev);
  if (!r.errors().empty()) {
    errors = std::move(r.errors());
    return std::nullopt;
  }
  return dev;
}

ConfigResult load_config_file(const std::string& path, const std::string& hostname) {
  ConfigResult result;
  auto refuse = [&](const std::string& problem) {
    result.errors.push_back(path + ": (file): " + problem);
    return result;
  };
  // Checked on the open descriptor, so what is read is what was checked: a FIFO or /dev/zero
  // would otherwise be read until memory runs out.
  std::FILE* f = std::fopen(path.c_str(), "rbe");
  if (f == nullptr) return refuse(std::string("cannot be read: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fileno(f), &st) != 0 || !S_ISREG(st.st_mode)) {
    std::fclose(f);
    return refuse("not a regular file");
  }
  if (st.st_size > static_cast<off_t>(kMaxConfigBytes)) {
    std::fclose(f);
    return refuse(std::to_string(st.st_size) + " bytes; a configuration is at most " + std::to_string(kMaxConfigBytes) +
                  " bytes (1 MiB)");
  }
  std::string text(kMaxConfigBytes + 1, '\0');
  const std::size_t n = std::fread(text.data(), 1, text.size(), f);
  std::fclose(f);
  if (n > kMaxConfigBytes) return refuse("grew past " + std::to_string(kMaxConfigBytes) + " bytes while being read");
  text.resize(n);
  return parse_config_text(text, path, hostname);
}

}  // namespace compass::service
