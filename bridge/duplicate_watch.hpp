// Notices another daemon publishing one of our device_ids: device_id must be unique on the LAN,
// and two daemons writing the same instance would interleave two compasses' samples. Reads
// compass/device_info (whose `publisher` names the writing daemon) and reports device_ids of ours
// that another publisher also claimed. A claim ends when the other daemon leaves (its DeviceInfo
// writer is no longer matched: a clean stop, the device removed, its participant's lease expired)
// or, with a finite `claim_lifetime`, when no DeviceInfo renewed it for that long (DeviceInfo
// comes every 5 s). Reporting is the caller's job (log once, set DeviceStatus.duplicate_device_id);
// nothing is merged. Bounded: only our own device_ids are tracked, and a few publishers each.
#pragma once

#include "bridge/bridge_domain.hpp"
#include "bridge/dds/reader.hpp"

#include <chrono>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace compass::bridge {

struct DuplicateClaim {
  std::string device_id;
  std::string other_publisher;  // "<hostname>:<pid>"
  std::string other_port;
};

class DuplicateIdWatch {
 public:
  static constexpr std::size_t kMaxPublishersPerDevice = 16;  // beyond: the oldest claim is forgotten

  // With its own reader on compass/device_info (poll() takes from it).
  DuplicateIdWatch(const BridgeDomain& domain, std::string own_publisher,
                   std::chrono::nanoseconds claim_lifetime = std::chrono::seconds(15));
  // Fed by the caller's reader (observe(), forget_unmatched()).
  explicit DuplicateIdWatch(std::string own_publisher,
                            std::chrono::nanoseconds claim_lifetime = std::chrono::nanoseconds::max());

  // The device_ids this daemon publishes (others' duplicates among themselves are not our business).
  void set_own_devices(std::set<std::string> device_ids);

  // One DeviceInfo sample with valid data, written by `writer` (the sample info's
  // publication_handle). Returns the claim when it is new (first seen, or seen again after it ended).
  std::optional<DuplicateClaim> observe(const compass_msg_DeviceInfo& info, dds_instance_handle_t writer,
                                        int64_t now_ns);
  // Ends the claims whose writer `reader` no longer matches: the other daemon has left.
  void forget_unmatched(dds_entity_t reader);
  // Takes pending DeviceInfo samples from the own reader. Returns claims that are new since the last poll.
  std::vector<DuplicateClaim> poll(int64_t now_ns);
  // Is device_id currently claimed by another publisher?
  bool claimed_elsewhere(const std::string& device_id, int64_t now_ns) const;

  dds_entity_t reader_handle() const { return reader_ ? reader_->handle() : 0; }  // for an AsioReaderListener

 private:
  struct Claim {
    std::string port;
    int64_t last_seen_ns;
    dds_instance_handle_t writer;
  };
  bool live(const Claim& c, int64_t now_ns) const;

  std::string own_publisher_;
  std::chrono::nanoseconds lifetime_;
  std::set<std::string> own_;
  std::unique_ptr<dds::Reader<compass_msg_DeviceInfo>> reader_;
  std::map<std::string, std::map<std::string, Claim>> claims_;  // device_id -> publisher -> claim
};

}  // namespace compass::bridge
