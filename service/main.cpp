// compassd: the command line. Exit codes: 0 clean stop (or a valid --check-config), 1 runtime
// failure (DDS, simulator), 2 configuration errors (each printed with file, key and problem) and
// an unknown --log-level.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <boost/asio/io_context.hpp>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "service/config.hpp"
#include "service/daemon.hpp"
#include "service/dds_log_sink.hpp"
#include "service/dds_profile_check.hpp"
#include "service/logging.hpp"
#include "service/simulation.hpp"
#include "compass/version.hpp"

namespace fs = std::filesystem;
using namespace compass::service;

namespace {
fs::path exe_dir() {
  std::error_code ec;
  const auto p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path(".") : p.parent_path();
}

// The loopback profile from deploy/: next to a build tree, installed, or in the source tree built from.
std::string find_loopback_profile() {
  const fs::path candidates[] = {exe_dir() / "../../deploy/cyclonedds/loopback.xml",
                                 exe_dir() / "../share/compassd/cyclonedds/loopback.xml",
                                 "/usr/share/compassd/cyclonedds/loopback.xml",
                                 fs::path(COMPASS_SOURCE_DIR) / "deploy/cyclonedds/loopback.xml"};
  for (const auto& c : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(c, ec)) return "file://" + fs::weakly_canonical(c).string();
  }
  return {};
}

// compass-sim: beside compassd in a build tree (build/bin), in ../bin when installed (compassd in
// PREFIX/sbin, compass-sim in PREFIX/bin), else the one in /usr/bin.
std::string find_sim() {
  const fs::path candidates[] = {exe_dir() / "compass-sim", exe_dir() / "../bin/compass-sim", "/usr/bin/compass-sim"};
  for (const auto& c : candidates) {
    if (access(c.c_str(), X_OK) == 0) return fs::weakly_canonical(c).string();
  }
  return candidates[0].string();  // the error then names where it was looked for first
}

// With --simulate N, a [[device]] named like one of the simulated devices (sim0..simN-1) gives that
// device its settings; its own port, if it has one, is not opened.
void claim_simulated_devices(Config& config, unsigned simulate) {
  auto simulated = [simulate](const DeviceConfig& d) {
    for (unsigned i = 0; i < simulate; ++i) {
      if (d.name == "sim" + std::to_string(i)) return true;
    }
    return false;
  };
  for (auto it = config.devices.begin(); it != config.devices.end();) {
    if (!simulated(*it)) {
      ++it;
      continue;
    }
    spdlog::info("device {}: simulated; its settings come from the configuration, its port {} is not opened", it->name,
                 it->port);
    config.waiting_devices.push_back(std::move(*it));
    it = config.devices.erase(it);
  }
}

int print_errors(const ConfigResult& r) {
  for (const auto& e : r.errors) std::cerr << e << '\n';
  std::cerr << r.errors.size() << " error(s); compassd does not start with this configuration\n";
  return 2;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"compassd: serial links of 9-axis compasses republished over Cyclone DDS"};
  app.name("compassd");
  app.set_version_flag("--version", std::string("compassd ") + compass::kVersion);
  std::string config_path, check_path, log_level, sim_path, hostname, capture_dir;
  unsigned simulate = 0;
  std::vector<std::string> sim_args;
  bool commands = false, capture = false;
  app.add_option("--config", config_path, "configuration file (TOML)");
  app.add_option("--check-config", check_path, "validate a configuration file and exit (0 valid, 2 errors)");
  app.add_option("--simulate", simulate, "start compass-sim with N simulated compasses on ptys")->check(CLI::Range(1u, 256u));
  app.add_option("--sim-arg", sim_args, "extra argument for compass-sim (repeatable), e.g. --sim-arg=--ber=1e-5");
  app.add_option("--sim-path", sim_path, "the compass-sim executable (default: beside compassd, else ../bin/compass-sim)");
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error|critical|off, any case (overrides the file)");
  app.add_option("--hostname", hostname, "host name used in default device ids (default: this machine's)");
  app.add_flag("--commands", commands, "accept commands from DDS (overrides [commands] enabled)");
  app.add_flag("--capture", capture, "capture every simulated device's raw stream");
  app.add_option("--capture-dir", capture_dir, "directory for capture files (overrides [capture] directory)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 64;
  }
  if (hostname.empty()) hostname = local_hostname();
  std::optional<spdlog::level::level_enum> cli_level;
  if (!log_level.empty() && !(cli_level = parse_log_level(log_level))) {
    std::cerr << "compassd: --log-level \"" << log_level << "\" is not one of " << kLogLevelNames << "\n";
    return 2;
  }

  if (!check_path.empty()) {
    const ConfigResult r = load_config_file(check_path, hostname);
    if (!r.config) return print_errors(r);
    std::cout << check_path << ": ok, " << r.config->devices.size() << " device(s)";
    if (!r.config->waiting_devices.empty()) {
      std::cout << ", " << r.config->waiting_devices.size() << " without a port (settings for a simulated device of that name)";
    }
    std::cout << '\n';
    return 0;
  }

  Config config;
  if (!config_path.empty()) {
    ConfigResult r = load_config_file(config_path, hostname);
    if (!r.config) return print_errors(r);
    config = std::move(*r.config);
  }
  if (commands) config.commands_enabled = true;
  if (!capture_dir.empty()) config.capture_dir = capture_dir;

  install_logger();
  spdlog::set_level(cli_level.value_or(parse_log_level(config.logging.level).value_or(spdlog::level::info)));

  if (simulate > 0) claim_simulated_devices(config, simulate);
  for (const auto& d : config.waiting_devices) {
    bool simulated = false;
    for (unsigned i = 0; i < simulate; ++i) simulated = simulated || d.name == "sim" + std::to_string(i);
    if (!simulated) spdlog::warn("device {} has no port: it is not opened (it waits for a simulated device of that name)", d.name);
  }

  install_dds_log_sink();
  DaemonOptions opts;
  opts.config_path = config_path;
  opts.hostname = hostname;
  const bool own_profile = !config.dds.profile_uri.empty() || !config.dds.security_dir.empty();
  if (!own_profile) {
    // Like gpsd: without being told otherwise, serve this machine only. Cyclone's built-in default
    // would use every interface with multicast discovery.
    const char* env = std::getenv("CYCLONEDDS_URI");
    if (env != nullptr && *env != '\0') {
      opts.cyclone_uri = env;
    } else {
      opts.cyclone_uri = find_loopback_profile();
      if (opts.cyclone_uri.empty()) opts.cyclone_uri = inline_loopback_profile();
      setenv("CYCLONEDDS_URI", opts.cyclone_uri.c_str(), 1);
      spdlog::info("DDS on loopback only (no [dds] profile or security and no $CYCLONEDDS_URI): to serve the LAN, "
                   "set [dds] security = \"/etc/compassd/pki/NAME\" (an identity made with compass-pki), or "
                   "[dds] profile = \"file:///usr/share/compassd/cyclonedds/lan.xml\" for an unsecured LAN");
    }
    spdlog::info("DDS profile {}", opts.cyclone_uri);
  }

  boost::asio::io_context io;
  Daemon daemon(io, config, opts);
  if (!daemon.start()) return 1;
  if (config.devices.empty() && simulate == 0) {
    spdlog::warn("no devices configured: add a [[device]] with a port to {} and reload (SIGHUP), or run compassd "
                 "--simulate N; compassd keeps running and takes devices from a reload",
                 config_path.empty() ? "a configuration file given with --config" : config_path);
  }

  std::unique_ptr<Simulation> sim;
  if (simulate > 0) {
    SimulationSettings ss;
    ss.sim_path = sim_path.empty() ? find_sim() : sim_path;
    ss.devices = simulate;
    ss.extra_args = sim_args;
    ss.hostname = hostname;
    sim = std::make_unique<Simulation>(
        io, ss,
        [&](const DeviceConfig& announced) {
          std::vector<std::string> errors;
          auto d = appearing_device(config, announced.name, announced.port, hostname, errors);
          if (!d) {
            for (const auto& e : errors) spdlog::error("{}", e);
            spdlog::error("device {}: not started ([device_defaults] give it no valid settings)", announced.name);
            return;
          }
          d->capture = d->capture || capture;
          daemon.add_extra_device(*d);
        },
        [](int) {});  // Simulation logs the exit and restarts the child; the sessions show the outage
    std::string error;
    if (!sim->start(error)) {
      spdlog::critical("--simulate: {}", error);
      return 1;
    }
  }
  io.run();
  daemon.stop();
  if (sim) sim->stop();
  return 0;
}
