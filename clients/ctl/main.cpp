// compass-ctl: asks compassd (never the device directly) to set rates or the estimator, start or
// store a calibration, reboot, time-sync or re-read a device, and prints the reply compassd got
// from the device. Exit: 0 ACK, 1 NACK or refused, 2 no reply within --timeout, 64 usage error.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <thread>

#include "bridge/bridge_domain.hpp"
#include "bridge/dds/reader.hpp"
#include "bridge/dds/writer.hpp"
#include "bridge/identity_partition.hpp"
#include "bridge/qos_profiles.hpp"

namespace qp = compass::bridge::qos_profiles;
using namespace std::chrono_literals;

namespace {
const char* result_name(compass_msg_CommandResult r) {
  switch (r) {
    case compass_msg_ACK: return "ACK";
    case compass_msg_NACK: return "NACK";
    case compass_msg_TIMEOUT: return "TIMEOUT";
    case compass_msg_COMMANDS_DISABLED: return "COMMANDS_DISABLED";
    case compass_msg_UNKNOWN_DEVICE: return "UNKNOWN_DEVICE";
    case compass_msg_LINK_DOWN: return "LINK_DOWN";
    case compass_msg_INVALID_REQUEST: return "INVALID_REQUEST";
  }
  return "?";
}

const char* device_code_name(unsigned code) {
  static const char* names[] = {"ok", "unknown command", "bad argument", "busy", "not supported", "storage error", "bad magic"};
  return code < std::size(names) ? names[code] : "unknown code";
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"compass-ctl: send a command to a compass through compassd and print the device's reply"};
  app.require_subcommand(1);
  std::string device;
  double timeout_s = 5.0;
  unsigned domain = 0;
  app.add_option("--device,-d", device, "device_id or device name")->required();
  app.add_option("--timeout", timeout_s, "seconds to wait for compassd and the reply")->check(CLI::Range(0.1, 600.0));
  app.add_option("--domain", domain, "DDS domain id");

  compass_msg_CommandRequest req{};
  auto* rates = app.add_subcommand("set-rates", "set the stream rates (Hz, 0 = off)");
  req.imu_rate_hz = 224.2;
  req.mag_rate_hz = 100;
  req.attitude_rate_hz = 100;
  req.environment_rate_hz = 10;
  req.status_rate_hz = 1;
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
  auto* reboot = app.add_subcommand("reboot", "reboot the device");
  auto* sync = app.add_subcommand("time-sync", "one TIME_SYNC round trip");
  auto* info = app.add_subcommand("get-info", "ask the device for DEVICE_INFO again");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 64;
  }

  if (rates->parsed()) req.kind = compass_msg_SET_RATES;
  if (est->parsed()) {
    req.kind = compass_msg_SET_ESTIMATOR;
    req.estimator_id = estimator == "thesis" ? 1 : estimator == "ahrs" ? 2 : 0;
  }
  if (cal_start->parsed()) {
    req.kind = compass_msg_CALIBRATION_START;
    req.calibration_kind = kind == "mag" ? 1 : kind == "gyro" ? 2 : 3;
    req.calibration_duration_s = static_cast<std::uint16_t>(std::min(duration, 65535u));
  }
  if (cal_store->parsed()) req.kind = compass_msg_CALIBRATION_STORE;
  if (reboot->parsed()) req.kind = compass_msg_REBOOT;
  if (sync->parsed()) req.kind = compass_msg_TIME_SYNC;
  if (info->parsed()) req.kind = compass_msg_GET_INFO;

  char host[64] = {};
  gethostname(host, sizeof host - 1);
  auto copy = [](char* dst, std::size_t size, const std::string& src) {
    const std::size_t n = std::min(src.size(), size - 1);
    std::memcpy(dst, src.data(), n);
    dst[n] = '\0';
  };
  copy(req.device_id, sizeof req.device_id, device);
  copy(req.client_id, sizeof req.client_id, "compass-ctl:" + std::string(host) + ":" + std::to_string(getpid()));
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
    if (requests.write(req) != DDS_RETCODE_OK) {
      std::cerr << "compass-ctl: the request could not be written\n";
      return 2;
    }
    while (std::chrono::steady_clock::now() < deadline) {
      int exit_code = -1;
      replies.take_each([&](const compass_msg_CommandReply& r, const dds_sample_info_t& si) {
        if (!si.valid_data || r.request_id != req.request_id || std::strcmp(r.client_id, req.client_id) != 0) return;
        std::cout << r.device_id << ": " << result_name(r.result);
        if (r.result == compass_msg_NACK) std::cout << " (device code " << unsigned{r.device_code} << ": " << device_code_name(r.device_code) << ")";
        if (r.message[0] != '\0') std::cout << " - " << r.message;
        std::cout << std::endl;
        exit_code = r.result == compass_msg_ACK ? 0 : r.result == compass_msg_TIMEOUT ? 2 : 1;
      });
      if (exit_code >= 0) return exit_code;
      std::this_thread::sleep_for(10ms);
    }
    std::cerr << "compass-ctl: no reply for " << device << " within " << timeout_s
              << " s (unknown device, or its daemon does not answer)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "compass-ctl: DDS: " << e.what() << "\n";
    if (std::string(e.what()).find("command_request: Not Allowed By Security") != std::string::npos) {
      std::cerr << "compass-ctl: the identity of this profile may not send commands (only an operator may, in its "
                   "partition id.NAME): ask for an operator identity (compass-pki issue DIR NAME --role operator)\n";
    }
    return 2;
  }
}
