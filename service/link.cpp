// Open / read / write / reopen for one device link. Every completion checks the generation it was
// started in, so a completion that arrives after a close or a stop changes nothing.
#include "service/link.hpp"

#include <boost/asio/connect.hpp>
#include <boost/asio/write.hpp>

#include "bridge/realtime_clock.hpp"
#include "service/tty_open.hpp"

namespace compass::service {

namespace asio = boost::asio;

using bridge::realtime_ns;

std::shared_ptr<Link> Link::create(asio::io_context& io, LinkSettings settings, Callbacks callbacks) {
  return std::shared_ptr<Link>(new Link(io, std::move(settings), std::move(callbacks)));
}

Link::Link(asio::io_context& io, LinkSettings settings, Callbacks callbacks)
    : io_(io), s_(std::move(settings)), cb_(std::move(callbacks)), tty_reader_(asio::use_service<TtyReader>(io)),
      retry_timer_(io), connect_timer_(io),
      read_buf_(4096), backoff_(s_.backoff_initial) {}

void Link::start() {
  stopped_ = false;
  try_open();
}

void Link::stop() {
  stopped_ = true;
  cb_ = {};
  retry_timer_.cancel();
  connect_timer_.cancel();
  close_streams();
}

void Link::try_open() {
  if (stopped_) return;
  if (cb_.opening) cb_.opening();
  if (s_.kind == PortKind::kTcp) {
    open_tcp();
  } else {
    open_tty_now();
  }
}

void Link::open_tty_now() {
  TtyOpenResult r = open_tty(s_.port, s_.baud);
  if (r.fd < 0) {
    open_failed(r.message);
    return;
  }
  low_latency_ = r.low_latency;
  tty_.emplace(io_, r.fd);
  on_opened();
}

void Link::open_tcp() {
  const std::uint64_t gen = generation_;
  auto self = shared_from_this();
  resolver_.emplace(io_);
  tcp_.emplace(io_);
  connect_timer_.expires_after(s_.connect_timeout);
  connect_timer_.async_wait([this, self, gen](const boost::system::error_code& ec) {
    if (ec || gen != generation_ || open_ || stopped_) return;
    if (resolver_) resolver_->cancel();
    if (tcp_) {
      boost::system::error_code ignored;
      tcp_->close(ignored);
    }
  });
  resolver_->async_resolve(
      s_.tcp_host, std::to_string(s_.tcp_port),
      [this, self, gen](const boost::system::error_code& ec, asio::ip::tcp::resolver::results_type results) {
        if (gen != generation_ || stopped_) return;
        if (ec) {
          connect_timer_.cancel();
          close_streams();
          open_failed("resolve " + s_.tcp_host + ": " + ec.message());
          return;
        }
        asio::async_connect(*tcp_, results,
                            [this, self, gen](const boost::system::error_code& ec2, const asio::ip::tcp::endpoint&) {
                              if (gen != generation_ || stopped_) return;
                              connect_timer_.cancel();
                              if (ec2) {
                                close_streams();
                                open_failed("connect " + s_.port + ": " + ec2.message());
                                return;
                              }
                              tcp_->set_option(asio::ip::tcp::no_delay(true));
                              on_opened();
                            });
      });
}

void Link::on_opened() {
  open_ = true;
  got_bytes_since_open_ = false;
  ++counters_.opens;
  last_error_.clear();
  if (cb_.opened) cb_.opened();
  read_more();
  write_next();
}

void Link::read_more() {
  auto self = shared_from_this();
  const std::uint64_t gen = generation_;
  if (tty_) {
    // Read for as long as it is open (close_streams ends it); the reader reads only when there are bytes.
    if (tty_read_token_ != 0) return;
    boost::system::error_code ec;
    tty_read_token_ = tty_reader_.add(
        tty_->native_handle(),
        [this, self, gen](const boost::system::error_code& e, std::span<const std::uint8_t> bytes, std::int64_t now) {
          if (gen != generation_ || stopped_) return;
          if (e) tty_read_token_ = 0;  // the reader has let the fd go
          on_read(e, bytes, now);
        },
        ec);
    if (tty_read_token_ == 0) fail("watch for reading: " + ec.message());
  } else if (tcp_) {
    tcp_->async_read_some(asio::buffer(read_buf_), [this, self, gen](const boost::system::error_code& ec, std::size_t n) {
      if (gen != generation_ || stopped_) return;
      on_read(ec, std::span<const std::uint8_t>(read_buf_.data(), n), realtime_ns());
      if (!ec && !stopped_ && open_) read_more();
    });
  }
}

void Link::on_read(const boost::system::error_code& ec, std::span<const std::uint8_t> bytes, std::int64_t host_ns) {
  if (ec) {
    // EOF (device or peer closed), EIO (pty master gone, USB unplugged), ENXIO, ECONNRESET, …
    fail(ec == asio::error::eof ? std::string("end of file") : ec.message());
    return;
  }
  counters_.bytes_in += bytes.size();
  if (!bytes.empty()) {
    if (!got_bytes_since_open_) backoff_ = s_.backoff_initial;  // the device is really back
    got_bytes_since_open_ = true;
  }
  if (cb_.bytes) cb_.bytes(bytes, host_ns);
}

bool Link::write(std::vector<std::uint8_t> bytes) {
  if (!open_ || stopped_ || queued_bytes_ + bytes.size() > s_.write_queue_limit_bytes) {
    ++counters_.writes_refused;
    return false;
  }
  queued_bytes_ += bytes.size();
  write_queue_.push_back(std::move(bytes));
  write_next();
  return true;
}

void Link::write_next() {
  if (writing_ || write_queue_.empty() || !open_) return;
  writing_ = true;
  auto self = shared_from_this();
  const std::uint64_t gen = generation_;
  auto handler = [this, self, gen](const boost::system::error_code& ec, std::size_t n) {
    if (gen != generation_ || stopped_) return;
    writing_ = false;
    if (ec) {
      fail("write: " + ec.message());
      return;
    }
    counters_.bytes_out += n;
    queued_bytes_ -= write_queue_.front().size();
    write_queue_.pop_front();
    write_next();
  };
  if (tty_) {
    asio::async_write(*tty_, asio::buffer(write_queue_.front()), handler);
  } else if (tcp_) {
    asio::async_write(*tcp_, asio::buffer(write_queue_.front()), handler);
  }
}

void Link::fail(const std::string& reason) {
  const bool was_open = open_;
  if (was_open) ++counters_.disconnects;
  last_error_ = reason;
  close_streams();
  if (stopped_) return;
  const auto retry_in = backoff_;
  if (cb_.closed) cb_.closed(reason, was_open, retry_in);
  schedule_retry();
}

void Link::open_failed(const std::string& reason) {
  ++counters_.open_failures;
  last_error_ = reason;
  if (cb_.closed) cb_.closed(reason, false, backoff_);
  schedule_retry();
}

void Link::close_streams() {
  ++generation_;
  open_ = false;
  writing_ = false;
  write_queue_.clear();
  queued_bytes_ = 0;
  boost::system::error_code ignored;
  if (tty_read_token_ != 0) {
    tty_reader_.remove(tty_read_token_);  // before the fd closes: its number may be reused at once
    tty_read_token_ = 0;
  }
  if (tty_) {
    tty_->close(ignored);
    tty_.reset();
  }
  if (tcp_) {
    tcp_->close(ignored);
    tcp_.reset();
  }
  if (resolver_) {
    resolver_->cancel();
    resolver_.reset();
  }
}

void Link::schedule_retry() {
  if (stopped_) return;
  auto self = shared_from_this();
  const auto wait = backoff_;
  backoff_ = std::min(backoff_ * 2, s_.backoff_max);
  retry_timer_.expires_after(wait);
  retry_timer_.async_wait([this, self](const boost::system::error_code& ec) {
    if (ec || stopped_) return;
    try_open();
  });
}

}  // namespace compass::service
