// Where NMEA sentences go: UDP datagrams to configured addresses, a TCP listener streaming to
// every client, a pty for programs that read a serial port. Each sink works on the daemon's Asio
// loop and never blocks it: what a receiver cannot take is dropped (sentences for the pty, the
// whole client for TCP) and counted.
#pragma once

#include <boost/asio/io_context.hpp>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "service/config.hpp"

namespace compass::service {

struct NmeaSinkCounters {
  std::uint64_t sentences = 0;      // handed to this sink
  std::uint64_t udp_datagrams = 0;  // sent
  std::uint64_t udp_errors = 0;     // send failed
  std::uint64_t tcp_accepted = 0;   // clients connected
  std::uint64_t tcp_refused = 0;    // over the client limit
  std::uint64_t tcp_dropped = 0;    // too slow: queue over its bound
  std::uint64_t pty_dropped = 0;    // unread backlogs thrown away or sets not written (nobody reading)
};

class NmeaSink {
 public:
  virtual ~NmeaSink() = default;
  // Queues one set of framed sentences; returns at once.
  virtual void send(const std::vector<std::string>& sentences) = 0;
  // Closes everything; pending handlers finish with operation_aborted.
  virtual void stop() = 0;
  virtual NmeaSinkCounters counters() const = 0;
};

// Bound of what one TCP client or the pty may have queued in compassd (bytes): at 10 sets a second
// that is about five seconds of sentences, older headings than any autopilot would want.
constexpr std::size_t kNmeaQueueBytes = 8 * 1024;
// Unread bytes the pty may hold before they are thrown away (about a second at 10 sets a second).
constexpr std::size_t kNmeaPtyBacklogBytes = 2 * 1024;
// TCP clients served at once.
constexpr std::size_t kNmeaMaxTcpClients = 16;

// Each throws std::runtime_error naming the address or path when it cannot be opened.
std::shared_ptr<NmeaSink> make_udp_sink(boost::asio::io_context& io, const std::vector<NmeaEndpoint>& to);
std::shared_ptr<NmeaSink> make_tcp_sink(boost::asio::io_context& io, const NmeaEndpoint& listen,
                                        const std::string& device_name);
std::shared_ptr<NmeaSink> make_pty_sink(boost::asio::io_context& io, const std::string& link_path);

}  // namespace compass::service
