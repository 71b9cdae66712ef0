#include "sim_options.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <string_view>

#include "compass/version.hpp"
#include "sim/scenario.hpp"

namespace compass::sim_cli {

namespace {
bool to_double(std::string_view s, double& v) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(v);
}

// A finite number in [lo, hi] (CLI::Range alone lets "nan" through).
CLI::Validator finite_in(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        double v = 0;
        if (!to_double(s, v) || v < lo || v > hi) {
          return "'" + s + "' is not a number in [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "]";
        }
        return {};
      },
      "NUMBER in [" + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "]");
}

bool parse_link(const std::string& v, Options& o, std::string& error) {
  if (v == "pty") {
    o.link = LinkKind::kPty;
  } else if (v == "stdout") {
    o.link = LinkKind::kStdout;
  } else if (v.rfind("tcp:", 0) == 0) {
    const std::string_view p = std::string_view(v).substr(4);
    unsigned port = 0;
    const auto r = std::from_chars(p.data(), p.data() + p.size(), port);
    if (r.ec != std::errc() || r.ptr != p.data() + p.size() || port == 0 || port > 65535) {
      error = "--link tcp:PORT: PORT must be 1..65535";
      return false;
    }
    o.link = LinkKind::kTcp;
    o.tcp_port = static_cast<std::uint16_t>(port);
  } else {
    error = "--link: pty, stdout or tcp:PORT, not '" + v + "'";
    return false;
  }
  return true;
}

constexpr const char* kFooter =
    "--link pty prints one JSON line per device ({\"device\",\"pty\",\"link\"}), again each time it comes back\n"
    "after a replug or an --unplug; --link stdout writes the protocol bytes of one device to stdout;\n"
    "--link tcp:PORT serves device i on 127.0.0.1:PORT+i.\n"
    "stderr: one JSON line per device with its drawn sensor errors at start, one with counters at exit.\n"
    "Exit status: 0 after the run, 2 when a link or file cannot be opened, 64 for a usage error.";
}  // namespace

bool parse_unplug(const std::string& spec, int devices, UnplugWindow& out, std::string& error) {
  const auto c1 = spec.find(':');
  const auto c2 = c1 == std::string::npos ? std::string::npos : spec.find(':', c1 + 1);
  if (c2 == std::string::npos || spec.find(':', c2 + 1) != std::string::npos) {
    error = "--unplug '" + spec + "': DEV:AT_S:FOR_S, e.g. sim0:5:3";
    return false;
  }
  std::string_view dev = std::string_view(spec).substr(0, c1);
  if (dev.rfind("sim", 0) == 0) dev.remove_prefix(3);
  int index = -1;
  const auto r = std::from_chars(dev.data(), dev.data() + dev.size(), index);
  if (dev.empty() || r.ec != std::errc() || r.ptr != dev.data() + dev.size() || index < 0 || index >= devices) {
    error = "--unplug '" + spec + "': no device '" + spec.substr(0, c1) + "' (sim0..sim" + std::to_string(devices - 1) +
            " or 0.." + std::to_string(devices - 1) + ")";
    return false;
  }
  double at = 0, dur = 0;
  if (!to_double(std::string_view(spec).substr(c1 + 1, c2 - c1 - 1), at) || at < 0 || at > 1e7) {
    error = "--unplug '" + spec + "': AT_S is not a number of seconds in [0, 1e7]";
    return false;
  }
  if (!to_double(std::string_view(spec).substr(c2 + 1), dur) || dur <= 0 || dur > 1e7) {
    error = "--unplug '" + spec + "': FOR_S is not a number of seconds in (0, 1e7]";
    return false;
  }
  out = {index, at, dur};
  return true;
}

std::optional<int> parse_options(int argc, char** argv, Options& o) {
  CLI::App app{"compass-sim: N simulated compasses, each the real firmware core over register-level sensor models"};
  app.name("compass-sim");
  app.footer(kFooter);
  app.set_version_flag("--version", std::string("compass-sim ") + kVersion);
  std::string profile = sim::profile_name(o.profile), link = "pty", preset = "moving";
  std::vector<std::string> unplugs;
  double duration_s = -1;
  app.add_option("--devices", o.devices, "devices sim0..simN-1, each with its own seed and sensor errors")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  std::string scenario;
  app.add_option("--profile", profile,
                 "motion: static12|dynamic12|stability60|tempsweep|calibration|random|thermal|fastbreaks|restrandom")
      ->check(CLI::Validator(
          [](std::string& s) -> std::string {
            sim::ProfileId id{};
            return sim::parse_profile(s.c_str(), id) ? std::string() : "unknown profile '" + s + "'";
          },
          "PROFILE"))
      ->capture_default_str();
  app.add_option("--scenario", scenario,
                 "the motion, the magnets/iron and the taps/vibration of a compass-eval scenario (attached_1cm, "
                 "still_iron, tapping, ...: compass-eval scenarios --list); the units, their seeds and "
                 "calibration stay this program's")
      ->check(CLI::Validator(
          [](std::string& s) -> std::string {
            return sim::find_scenario(s.c_str()) ? std::string() : "unknown scenario '" + s + "'";
          },
          "SCENARIO"))
      ->excludes("--profile");
  app.add_option("--seed", o.seed, "same arguments and seed give byte-identical output")->capture_default_str();
  app.add_option("--speed", o.speed, "1 = real time, 0 = as fast as possible")->check(finite_in(0, 1000))->capture_default_str();
  app.add_option("--duration", duration_s, "simulated seconds, then exit (default: until killed)")
      ->check(finite_in(0, 1e7));
  app.add_option("--baud", o.baud, "line rate: the UART drains at B/10 bytes/s")
      ->check(CLI::Range(1200u, 4000000u))
      ->capture_default_str();
  app.add_option("--state-dir", o.state_dir, "keep each device's parameter flash in DIR/simN.flash");
  app.add_option("--link", link, "pty | stdout | tcp:PORT")->capture_default_str();
  app.add_option("--pty-dir", o.pty_dir, "DIR/simN symlinks to the ptys, re-pointed at each replug");
  app.add_option("--truth", o.truth_path, "truth CSV, one row per IMU sample");
  app.add_option("--ber", o.ber, "bit error rate, device to host")->check(finite_in(0, 0.1));
  app.add_option("--drop-rate", o.drop_rate, "probability that a byte is lost")->check(finite_in(0, 1));
  app.add_option("--garbage-rate", o.garbage_rate, "probability per byte of 1..16 random bytes inserted")
      ->check(finite_in(0, 1));
  app.add_option("--unplug-every", o.unplug_every_s, "every S simulated seconds every device is replugged (reboots)")
      ->check(finite_in(0, 1e7));
  app.add_option("--unplug", unplugs,
                 "DEV:AT_S:FOR_S (repeatable): device DEV (sim3 or 3) is unplugged at AT_S for FOR_S simulated "
                 "seconds, then comes back and boots");
  app.add_option("--preset", preset, "sensor settings: moving | thesis")
      ->check(CLI::IsMember({"moving", "thesis"}))
      ->capture_default_str();
  app.add_option("--lat", o.environment.latitude_deg, "latitude, degrees")->check(finite_in(-90, 90));
  app.add_option("--lon", o.environment.longitude_deg, "longitude, degrees")->check(finite_in(-180, 360));
  app.add_option("--alt", o.environment.altitude_m, "altitude, metres")->check(finite_in(-500, 9000));
  app.add_option("--year", o.environment.decimal_year, "decimal year for WMM2025")->check(finite_in(2025, 2030));
  app.add_flag("--ideal", o.ideal_sensors, "no sensor errors or noise");
  app.add_flag("--load-generator", o.load_generator,
               "every link replays the recorded stream of one simulated compass: a cheap load for benchmarks");
  app.add_option("--load-write-us", o.load_write_us,
                 "--load-generator: microseconds between a link's writes, each carrying the frames due since the last "
                 "(smaller: frames arrive more as independent compasses send them, at more cost)")
      ->check(CLI::Range(50u, 100000u))
      ->capture_default_str();
  app.add_flag("--commands-from-stdin", o.commands_from_stdin, "--link stdout: feed stdin to the firmware");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 64;
  }
  const auto usage_error = [&](const std::string& message) {
    std::fprintf(stderr, "compass-sim: %s\nRun with --help for more information.\n", message.c_str());
    return 64;
  };
  std::string error;
  sim::parse_profile(profile.c_str(), o.profile);
  if (const sim::Scenario* sc = scenario.empty() ? nullptr : sim::find_scenario(scenario.c_str())) {
    o.profile = sc->profile;
    o.scene = &sc->scene;
    o.shaking = sc->shaking.empty() ? nullptr : &sc->shaking;
  }
  o.preset = preset == "thesis" ? core::device::Preset::kThesis : core::device::Preset::kMoving;
  if (duration_s >= 0) o.duration_s = duration_s;
  if (!parse_link(link, o, error)) return usage_error(error);
  for (const std::string& spec : unplugs) {
    UnplugWindow w;
    if (!parse_unplug(spec, o.devices, w, error)) return usage_error(error);
    o.unplugs.push_back(w);
  }
  std::sort(o.unplugs.begin(), o.unplugs.end(),
            [](const UnplugWindow& a, const UnplugWindow& b) { return a.device != b.device ? a.device < b.device : a.at_s < b.at_s; });
  for (std::size_t i = 1; i < o.unplugs.size(); ++i) {
    const UnplugWindow &a = o.unplugs[i - 1], &b = o.unplugs[i];
    if (a.device == b.device && b.at_s < a.at_s + a.for_s) {
      return usage_error("--unplug: the windows of sim" + std::to_string(a.device) + " overlap");
    }
  }
  if (o.load_generator) {
    if (o.link != LinkKind::kPty) return usage_error("--load-generator serves ptys only (--link pty)");
    if (o.speed != 1.0) return usage_error("--load-generator runs in real time only (--speed 1)");
    if (o.ber > 0 || o.drop_rate > 0 || o.garbage_rate > 0 || o.unplug_every_s > 0 || !o.unplugs.empty() ||
        !o.truth_path.empty() || !o.state_dir.empty()) {
      return usage_error("--load-generator replays one recorded stream: no faults, unplugs, --truth or --state-dir");
    }
  }
  if (o.link == LinkKind::kStdout && o.devices != 1) return usage_error("--link stdout carries exactly one device (--devices 1)");
  if (o.link == LinkKind::kTcp && o.tcp_port + o.devices - 1 > 65535) {
    return usage_error("--link tcp:PORT: PORT + devices - 1 exceeds 65535");
  }
  return std::nullopt;
}

}  // namespace compass::sim_cli
