#include "clients/web/commands.hpp"

#include "bridge/enum_names.hpp"
#include "bridge/qos_profiles.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>

namespace compass::web {

namespace qp = bridge::qos_profiles;

namespace {

void copy_string(char* dst, std::size_t size, const std::string& src) {
  const std::size_t n = std::min(src.size(), size - 1);
  std::memcpy(dst, src.data(), n);
  dst[n] = '\0';
}

// A number member of the request, checked against [lo, hi]; false (with why) when absent or out of range.
bool number(const nlohmann::json& r, const char* key, double lo, double hi, double& out, std::string& why) {
  const auto it = r.find(key);
  if (it == r.end() || !it->is_number()) {
    why = std::string(key) + ": expected a number";
    return false;
  }
  out = it->get<double>();
  if (!std::isfinite(out) || out < lo || out > hi) {
    char text[128];
    std::snprintf(text, sizeof text, "%s: %g is outside %g..%g", key, out, lo, hi);
    why = text;
    return false;
  }
  return true;
}

std::string text(const nlohmann::json& r, const char* key) {
  const auto it = r.find(key);
  return it != r.end() && it->is_string() ? it->get<std::string>() : std::string();
}

// Fills req from the browser's request; returns an error text, empty when valid.
std::string parse(const nlohmann::json& r, compass_msg_CommandRequest& req) {
  const std::string kind = text(r, "kind");
  const auto k = bridge::enum_from_name<compass_msg_CommandKind>(kind, compass_msg_SET_CALIBRATION + 1);
  if (!k || *k == compass_msg_SET_CALIBRATION || *k == compass_msg_TIME_SYNC) return "kind: '" + kind + "' is not a command the page sends";
  req.kind = *k;
  std::string why;
  switch (*k) {
    case compass_msg_SET_RATES: {
      // The protocol's ceilings: the IMU runs at most at the chip's 896.8 Hz ODR.
      if (!number(r, "imu_rate_hz", 0, 1000, req.imu_rate_hz, why) || !number(r, "mag_rate_hz", 0, 200, req.mag_rate_hz, why) ||
          !number(r, "attitude_rate_hz", 0, 1000, req.attitude_rate_hz, why) ||
          !number(r, "environment_rate_hz", 0, 100, req.environment_rate_hz, why) ||
          !number(r, "status_rate_hz", 0, 10, req.status_rate_hz, why))
        return why;
      break;
    }
    case compass_msg_SET_ESTIMATOR: {
      const std::string e = text(r, "estimator");
      if (e == "none") req.estimator_id = 0;
      else if (e == "thesis") req.estimator_id = 1;
      else if (e == "ahrs") req.estimator_id = 2;
      else return "estimator: expected none, thesis or ahrs";
      break;
    }
    case compass_msg_CALIBRATION_START: {
      const std::string c = text(r, "calibration");
      if (c == "mag") req.calibration_kind = 1;
      else if (c == "gyro") req.calibration_kind = 2;
      else if (c == "accel") req.calibration_kind = 3;
      else return "calibration: expected mag, gyro or accel";
      double d = 0;
      if (r.contains("duration_s") && !number(r, "duration_s", 0, 600, d, why)) return why;
      req.calibration_duration_s = static_cast<uint16_t>(d);
      break;
    }
    default: break;  // CALIBRATION_STORE, REBOOT, GET_INFO take no arguments
  }
  return {};
}

}  // namespace

Commands::Commands(bridge::BridgeDomain& domain, boost::asio::io_context& io, const Fleet& fleet,
                   std::chrono::milliseconds reply_timeout)
    : fleet_(fleet),
      reply_timeout_(reply_timeout),
      replies_(domain.participant(), domain.command_reply(), qp::command_reader()),
      requests_(domain.participant(), domain.command_request(), qp::command_writer()),
      timer_(io) {
  char host[64] = {};
  gethostname(host, sizeof host - 1);
  client_id_ = "compass-web:" + std::string(host) + ":" + std::to_string(getpid());
  listener_ = std::make_unique<dds::AsioReaderListener>(replies_.handle(), io.get_executor(), [this] { drain_replies(); });
}

Commands::~Commands() { listener_.reset(); }

std::string Commands::send(const nlohmann::json& r, const std::string& browser, Done done) {
  compass_msg_CommandRequest req{};
  const std::string device = text(r, "device");
  if (std::string why = parse(r, req); !why.empty()) return why;
  const DeviceView* v = fleet_.find(device);
  if (!v || !v->status) return "device '" + device + "' is not on the domain";
  if (!v->status->commands_accepted) return "the daemon of '" + device + "' does not accept commands";
  copy_string(req.device_id, sizeof req.device_id, device);
  copy_string(req.client_id, sizeof req.client_id, client_id_);
  req.request_id = next_request_++;
  const dds_return_t rc = requests_.write(req);
  if (rc != DDS_RETCODE_OK) return std::string("the request could not be written: ") + dds_strretcode(rc);

  Pending p;
  p.outcome.request_id = req.request_id;
  p.outcome.device_id = device;
  p.outcome.kind = bridge::enum_name(req.kind);
  p.browser = browser;
  p.deadline = std::chrono::steady_clock::now() + reply_timeout_;
  p.done = std::move(done);
  spdlog::info("command {} #{} to {} from browser {}", p.outcome.kind, req.request_id, device, browser);
  pending_.emplace(req.request_id, std::move(p));
  if (pending_.size() == 1) on_timer();
  return {};
}

void Commands::finish(Pending& p) {
  spdlog::info("command {} #{} to {} from browser {}: {}{}{}", p.outcome.kind, p.outcome.request_id, p.outcome.device_id,
               p.browser, p.outcome.result, p.outcome.message.empty() ? "" : " - ", p.outcome.message);
  if (p.done) p.done(p.outcome);
}

void Commands::drain_replies() {
  replies_.take_each([&](const compass_msg_CommandReply& r, const dds_sample_info_t& info) {
    if (!info.valid_data || std::strcmp(r.client_id, client_id_.c_str()) != 0) return;
    const auto it = pending_.find(r.request_id);
    if (it == pending_.end()) return;  // answered already, or timed out
    it->second.outcome.result = bridge::enum_name(r.result);
    it->second.outcome.message = std::string(r.message, strnlen(r.message, sizeof r.message));
    if (r.result == compass_msg_NACK) it->second.outcome.message += " (device code " + std::to_string(r.device_code) + ")";
    finish(it->second);
    pending_.erase(it);
  });
}

void Commands::on_timer() {
  const auto now = std::chrono::steady_clock::now();
  for (auto it = pending_.begin(); it != pending_.end();) {
    if (it->second.deadline <= now) {
      it->second.outcome.result = "TIMEOUT";
      it->second.outcome.message = "no reply from the device's daemon";
      finish(it->second);
      it = pending_.erase(it);
    } else {
      ++it;
    }
  }
  if (pending_.empty()) return;
  timer_.expires_after(std::chrono::milliseconds(200));
  timer_.async_wait([this](const boost::system::error_code& ec) {
    if (!ec) on_timer();
  });
}

}  // namespace compass::web
