// TOML → Config with every problem collected (not just the first), each naming file, key and reason.
#include "service/config.hpp"

#include "bridge/ros2_names.hpp"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <toml++/toml.h>

namespace compass::service {

double StreamRates::slowest_period_s() const {
  double slowest = 0.0;
  for (double hz : {raw_imu_hz, raw_mag_hz, attitude_hz, environment_hz, status_hz}) {
    if (hz > 0.0) slowest = std::max(slowest, 1.0 / hz);
  }
  return slowest;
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

namespace {

constexpr std::array<std::uint32_t, 8> kBauds = {9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600};

// Collects errors and reads typed values, reporting the key path and the source position.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  void error(const toml::node* node, const std::string& key, const std::string& problem) {
    std::ostringstream out;
    out << file_;
    if (node != nullptr && node->source().begin.line != 0) {
      out << ':' << node->source().begin.line << ':' << node->source().begin.column;
    }
    out << ": " << key << ": " << problem;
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
};

bool valid_name(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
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

void parse_device(Reader& r, const toml::table& t, const std::string& prefix, const std::string& hostname,
                  DeviceConfig& dev) {
  r.check_keys(t, prefix,
               {"name", "device_id", "port", "baud", "rates", "estimator", "mounting", "ros2_namespace", "capture"});
  if (!r.get_string(t, prefix, "name", dev.name)) {
    if (t.get("name") == nullptr) r.error(&t, prefix + ".name", "missing (every device needs a name)");
  } else if (!valid_name(dev.name)) {
    r.error(t.get("name"), prefix + ".name",
            "\"" + dev.name + "\" is not a valid name (1-64 of letters, digits, '_', '-', '.')");
  }
  if (!r.get_string(t, prefix, "port", dev.port)) {
    if (t.get("port") == nullptr) r.error(&t, prefix + ".port", "missing (a tty path, /dev/serial/by-id/..., or tcp:HOST:PORT)");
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
    if (auto ns = bridge::ros2::normalize_namespace(dev.ros2_namespace, why)) {
      dev.ros2_namespace = *ns;
    } else {
      r.error(t.get("ros2_namespace"), prefix + ".ros2_namespace",
              "\"" + dev.ros2_namespace + "\" is not a ROS 2 namespace: it " + why);
    }
  }
  r.get_bool(t, prefix, "capture", dev.capture);
  if (r.get_string(t, prefix, "device_id", dev.device_id)) {
    if (dev.device_id.empty() || dev.device_id.size() > 128) {
      r.error(t.get("device_id"), prefix + ".device_id", "must be 1-128 characters");
    }
  } else if (!dev.name.empty()) {
    dev.device_id = hostname + "/" + dev.name;
  }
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
  if (has_lat != has_lon) {
    r.error(&t, has_lat ? p + ".longitude_deg" : p + ".latitude_deg", "missing (a position needs both latitude_deg and longitude_deg)");
    return;
  }
  if (!has_lat) {
    if (t.contains("height_m")) r.error(t.get("height_m"), p + ".height_m", "given without latitude_deg and longitude_deg");
    return;
  }
  bool ok = r.get_number(t, p, "latitude_deg", loc.latitude_deg, -90.0, 90.0, "deg");
  ok = r.get_number(t, p, "longitude_deg", loc.longitude_deg, -180.0, 360.0, "deg") && ok;
  if (t.contains("height_m")) ok = r.get_number(t, p, "height_m", loc.height_m, -1000.0, 850000.0, "m") && ok;
  if (ok) loc.kind = LocationKind::kPosition;
}

void validate_unique(Reader& r, const toml::array* devices, const Config& cfg) {
  std::set<std::string> names, ids, ports;
  for (std::size_t i = 0; i < cfg.devices.size(); ++i) {
    const auto& d = cfg.devices[i];
    const toml::node* node = devices != nullptr ? devices->get(i) : nullptr;
    const std::string prefix = "device[" + std::to_string(i) + "]";
    if (!d.name.empty() && !names.insert(d.name).second) r.error(node, prefix + ".name", "\"" + d.name + "\" is used by an earlier device");
    if (!d.device_id.empty() && !ids.insert(d.device_id).second) {
      r.error(node, prefix + ".device_id", "\"" + d.device_id + "\" is used by an earlier device");
    }
    if (!d.port.empty() && !ports.insert(d.port).second) r.error(node, prefix + ".port", "\"" + d.port + "\" is used by an earlier device");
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
  r.check_keys(root, "", {"device", "dds", "location", "cross_check", "commands", "capture", "logging", "hotplug"});

  const toml::array* devices = nullptr;
  if (const toml::node* node = root.get("device")) {
    devices = node->as_array();
    if (devices == nullptr) {
      r.error(node, "device", "expected an array of tables ([[device]])");
    } else {
      for (std::size_t i = 0; i < devices->size(); ++i) {
        const std::string prefix = "device[" + std::to_string(i) + "]";
        const auto* t = devices->get(i)->as_table();
        if (t == nullptr) {
          r.error(devices->get(i), prefix, "expected a table");
          continue;
        }
        DeviceConfig dev;
        parse_device(r, *t, prefix, hostname, dev);
        cfg.devices.push_back(std::move(dev));
      }
    }
  }
  if (const auto* dds = r.get_table(root, "", "dds")) {
    r.check_keys(*dds, "dds", {"domain", "profile"});
    std::int64_t domain = 0;
    if (r.get_integer(*dds, "dds", "domain", domain, 0, 232)) cfg.dds.domain = static_cast<std::uint32_t>(domain);
    if (r.get_string(*dds, "dds", "profile", cfg.dds.profile_uri) && cfg.dds.profile_uri.empty()) {
      r.error(dds->get("profile"), "dds.profile", "empty (leave it out to use $CYCLONEDDS_URI)");
    }
  }
  if (const auto* loc = r.get_table(root, "", "location")) parse_location(r, *loc, cfg.location);
  if (const auto* cc = r.get_table(root, "", "cross_check")) {
    r.check_keys(*cc, "cross_check", {"threshold_deg", "hold_s"});
    r.get_number(*cc, "cross_check", "threshold_deg", cfg.cross_check.threshold_deg, 0.1, 180.0, "deg");
    r.get_number(*cc, "cross_check", "hold_s", cfg.cross_check.hold_s, 0.0, 3600.0, "s");
  }
  if (const auto* cmd = r.get_table(root, "", "commands")) {
    r.check_keys(*cmd, "commands", {"enabled"});
    r.get_bool(*cmd, "commands", "enabled", cfg.commands_enabled);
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
      if (!levels.count(cfg.logging.level)) {
        r.error(log->get("level"), "logging.level",
                "\"" + cfg.logging.level + "\" is not one of trace, debug, info, warn, error, critical, off");
      }
    }
  }
  validate_unique(r, devices, cfg);
  result.errors = std::move(r.errors());
  if (result.errors.empty()) result.config = std::move(cfg);
  return result;
}

ConfigResult load_config_file(const std::string& path, const std::string& hostname) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    ConfigResult result;
    result.errors.push_back(path + ": (file): cannot be read");
    return result;
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parse_config_text(text.str(), path, hostname);
}

}  // namespace compass::service
