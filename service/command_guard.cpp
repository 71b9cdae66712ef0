// Command budgets, rate-set plausibility and the sender's identity.
#include "service/command_guard.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace compass::service {

bool TokenBucket::take(Clock::time_point now) {
  if (tokens_ < 0.0) {
    tokens_ = burst_;
    last_ = now;
  }
  const double dt_s = std::max(0.0, std::chrono::duration<double>(now - last_).count());
  tokens_ = std::min(burst_, tokens_ + dt_s * rate_hz_);
  last_ = std::max(last_, now);
  if (tokens_ < 1.0) return false;
  tokens_ -= 1.0;
  return true;
}

CommandGuard::CommandGuard(CommandLimits limits)
    : limits_(limits),
      clients_(limits.max_clients, [this](const std::string&, TokenBucket&) { ++counters_.clients_forgotten; }),
      devices_(limits.max_clients), refusal_replies_(limits.max_clients) {}

bool CommandGuard::admit_refusal_reply(const std::string& device_id, Clock::time_point now) {
  bool fresh = false;
  TokenBucket& b = refusal_replies_.touch(device_id, &fresh);
  if (fresh) b = TokenBucket(limits_.refusal_replies_hz, limits_.refusal_replies_burst);
  if (b.take(now)) return true;
  ++counters_.refusals_unanswered;
  return false;
}

CommandVerdict CommandGuard::admit(const std::string& client_id, const std::string& device_id, Clock::time_point now) {
  bool fresh = false;
  TokenBucket& client = clients_.touch(client_id, &fresh);
  if (fresh) client = TokenBucket(limits_.per_client_hz, limits_.per_client_burst);
  TokenBucket& device = devices_.touch(device_id, &fresh);
  if (fresh) device = TokenBucket(limits_.per_device_hz, limits_.per_device_burst);
  // The device budget is charged first: a sender inventing client ids gets a fresh client budget
  // every time, and it is the link that must be protected.
  if (!device.take(now)) {
    ++counters_.device_over_budget;
    return CommandVerdict::kDeviceOverBudget;
  }
  if (!client.take(now)) {
    ++counters_.client_over_budget;
    return CommandVerdict::kClientOverBudget;
  }
  ++counters_.accepted;
  return CommandVerdict::kAccept;
}

CommandGuardCounters CommandGuard::counters() const { return counters_; }

std::string rates_refusal(double imu_hz, double mag_hz, double attitude_hz, double environment_hz, double status_hz) {
  for (double hz : {imu_hz, mag_hz, attitude_hz, environment_hz, status_hz}) {
    if (!std::isfinite(hz) || hz < 0.0 || hz > 655.35) return "rates must be 0..655.35 Hz";
  }
  if (attitude_hz == 0.0 && status_hz == 0.0) {
    return "attitude and status rates may not both be 0: the device would publish nothing that shows it is alive";
  }
  return {};
}

namespace {
std::string hex_guid(const dds_guid_t& g) {
  std::string out;
  char buf[3];
  for (unsigned char b : g.v) {
    std::snprintf(buf, sizeof buf, "%02x", b);
    out += buf;
  }
  return out;
}
}  // namespace

WriterIdentity writer_identity(dds_entity_t reader, dds_instance_handle_t publication_handle) {
  WriterIdentity who;
  dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader, publication_handle);
  if (ep == nullptr) return who;
  who.writer_guid = hex_guid(ep->key);
  who.participant_guid = hex_guid(ep->participant_key);
  uint32_t n = 0;
  char** parts = nullptr;
  if (ep->qos != nullptr && dds_qget_partition(ep->qos, &n, &parts)) {
    for (uint32_t i = 0; i < n; ++i) {
      const std::string p = parts[i];
      if (who.partition_name.empty() && p.rfind("id.", 0) == 0 && p.size() > 3) who.partition_name = p.substr(3);
      dds_free(parts[i]);
    }
    dds_free(parts);
  }
  dds_builtintopic_free_endpoint(ep);
  return who;
}

std::string describe_sender(const WriterIdentity& who, const std::string& claimed_client_id, bool authenticated) {
  const std::string writer = who.writer_guid.empty() ? "writer gone" : "writer " + who.writer_guid;
  if (authenticated && !who.partition_name.empty()) {
    return "identity " + who.partition_name + " (client_id " + claimed_client_id + ", " + writer + ")";
  }
  return "client_id " + claimed_client_id + " (claimed, unauthenticated; " + writer + ")";
}

}  // namespace compass::service
