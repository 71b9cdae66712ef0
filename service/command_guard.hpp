// What compassd checks about a command before it goes near a device, independent of DDS Security:
// the sender's budget (per claimed client_id and per device, so neither one noisy client nor a
// sender inventing client ids can flood a link: a TIME_SYNC flood once made a device drop tens of
// thousands of frames), rate sets that would leave a device silent, and who sent it (the writer's
// GUID and, on a secured domain, the identity its partition proves). Client ids are remembered in
// a bounded map: oldest forgotten, counted.
#pragma once

#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <string>

#include "service/bounded_map.hpp"

namespace compass::service {

struct CommandLimits {
  double per_client_hz = 2.0;      // sustained commands per second per client_id
  double per_client_burst = 10.0;  // commands a client may send at once
  double per_device_hz = 5.0;      // sustained commands per second per device, all clients together
  double per_device_burst = 20.0;
  double refusal_replies_hz = 10.0;      // refusals answered per second per device (beyond: silence)
  double refusal_replies_burst = 20.0;
  std::size_t max_clients = 256;   // client ids remembered (oldest forgotten beyond)
};

class TokenBucket {
 public:
  using Clock = std::chrono::steady_clock;
  TokenBucket() = default;
  TokenBucket(double rate_hz, double burst) : rate_hz_(rate_hz), burst_(burst), tokens_(burst) {}
  bool take(Clock::time_point now);

 private:
  double rate_hz_ = 0.0;
  double burst_ = 0.0;
  double tokens_ = -1.0;  // < 0: full on first use
  Clock::time_point last_{};
};

enum class CommandVerdict { kAccept, kClientOverBudget, kDeviceOverBudget };

struct CommandGuardCounters {
  std::uint64_t accepted = 0;
  std::uint64_t client_over_budget = 0;
  std::uint64_t device_over_budget = 0;
  std::uint64_t clients_forgotten = 0;
  std::uint64_t refusals_unanswered = 0;  // over the reply budget
};

class CommandGuard {
 public:
  using Clock = std::chrono::steady_clock;
  explicit CommandGuard(CommandLimits limits = {});

  // Charges the command to its client and its device.
  CommandVerdict admit(const std::string& client_id, const std::string& device_id, Clock::time_point now = Clock::now());
  // May a refused command to this device be answered? Charged to the device's reply budget.
  bool admit_refusal_reply(const std::string& device_id, Clock::time_point now = Clock::now());
  // Devices come and go; their budget is kept per device_id, bounded like the clients.
  CommandGuardCounters counters() const;
  const CommandLimits& limits() const { return limits_; }

 private:
  CommandLimits limits_;
  BoundedMap<std::string, TokenBucket> clients_;
  BoundedMap<std::string, TokenBucket> devices_;
  BoundedMap<std::string, TokenBucket> refusal_replies_;
  CommandGuardCounters counters_;
};

// Empty when the rates are acceptable; otherwise why not (rates must be 0..655.35 Hz; attitude and
// status may not both be off: the device would send nothing that shows it is alive and well).
std::string rates_refusal(double imu_hz, double mag_hz, double attitude_hz, double environment_hz, double status_hz);

// Who wrote a sample, as far as DDS can tell. Cyclone 0.10's API hands a reader no authenticated
// identity; what it does hand is the matched writer (GUID, participant GUID, QoS). On a secured
// domain an operator may write commands only in its own partition "id.<NAME>" (permissions signed
// by the permissions CA), so that partition is the authenticated name; on a plain domain the
// partition proves nothing and only the GUID is recorded, with the client_id the sender claims.
struct WriterIdentity {
  std::string writer_guid;       // 32 hex digits, empty when the writer is no longer known
  std::string participant_guid;  // 32 hex digits
  std::string partition_name;    // NAME of an "id.NAME" partition, empty when none
};
WriterIdentity writer_identity(dds_entity_t reader, dds_instance_handle_t publication_handle);

// "identity alice (writer 0102...)" when `authenticated` and a partition name is there, otherwise
// "client_id X (claimed; writer 0102...)".
std::string describe_sender(const WriterIdentity& who, const std::string& claimed_client_id, bool authenticated);

}  // namespace compass::service
