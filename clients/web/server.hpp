// The HTTP and WebSocket side of compass-web, all on one Asio loop (the one Fleet posts into):
// the page's files, /metrics, /api/devices, /api/server and one WebSocket (/ws) per browser that
// gets a tick of the whole fleet at the display rate and the decimated series of the device it
// watches. Every browser has a bounded queue: one that falls behind is dropped and counted, never
// slowing DDS or the other browsers. A malformed request or frame closes that connection only.
#pragma once

#include "clients/web/commands.hpp"
#include "clients/web/fleet.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>

#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <string>

namespace compass::web {

struct ServerSettings {
  boost::asio::ip::tcp::endpoint listen{boost::asio::ip::make_address("127.0.0.1"), 8080};
  bool commands = false;            // the page may send commands (main checks loopback or token)
  std::string token;                // required in every command when not empty
  double display_rate_hz = 20;      // ticks per second sent to each browser
  std::size_t max_queue_messages = 64;          // per browser, then it is dropped
  std::size_t max_queue_bytes = 8 * 1024 * 1024;
  std::chrono::seconds http_timeout{30};        // a request must arrive within this
};

class WsSession;

class Server {
 public:
  Server(boost::asio::io_context& io, Fleet& fleet, Commands* commands, ServerSettings settings);
  ~Server();

  // Binds and listens; throws std::runtime_error "cannot listen on ADDR: REASON".
  void start();
  boost::asio::ip::tcp::endpoint local_endpoint() const;

  // For the sessions (all on the loop's thread).
  const ServerSettings& settings() const { return settings_; }
  Fleet& fleet() { return fleet_; }
  Commands* commands() { return commands_; }
  bool loopback() const { return settings_.listen.address().is_loopback(); }
  void add(WsSession* s);
  void remove(WsSession* s);
  void count_dropped() { ++dropped_; }
  std::string server_json() const;

 private:
  void accept();
  void tick();

  boost::asio::io_context& io_;
  Fleet& fleet_;
  Commands* commands_;
  ServerSettings settings_;
  boost::asio::ip::tcp::acceptor acceptor_;
  boost::asio::steady_timer timer_;
  std::set<WsSession*> sessions_;
  std::map<std::string, uint64_t> sent_version_;  // device_id -> state_version in the last tick
  uint64_t dropped_ = 0;
  uint64_t browsers_total_ = 0;
};

}  // namespace compass::web
