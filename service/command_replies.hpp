// compassd's writer of compass/command_reply with a bounded set of instances. A reply is keyed by
// (device_id, client_id) and a writer keeps every instance it wrote registered until told
// otherwise, so a sender inventing client ids would grow compassd by one instance per id. This
// writer remembers the newest `capacity` instances and unregisters the oldest beyond (a late
// reader of that client loses nothing: the reply it waited for was delivered long before).
#pragma once

#include <cstdint>
#include <string>

#include "bridge/bridge_domain.hpp"
#include "bridge/dds/writer.hpp"
#include "service/bounded_map.hpp"

namespace compass::service {

class CommandReplies {
 public:
  CommandReplies(const bridge::BridgeDomain& domain, std::size_t capacity = 256);
  dds_return_t write(const compass_msg_CommandReply& reply);
  std::uint64_t unregistered() const { return instances_.evicted(); }
  std::size_t instances() const { return instances_.size(); }

 private:
  dds::Writer<compass_msg_CommandReply> writer_;
  BoundedMap<std::string, compass_msg_CommandReply> instances_;  // key -> a sample with that key
};

}  // namespace compass::service
