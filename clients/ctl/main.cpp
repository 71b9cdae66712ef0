// compass-ctl: asks compassd (never the device directly) to set rates or the estimator, start or
// store a calibration, reboot, time-sync or re-read a device, and prints the reply compassd got
// from the device; saves a device's calibration model to a JSON file and sends a saved one back
// (checked first, stored on the device, confirmed by the device reporting it).
// Exit: 0 ACK, 1 NACK or refused, 2 no reply within --timeout, 64 usage error.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <optional>
#include <thread>

#include <nlohmann/json.hpp>

#include "bridge/bridge_domain.hpp"
#include "bridge/command_mapping.hpp"
#include "calibration_file.hpp"
#include "bridge/dds/reader.hpp"
#include "bridge/dds/writer.hpp"
#include "bridge/enum_names.hpp"
#include "bridge/fixed_string.hpp"
#include "bridge/identity_partition.hpp"
#include "bridge/qos_profiles.hpp"
#include "compass/version.hpp"
#include "protocol/profiles.hpp"

namespace qp = compass::bridge::qos_profiles;
using namespace std::chrono_literals;

namespace {
const char* device_code_name(unsigned code) {
  static const char* names[] = {"ok", "unknown command", "bad argument", "busy", "not supported", "storage error", "bad magic"};
  return code < std::size(names) ? names[code] : "unknown code";
}

// A device named by its device_id, or by its name (the part after the last '/').
bool names_device(const char* device_id, const std::string& wanted) {
  const std::string id = device_id;
  return id == wanted || (id.size() > wanted.size() && id.compare(id.size() - wanted.size(), wanted.size(), wanted) == 0 &&
                          id[id.size() - wanted.size() - 1] == '/');
}

bool confirm(const std::string& question) {
  if (!isatty(STDIN_FILENO)) {
    std::cerr << "compass-ctl: " << question << " needs an answer: stdin is not a terminal (use --yes)\n";
    return false;
  }
  std::cout << question << " [y/N] " << std::flush;
  std::string answer;
  std::getline(std::cin, answer);
  return answer == "y" || answer == "Y" || answer == "yes";
}

// calibration load: the file, parsed and checked as compassd will check it; false (printed) if unfit.
bool read_calibration_file(const std::string& path, compass_msg_CommandRequest& req, nlohmann::json& file) {
  try {
    std::ifstream in(path);
    file = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    std::cerr << "compass-ctl: " << path << ": not JSON: " << e.what() << "\n";
    return false;
  }
  std::string error;
  if (!compass::ctl::calibration_from_json(file, req, error)) {
    std::cerr << "compass-ctl: " << path << ": " << error << "\n";
    return false;
  }
  if (!compass::bridge::calibration_from_request(req, &error)) {
    std::cerr << "compass-ctl: " << path << ": the model is not fit to send: " << error << "\n";
    return false;
  }
  return true;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"compass-ctl: send a command to a compass through compassd and print the device's reply"};
  app.name("compass-ctl");
  app.set_version_flag("--version", std::string("compass-ctl ") + compass::kVersion);
  app.require_subcommand(1);
  std::string device;
  double timeout_s = 5.0;
  unsigned domain = 0;
  app.add_option("--device,-d", device, "device_id or device name (every command but calibration save/load)");
  app.add_option("--timeout", timeout_s, "seconds to wait for compassd and the reply")->check(CLI::Range(0.1, 600.0));
  app.add_option("--domain", domain, "DDS domain id");

  compass_msg_CommandRequest req{};
  auto* rates = app.add_subcommand("set-rates", "set the stream rates (Hz, 0 = off)");
  // The defaults: the device's own at 230400 baud.
  const compass::protocol::Rates& defaults = compass::protocol::kProfile230400;
  req.imu_rate_hz = defaults.imu_rate_chz / 100.0;
  req.mag_rate_hz = defaults.mag_rate_chz / 100.0;
  req.attitude_rate_hz = defaults.attitude_rate_chz / 100.0;
  req.environment_rate_hz = defaults.environment_rate_chz / 100.0;
  req.status_rate_hz = defaults.status_rate_chz / 100.0;
  rates->add_option("--imu", req.imu_rate_hz, "RAW_IMU Hz")->capture_default_str();
  rates->add_option("--mag", req.mag_rate_hz, "RAW_MAG Hz")->capture_default_str();
  rates->add_option("--attitude", req.attitude_rate_hz, "ATTITUDE Hz")->capture_default_str();
  rates->add_option("--environment", req.environment_rate_hz, "ENVIRONMENT Hz")->capture_default_str();
  rates->add_option("--status", req.status_rate_hz, "STATUS Hz")->capture_default_str();
  auto* est = app.add_subcommand("set-estimator", "select the device's estimator");
  std::string estimator;
  est->add_option("estimator", estimator, "none | thesis | ahrs")->required()->check(CLI::IsMember({"none", "thesis", "ahrs"}));
  auto* cal = app.add_subcommand("calibrate", "calibration on the device");
  cal->require_subcommand(1);
  auto* cal_start = cal->add_subcommand("start", "start collecting (mag: rotate through all orientations)");
  std::string kind = "mag";
  unsigned duration = 0;
  cal_start->add_option("--kind", kind, "mag | gyro | accel")->check(CLI::IsMember({"mag", "gyro", "accel"}));
  cal_start->add_option("--duration", duration, "seconds (0 = device default)");
  auto* cal_store = cal->add_subcommand("store", "save the calibration in use to flash");
  auto* calfile = app.add_subcommand("calibration", "a device's calibration model to and from a JSON file");
  calfile->require_subcommand(1);
  std::string cal_device, cal_path;
  bool yes = false;
  auto* cal_save = calfile->add_subcommand("save", "write the model the device uses (compass/calibration) to FILE");
  cal_save->add_option("DEVICE", cal_device, "device_id or device name")->required();
  cal_save->add_option("FILE", cal_path, "the JSON file to write")->required();
  auto* cal_load = calfile->add_subcommand(
      "load", "check the model in FILE, send it to the device, store it there and wait until the device reports it");
  cal_load->add_option("DEVICE", cal_device, "device_id or device name")->required();
  cal_load->add_option("FILE", cal_path, "a file written by calibration save")->required()->check(CLI::ExistingFile);
  cal_load->add_flag("--yes,-y", yes, "send without asking");
  auto* reboot = app.add_subcommand("reboot", "reboot the device");
  auto* sync = app.add_subcommand("time-sync", "one TIME_SYNC round trip");
  auto* info = app.add_subcommand("get-info", "ask the device for DEVICE_INFO again");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 64;
  }

  if (cal_save->parsed() || cal_load->parsed()) {
    device = cal_device;
  } else if (device.empty()) {
    std::cerr << "compass-ctl: --device is required\nRun with --help for more information.\n";
    return 64;
  }
  if (cal_load->parsed()) {
    nlohmann::json file;
    if (!read_calibration_file(cal_path, req, file)) return 1;
    char summary[256];
    std::snprintf(summary, sizeof summary,
                  "calibration %08x from %s (saved from %s): hard iron %.2f %.2f %.2f uT, fit residual %.3f uT, coverage %.0f %%",
                  req.calibration_id, cal_path.c_str(), file.value("device_id", "?").c_str(), req.hard_iron_ut[0],
                  req.hard_iron_ut[1], req.hard_iron_ut[2], req.fit_residual_ut, 100 * req.coverage);
    std::cout << summary << "\n";
    if (!yes && !confirm("Send it to " + device + " and store it on the device?")) {
      std::cout << "nothing sent\n";
      return 1;
    }
  }
  if (rates->parsed()) req.kind = compass_msg_SET_RATES;
  if (est->parsed()) {
    req.kind = compass_msg_SET_ESTIMATOR;
    using compass::protocol::EstimatorId;
    req.estimator_id = static_cast<std::uint8_t>(estimator == "thesis" ? EstimatorId::kThesis
                                                 : estimator == "ahrs" ? EstimatorId::kAhrs
                                                                       : EstimatorId::kNone);
  }
  if (cal_start->parsed()) {
    req.kind = compass_msg_CALIBRATION_START;
    using compass::protocol::CalibrationKind;
    req.calibration_kind = static_cast<std::uint8_t>(kind == "mag"    ? CalibrationKind::kMagnetometer
                                                     : kind == "gyro" ? CalibrationKind::kGyroBias
                                                                      : CalibrationKind::kAccelerometer);
    req.calibration_duration_s = static_cast<std::uint16_t>(std::min(duration, 65535u));
  }
  if (cal_store->parsed()) req.kind = compass_msg_CALIBRATION_STORE;
  if (reboot->parsed()) req.kind = compass_msg_REBOOT;
  if (sync->parsed()) req.kind = compass_msg_TIME_SYNC;
  if (info->parsed()) req.kind = compass_msg_GET_INFO;

  char host[64] = {};
  gethostname(host, sizeof host - 1);
  compass::bridge::copy_string(req.device_id, device);
  compass::bridge::copy_string(req.client_id, "compass-ctl:" + std::string(host) + ":" + std::to_string(getpid()));
  req.request_id = static_cast<std::uint32_t>(std::chrono::steady_clock::now().time_since_epoch().count());

  try {
    compass::bridge::BridgeDomainSettings ds;
    ds.domain_id = static_cast<dds_domainid_t>(domain);
    compass::bridge::BridgeDomain dom(ds);
    compass::dds::Reader<compass_msg_CommandReply> replies(dom.participant(), dom.command_reply(), qp::command_reader());
    // On a secured domain: the partition of this program's identity (see identity_partition.hpp).
    compass::dds::Qos command_writer_qos = qp::command_writer();
    compass::bridge::apply_identity_partition(command_writer_qos);
    compass::dds::Writer<compass_msg_CommandRequest> requests(dom.participant(), dom.command_request(), command_writer_qos);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    if (cal_save->parsed()) {
      compass::dds::Reader<compass_msg_Calibration> cal(dom.participant(), dom.calibration(), qp::state_reader());
      while (std::chrono::steady_clock::now() < deadline) {
        std::optional<nlohmann::json> found;
        cal.take_each([&](const compass_msg_Calibration& c, const dds_sample_info_t& si) {
          if (si.valid_data && names_device(c.device_id, device)) found = compass::ctl::calibration_to_json(c);
        });
        if (found) {
          std::ofstream out(cal_path);
          out << found->dump(2) << "\n";
          if (!out.flush()) {
            std::cerr << "compass-ctl: cannot write " << cal_path << "\n";
            return 1;
          }
          std::cout << (*found)["device_id"].get<std::string>() << ": calibration " << (*found)["calibration_id"].get<std::string>()
                    << " saved to " << cal_path << "\n";
          return 0;
        }
        std::this_thread::sleep_for(20ms);
      }
      std::cerr << "compass-ctl: no calibration of " << device << " on DDS domain " << domain << " within " << timeout_s
                << " s (is compassd running, and the device connected?)\n";
      return 2;
    }
    while (requests.matched_readers() == 0 || replies.matched_writers() == 0) {
      if (std::chrono::steady_clock::now() > deadline) {
        std::cerr << "compass-ctl: no compassd found on DDS domain " << domain << " within " << timeout_s << " s\n";
        return 2;
      }
      std::this_thread::sleep_for(20ms);
    }
    // One daemon matched; others (and the reply path of this one) may still be matching, and the
    // request topic is volatile: give discovery a moment so the owner of the device hears it.
    std::this_thread::sleep_for(300ms);
    // One request, its reply printed; the exit code.
    const auto exchange = [&](const compass_msg_CommandRequest& r) {
      if (requests.write(r) != DDS_RETCODE_OK) {
        std::cerr << "compass-ctl: the request could not be written\n";
        return 2;
      }
      while (std::chrono::steady_clock::now() < deadline) {
        int exit_code = -1;
        replies.take_each([&](const compass_msg_CommandReply& reply, const dds_sample_info_t& si) {
          if (!si.valid_data || reply.request_id != r.request_id || std::strcmp(reply.client_id, r.client_id) != 0) return;
          std::cout << reply.device_id << ": " << compass::bridge::enum_name(reply.result);
          if (reply.result == compass_msg_NACK) {
            std::cout << " (device code " << unsigned{reply.device_code} << ": " << device_code_name(reply.device_code) << ")";
          }
          if (reply.message[0] != '\0') std::cout << " - " << reply.message;
          std::cout << std::endl;
          exit_code = reply.result == compass_msg_ACK ? 0 : reply.result == compass_msg_TIMEOUT ? 2 : 1;
        });
        if (exit_code >= 0) return exit_code;
        std::this_thread::sleep_for(10ms);
      }
      std::cerr << "compass-ctl: no reply for " << device << " within " << timeout_s
                << " s (unknown device, or its daemon does not answer)\n";
      return 2;
    };
    if (!cal_load->parsed()) return exchange(req);

    // calibration load: the model, then SAVE_PARAMS, then the device must report the model in use.
    compass::dds::Reader<compass_msg_Calibration> cal(dom.participant(), dom.calibration(), qp::state_reader());
    if (const int rc = exchange(req); rc != 0) return rc;
    compass_msg_CommandRequest store = req;
    store.kind = compass_msg_CALIBRATION_STORE;
    ++store.request_id;
    if (const int rc = exchange(store); rc != 0) return rc;
    std::uint32_t reported = 0;
    while (std::chrono::steady_clock::now() < deadline) {
      cal.take_each([&](const compass_msg_Calibration& c, const dds_sample_info_t& si) {
        if (si.valid_data && names_device(c.device_id, device)) reported = c.calibration_id;
      });
      if (reported == req.calibration_id) {
        char line[160];
        std::snprintf(line, sizeof line, "%s: calibration %08x in use and stored on the device", device.c_str(), reported);
        std::cout << line << "\n";
        return 0;
      }
      std::this_thread::sleep_for(20ms);
    }
    char line[160];
    std::snprintf(line, sizeof line, "compass-ctl: the device acknowledged but reports calibration %08x, not %08x", reported,
                  req.calibration_id);
    std::cerr << line << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "compass-ctl: DDS: " << e.what() << "\n";
    if (std::string(e.what()).find("command_request: Not Allowed By Security") != std::string::npos) {
      std::cerr << "compass-ctl: the identity of this profile may not send commands (only an operator may, in its "
                   "partition id.NAME): ask for an operator identity (compass-pki issue DIR NAME --role operator)\n";
    }
    return 2;
  }
}
