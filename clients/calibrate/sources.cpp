#include <algorithm>
#include "sources.hpp"

#include <chrono>
#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <cstring>
#include <thread>

#include "bridge/bridge_domain.hpp"
#include "bridge/command_mapping.hpp"
#include "bridge/dds/writer.hpp"
#include "bridge/enum_names.hpp"
#include "bridge/fusion/calibration_wire.hpp"
#include "bridge/dds/reader.hpp"
#include "bridge/dds/waitset.hpp"
#include "bridge/identity_partition.hpp"
#include "bridge/qos_profiles.hpp"

namespace compass::calibrate {
namespace {

// The DDS domain of --domain, or the Cyclone configuration's when it was not given.
bridge::BridgeDomainSettings domain_settings(const DdsCollectSettings& s) {
  bridge::BridgeDomainSettings ds;
  if (s.domain >= 0) ds.domain_id = dds_domainid_t(s.domain);
  return ds;
}

bool read3(const nlohmann::json& j, const char* key, fusion::Vec3d& out) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_array() || it->size() != 3) return false;
  for (int i = 0; i < 3; ++i) {
    if (!(*it)[std::size_t(i)].is_number()) return false;
    out[i] = (*it)[std::size_t(i)].get<double>();
  }
  return true;
}

bool matches(const std::string& id, const std::string& wanted, const std::string& name) {
  if (wanted.empty() || id == wanted || name == wanted) return true;
  const auto slash = id.rfind('/');
  return slash != std::string::npos && id.substr(slash + 1) == wanted;
}

// Once the wanted device's id is known (DeviceInfo names it), only that id; before, the id or its
// name part. Matching a sample by the resolved name alone would take every device's samples.
bool is_wanted(const std::string& id, const std::string& wanted, const std::string& resolved_id) {
  return resolved_id.empty() ? matches(id, wanted, "") : id == resolved_id;
}

}  // namespace


FileReadResult read_json_lines(const std::string& path, const std::string& device, Collector& out) {
  FileReadResult r;
  std::ifstream in(path);
  if (!in) {
    r.error = "cannot open " + path;
    return r;
  }
  std::string line;
  while (std::getline(in, line)) {
    ++r.lines;
    if (line.empty()) continue;
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
      ++r.bad;
      continue;
    }
    const std::string id = j.value("device_id", std::string());
    if (!matches(id, device, "")) continue;
    const auto t = j.find("device_time_us");
    if (t == j.end() || !t->is_number_unsigned()) {
      ++r.bad;
      continue;
    }
    const std::uint64_t time_us = t->get<std::uint64_t>();
    fusion::Vec3d a{}, g{}, m{};
    if (read3(j, "accel_m_s2", a) && read3(j, "gyro_rad_s", g)) {
      out.add_imu({time_us, a, g});
      ++r.used;
    } else if (read3(j, "field_measured_ut", m)) {
      out.add_mag({time_us, m});
      ++r.used;
    } else if (j.value("topic", std::string()) == "raw_imu" || j.value("topic", std::string()) == "raw_mag") {
      ++r.bad;
    }
  }
  r.ok = true;
  return r;
}

DdsCollectResult collect_over_dds(const DdsCollectSettings& s, Collector& out, const std::atomic<bool>& stop,
                                  const std::function<void(const Progress&)>& progress) {
  DdsCollectResult r;
  bridge::BridgeDomain domain(domain_settings(s));
  namespace qp = bridge::qos_profiles;
  dds::Reader<compass_msg_RawImu> imu(domain.participant(), domain.raw_imu(), qp::telemetry_reader());
  dds::Reader<compass_msg_RawMag> mag(domain.participant(), domain.raw_mag(), qp::telemetry_reader());
  dds::Reader<compass_msg_DeviceInfo> info(domain.participant(), domain.device_info(), qp::state_reader());
  dds::Reader<compass_msg_Calibration> cal(domain.participant(), domain.calibration(), qp::state_reader());
  dds::WaitSet ws(domain.participant());
  ws.attach_reader(imu.handle(), 1);
  ws.attach_reader(mag.handle(), 2);
  ws.attach_reader(info.handle(), 3);
  ws.attach_reader(cal.handle(), 4);
  std::string resolved_id;  // the wanted device's id, once DeviceInfo or a sample named it
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  auto last_progress = start;
  while (!stop.load()) {
    ws.wait(std::chrono::milliseconds(100));
    info.take_each([&](const compass_msg_DeviceInfo& d, const dds_sample_info_t& i) {
      if (i.valid_data && matches(d.device_id, s.device, d.device_name)) {
        r.device_id = d.device_id;
        resolved_id = d.device_id;
      }
    });
    cal.take_each([&](const compass_msg_Calibration& c, const dds_sample_info_t& i) {
      if (!i.valid_data || !is_wanted(c.device_id, s.device, resolved_id)) return;
      protocol::CalibrationModel w{};
      w.calibration_id = c.calibration_id;
      for (int k = 0; k < 3; ++k) {
        w.hard_iron_ut[k] = float(c.hard_iron_ut[k]);
        w.gyro_bias_rad_s[k] = float(c.gyro_bias_rad_s[k]);
        w.acc_bias_m_s2[k] = float(c.accel_bias_m_s2[k]);
        w.acc_scale[k] = float(c.accel_scale[k]);
      }
      for (int k = 0; k < 9; ++k) {
        w.soft_iron[k] = float(c.soft_iron[k]);
        w.acc_misalignment[k] = float(c.accel_misalignment[k]);
        w.gyro_matrix[k] = float(c.gyro_matrix[k]);
      }
      for (int k = 0; k < 3; ++k) {
        w.acc_bias_tempco_m_s2_per_c[k] = float(c.accel_bias_tempco_m_s2_per_c[k]);
        w.gyro_bias_tempco_rad_s_per_c[k] = float(c.gyro_bias_tempco_rad_s_per_c[k]);
      }
      w.reference_temperature_c = float(c.reference_temperature_c);
      for (int k = 0; k < 4; ++k) w.mag_to_imu_wxyz[k] = float(c.mag_to_imu_wxyz[k]);
      const fusion::CalibrationModel m = fusion::from_protocol(w);
      if (fusion::sanity_problems(m).empty()) r.in_use = m;  // used for the "before" estimate only
    });
    imu.take_each([&](const compass_msg_RawImu& x, const dds_sample_info_t& i) {
      if (!i.valid_data || !is_wanted(x.device_id, s.device, resolved_id)) return;
      if (r.device_id.empty()) r.device_id = resolved_id = x.device_id;
      out.add_imu({x.device_time_us, {x.accel_m_s2[0], x.accel_m_s2[1], x.accel_m_s2[2]},
                   {x.gyro_rad_s[0], x.gyro_rad_s[1], x.gyro_rad_s[2]}});
    });
    mag.take_each([&](const compass_msg_RawMag& x, const dds_sample_info_t& i) {
      if (!i.valid_data || !is_wanted(x.device_id, s.device, resolved_id)) return;
      if (r.device_id.empty()) r.device_id = resolved_id = x.device_id;
      out.add_mag({x.device_time_us, {x.field_measured_ut[0], x.field_measured_ut[1], x.field_measured_ut[2]}});
    });
    const auto now = clock::now();
    const double elapsed = std::chrono::duration<double>(now - start).count();
    if (now - last_progress >= std::chrono::seconds(1)) {
      last_progress = now;
      const Progress p = out.progress();
      progress(p);
      if (elapsed >= s.min_s && p.fit_solved && p.coverage >= s.target_coverage) break;
    }
    if (elapsed >= s.max_s) break;
  }
  if (out.mag().empty()) {
    r.error = "no raw_mag samples of device '" + s.device + "' arrived (is compassd running and the device streaming?)";
    return r;
  }
  r.ok = true;
  return r;
}

namespace {

// One command through compassd: write it, wait for the reply to this client and request id.
std::string command(dds::Writer<compass_msg_CommandRequest>& requests, dds::Reader<compass_msg_CommandReply>& replies,
                    compass_msg_CommandRequest& req, double timeout_s) {
  if (requests.write(req) != DDS_RETCODE_OK) return "the request could not be written to DDS";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  std::string result;
  bool done = false;
  while (!done && std::chrono::steady_clock::now() < deadline) {
    replies.take_each([&](const compass_msg_CommandReply& r, const dds_sample_info_t& si) {
      if (!si.valid_data || r.request_id != req.request_id || std::strcmp(r.client_id, req.client_id) != 0) return;
      done = true;
      if (r.result != compass_msg_ACK) {
        result = std::string(bridge::enum_name(r.kind)) + ": " + bridge::enum_name(r.result);
        if (r.result == compass_msg_NACK) result += " (device code " + std::to_string(unsigned{r.device_code}) + ")";
        if (r.message[0] != '\0') result += std::string(" - ") + r.message;
      }
    });
    if (!done) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!done) return std::string(bridge::enum_name(req.kind)) + ": no reply within " + std::to_string(int(timeout_s)) + " s";
  return result;
}

}  // namespace

DevicePresence find_device_over_dds(const DdsCollectSettings& s, double timeout_s) {
  DevicePresence p;
  bridge::BridgeDomain domain(domain_settings(s));
  namespace qp = bridge::qos_profiles;
  dds::Reader<compass_msg_DeviceStatus> status(domain.participant(), domain.device_status(), qp::state_reader());
  dds::Reader<compass_msg_DeviceInfo> info(domain.participant(), domain.device_info(), qp::state_reader());
  std::string resolved_id;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    info.take_each([&](const compass_msg_DeviceInfo& d, const dds_sample_info_t& i) {
      if (i.valid_data && matches(d.device_id, s.device, d.device_name)) resolved_id = d.device_id;
    });
    status.take_each([&](const compass_msg_DeviceStatus& d, const dds_sample_info_t& i) {
      if (!i.valid_data) return;
      if (is_wanted(d.device_id, s.device, resolved_id)) {
        p.found = true;
        p.device_id = d.device_id;
        p.commands_accepted = d.commands_accepted;
      } else if (std::find(p.others.begin(), p.others.end(), d.device_id) == p.others.end()) {
        p.others.emplace_back(d.device_id);
      }
    });
    if (p.found) return p;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return p;
}

std::string apply_over_dds(const DdsCollectSettings& s, const std::string& device_id, const fusion::CalibrationModel& model) {
  try {
    bridge::BridgeDomain domain(domain_settings(s));
    namespace qp = bridge::qos_profiles;
    dds::Reader<compass_msg_CommandReply> replies(domain.participant(), domain.command_reply(), qp::command_reader());
    // On a secured domain: the partition of this program's identity (see identity_partition.hpp).
    compass::dds::Qos command_writer_qos = qp::command_writer();
    compass::bridge::apply_identity_partition(command_writer_qos);
    dds::Writer<compass_msg_CommandRequest> requests(domain.participant(), domain.command_request(), command_writer_qos);
    dds::Reader<compass_msg_Calibration> cal(domain.participant(), domain.calibration(), qp::state_reader());
    dds::Reader<compass_msg_DeviceInfo> info(domain.participant(), domain.device_info(), qp::state_reader());
    const auto match_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (requests.matched_readers() == 0 || replies.matched_writers() == 0) {
      if (std::chrono::steady_clock::now() > match_deadline) return "no compassd answers commands on this DDS domain";
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // volatile topic: let discovery settle

    compass_msg_CommandRequest req{};
    char host[64] = {};
    gethostname(host, sizeof host - 1);
    std::snprintf(req.device_id, sizeof req.device_id, "%s", device_id.c_str());
    // Truncated on purpose if the host name is long: the id only has to be unique per process.
    const std::string client = "compass-calibrate:" + std::string(host) + ":" + std::to_string(getpid());
    std::snprintf(req.client_id, sizeof req.client_id, "%.*s", int(sizeof req.client_id - 1), client.c_str());
    req.request_id = static_cast<std::uint32_t>(std::chrono::steady_clock::now().time_since_epoch().count());
    bridge::set_calibration_request(fusion::to_protocol(model), req);
    if (std::string e = command(requests, replies, req, 5.0); !e.empty()) return e;
    // Stored on the device (SAVE_PARAMS): survives a reboot.
    req.kind = compass_msg_CALIBRATION_STORE;
    ++req.request_id;
    if (std::string e = command(requests, replies, req, 5.0); !e.empty()) return e;

    // The device must report the new id (CALIBRATION or DEVICE_INFO from compassd).
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    std::uint32_t seen = 0;
    while (std::chrono::steady_clock::now() < deadline) {
      cal.take_each([&](const compass_msg_Calibration& c, const dds_sample_info_t& i) {
        if (i.valid_data && device_id == c.device_id) seen = c.calibration_id;
      });
      info.take_each([&](const compass_msg_DeviceInfo& d, const dds_sample_info_t& i) {
        if (i.valid_data && device_id == d.device_id && d.calibration_id == model.id) seen = d.calibration_id;
      });
      if (seen == model.id) return "";
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    char b[160];
    std::snprintf(b, sizeof b, "the device acknowledged but still reports calibration %08x, not %08x", seen, model.id);
    return b;
  } catch (const std::exception& e) {
    return std::string("DDS: ") + e.what();
  }
}

}  // namespace compass::calibrate
