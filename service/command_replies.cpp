// Replies with a bounded instance set.
#include "service/command_replies.hpp"

#include "bridge/qos_profiles.hpp"

namespace compass::service {

namespace {
// Never blocks: replies are written on the daemon's one thread, and a reader that does not
// acknowledge (or a flood of requests whose replies fill the history) must not stall the links.
// A reply that does not fit is dropped and counted by the writer.
dds::Qos reply_qos() {
  dds::Qos q = bridge::qos_profiles::command_writer();
  q.reliable(std::chrono::nanoseconds(0));
  return q;
}
}  // namespace

CommandReplies::CommandReplies(const bridge::BridgeDomain& domain, std::size_t capacity)
    : writer_(domain.participant(), domain.command_reply(), reply_qos()),
      instances_(capacity, [this](const std::string&, compass_msg_CommandReply& key_sample) {
        (void)writer_.unregister_instance(key_sample);
      }) {}

dds_return_t CommandReplies::write(const compass_msg_CommandReply& reply) {
  std::string key(reply.device_id);
  key += '\n';
  key += reply.client_id;
  const dds_return_t rc = writer_.write(reply);
  instances_.touch(key) = reply;
  dds_write_flush(writer_.handle());  // a batching domain holds writes until flushed; a reply goes now
  return rc;
}

}  // namespace compass::service
