// Commands from a browser to a device, through compassd's command topics (never to the device
// directly). Only the kinds an operator needs on a page; each request is checked here (kind,
// numbers in range, the device known and its daemon accepting commands) before it goes on DDS,
// and its outcome comes back exactly once: the daemon's reply, or TIMEOUT.
#pragma once

#include "bridge/bridge_domain.hpp"
#include "bridge/dds/asio_listener.hpp"
#include "bridge/dds/reader.hpp"
#include "bridge/dds/writer.hpp"
#include "clients/web/fleet.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <nlohmann/json.hpp>

#include <functional>
#include <map>
#include <memory>
#include <string>

namespace compass::web {

struct CommandOutcome {
  uint32_t request_id = 0;
  std::string device_id;
  std::string kind;     // IDL CommandKind name
  std::string result;   // IDL CommandResult name, or TIMEOUT when no reply came
  std::string message;  // the daemon's text, or why nothing was sent
};

class Commands {
 public:
  using Done = std::function<void(const CommandOutcome&)>;

  Commands(bridge::BridgeDomain& domain, boost::asio::io_context& io, const Fleet& fleet,
           std::chrono::milliseconds reply_timeout = std::chrono::milliseconds(6000));
  ~Commands();

  // request: {"device":ID,"kind":"SET_RATES",...}; `browser` names the asking browser in the log.
  // Returns an error text when the request is refused before sending (done is then not called).
  std::string send(const nlohmann::json& request, const std::string& browser, Done done);

 private:
  struct Pending {
    CommandOutcome outcome;
    std::string browser;
    SteadyTime deadline;
    Done done;
  };
  void drain_replies();
  void on_timer();
  void finish(Pending& p);

  const Fleet& fleet_;
  std::string client_id_;
  std::chrono::milliseconds reply_timeout_;
  uint32_t next_request_ = 1;
  dds::Reader<compass_msg_CommandReply> replies_;
  dds::Writer<compass_msg_CommandRequest> requests_;
  boost::asio::steady_timer timer_;
  std::map<uint32_t, Pending> pending_;
  std::unique_ptr<dds::AsioReaderListener> listener_;
};

}  // namespace compass::web
