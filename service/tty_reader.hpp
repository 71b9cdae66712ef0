// Reads every tty of one io_context through one level-triggered epoll set, itself waited on by
// the Asio loop: one wake-up reads each tty that has bytes once, and a tty without bytes is never
// read. (Asio's async_read_some on a descriptor re-arms with a speculative read, since it cannot
// tell that a short read drained the tty; with a frame every few milliseconds per device that
// read mostly finds nothing, about one read syscall in three at 64 devices.)
#pragma once

#include <boost/asio/execution_context.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/posix/stream_descriptor.hpp>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <unordered_map>
#include <vector>

namespace compass::service {

class TtyReader : public boost::asio::execution_context::service {
 public:
  static boost::asio::execution_context::id id;
  // Bytes as read (never empty) with the CLOCK_REALTIME ns at which the read returned, or an error
  // (end of file, EIO, …) after which the fd is no longer read.
  using Handler = std::function<void(const boost::system::error_code&, std::span<const std::uint8_t>, std::int64_t)>;

  explicit TtyReader(boost::asio::execution_context& context);
  ~TtyReader() override;

  // Reads `fd` (non-blocking, owned by the caller) until remove(); 0 when it cannot be watched.
  std::uint64_t add(int fd, Handler handler, boost::system::error_code& ec);
  // No handler of `token` runs after this returns; call it before closing the fd.
  void remove(std::uint64_t token);

 private:
  void shutdown() override;
  void arm();
  void on_ready();

  struct Entry {
    int fd;
    std::shared_ptr<Handler> handler;  // shared: a handler may remove its own entry
  };
  int epoll_fd_ = -1;
  std::optional<boost::asio::posix::stream_descriptor> epoll_desc_;  // the set, in Asio's reactor
  bool armed_ = false;
  std::uint64_t next_token_ = 1;
  std::unordered_map<std::uint64_t, Entry> entries_;
  std::vector<std::uint8_t> buf_;
};

}  // namespace compass::service
