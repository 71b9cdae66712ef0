// One byte link to one device: a tty (path or /dev/serial/by-id link) or a TCP stream (ser2net
// style), opened asynchronously on the Asio loop, read continuously, written through a bounded
// queue, and reopened with exponential backoff after any failure. Knows nothing about frames.
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/posix/stream_descriptor.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "service/config.hpp"
#include "service/tty_reader.hpp"

namespace compass::service {

struct LinkSettings {
  std::string port;                 // as configured (tty path or tcp:HOST:PORT)
  PortKind kind = PortKind::kTty;
  std::string tcp_host;
  std::uint16_t tcp_port = 0;
  std::uint32_t baud = 230400;
  std::chrono::milliseconds backoff_initial{100};  // first retry after a failure
  std::chrono::milliseconds backoff_max{2000};     // retries never wait longer
  std::chrono::milliseconds connect_timeout{3000}; // TCP connect
  std::size_t write_queue_limit_bytes = 16384;     // beyond this, writes are refused and counted
};

struct LinkCounters {
  std::uint64_t opens = 0;
  std::uint64_t open_failures = 0;
  std::uint64_t disconnects = 0;    // an open link lost (EOF, EIO, ENXIO, reset, …)
  std::uint64_t bytes_in = 0;
  std::uint64_t bytes_out = 0;
  std::uint64_t writes_refused = 0;  // not open, or the queue was full
};

class Link : public std::enable_shared_from_this<Link> {
 public:
  struct Callbacks {
    std::function<void()> opened;
    std::function<void()> opening;  // an open attempt starts (first or retry)
    // Bytes as read, with the CLOCK_REALTIME ns at which the read completed.
    std::function<void(std::span<const std::uint8_t>, std::int64_t host_ns)> bytes;
    // The link closed (or an open failed); it retries after `retry_in`.
    std::function<void(const std::string& reason, bool was_open, std::chrono::milliseconds retry_in)> closed;
  };

  static std::shared_ptr<Link> create(boost::asio::io_context& io, LinkSettings settings, Callbacks callbacks);

  void start();   // first open attempt, now
  void stop();    // close for good; no callback is called after this returns
  // Queues bytes for the device; false (and counted) when the link is down or the queue is full.
  bool write(std::vector<std::uint8_t> bytes);
  bool is_open() const { return open_; }
  bool low_latency() const { return low_latency_; }
  const LinkCounters& counters() const { return counters_; }
  const std::string& last_error() const { return last_error_; }
  const LinkSettings& settings() const { return s_; }

 private:
  Link(boost::asio::io_context& io, LinkSettings settings, Callbacks callbacks);
  void try_open();
  void open_tty_now();
  void open_tcp();
  void on_opened();
  void read_more();
  void on_read(const boost::system::error_code& ec, std::span<const std::uint8_t> bytes, std::int64_t host_ns);
  void write_next();
  void fail(const std::string& reason);
  void open_failed(const std::string& reason);
  void close_streams();
  void schedule_retry();

  boost::asio::io_context& io_;
  LinkSettings s_;
  Callbacks cb_;
  std::optional<boost::asio::posix::stream_descriptor> tty_;  // written through Asio, read by tty_reader_
  TtyReader& tty_reader_;
  std::uint64_t tty_read_token_ = 0;  // the tty's registration with tty_reader_, 0: none
  std::optional<boost::asio::ip::tcp::socket> tcp_;
  std::optional<boost::asio::ip::tcp::resolver> resolver_;
  boost::asio::steady_timer retry_timer_;
  boost::asio::steady_timer connect_timer_;
  std::vector<std::uint8_t> read_buf_;
  std::deque<std::vector<std::uint8_t>> write_queue_;
  std::size_t queued_bytes_ = 0;
  bool writing_ = false;
  bool open_ = false;
  bool stopped_ = false;
  bool got_bytes_since_open_ = false;
  bool low_latency_ = false;
  std::uint64_t generation_ = 0;  // bumps on every close, so stale completions are ignored
  std::chrono::milliseconds backoff_;
  LinkCounters counters_;
  std::string last_error_;
};

}  // namespace compass::service
