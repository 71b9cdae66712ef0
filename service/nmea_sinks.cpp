// The NMEA sinks: UDP sender, TCP server with bounded per-client queues, pty link.
#include "service/nmea_sinks.hpp"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <stdlib.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ip/udp.hpp>
#include <boost/asio/posix/stream_descriptor.hpp>
#include <boost/asio/write.hpp>
#include <cstring>
#include <deque>
#include <filesystem>
#include <list>
#include <stdexcept>

namespace compass::service {

namespace asio = boost::asio;
using boost::system::error_code;

namespace {

std::string join(const std::vector<std::string>& sentences) {
  std::string out;
  for (const auto& s : sentences) out += s;
  return out;
}

// The bytes waiting in front of one stream: at most one write in flight, bounded in bytes.
class ByteQueue {
 public:
  // False when `bytes` does not fit under the bound (nothing is queued then).
  bool push(std::string bytes) {
    if (queued_ + bytes.size() > kNmeaQueueBytes) return false;
    queued_ += bytes.size();
    queue_.push_back(std::move(bytes));
    return true;
  }
  bool writing = false;
  std::deque<std::string> queue_;
  std::size_t queued_ = 0;
};

class UdpSink final : public NmeaSink, public std::enable_shared_from_this<UdpSink> {
 public:
  UdpSink(asio::io_context& io, const std::vector<NmeaEndpoint>& to) : v4_(io), v6_(io) {
    for (const auto& e : to) {
      error_code ec;
      const auto address = asio::ip::make_address(e.address, ec);
      if (ec) throw std::runtime_error("udp " + e.text + ": " + ec.message());
      auto& socket = address.is_v4() ? v4_ : v6_;
      if (!socket.is_open()) {
        socket.open(address.is_v4() ? asio::ip::udp::v4() : asio::ip::udp::v6(), ec);
        if (ec) throw std::runtime_error("udp " + e.text + ": cannot open a socket: " + ec.message());
        socket.non_blocking(true, ec);
      }
      to_.push_back({asio::ip::udp::endpoint(address, e.port), e.text, false});
    }
  }

  void send(const std::vector<std::string>& sentences) override {
    counters_.sentences += sentences.size();
    for (auto& dest : to_) {
      auto& socket = dest.endpoint.address().is_v4() ? v4_ : v6_;
      for (const auto& s : sentences) {
        // A datagram socket on a non-blocking descriptor: the kernel takes it or says why not,
        // at once (no receiver is needed, ICMP refusals come back as errors on later sends).
        error_code ec;
        socket.send_to(asio::buffer(s), dest.endpoint, 0, ec);
        if (!ec) {
          ++counters_.udp_datagrams;
          continue;
        }
        ++counters_.udp_errors;
        if (!dest.error_logged) {
          dest.error_logged = true;
          spdlog::warn("nmea udp {}: {} (later failures are counted only)", dest.text, ec.message());
        }
      }
    }
  }

  void stop() override {
    error_code ec;
    v4_.close(ec);
    v6_.close(ec);
  }
  NmeaSinkCounters counters() const override { return counters_; }

 private:
  struct Destination {
    asio::ip::udp::endpoint endpoint;
    std::string text;
    bool error_logged;
  };
  asio::ip::udp::socket v4_, v6_;
  std::vector<Destination> to_;
  NmeaSinkCounters counters_;
};

class TcpSink final : public NmeaSink, public std::enable_shared_from_this<TcpSink> {
 public:
  TcpSink(asio::io_context& io, const NmeaEndpoint& listen, std::string device_name)
      : io_(io), acceptor_(io), text_(listen.text), device_(std::move(device_name)) {
    error_code ec;
    const asio::ip::tcp::endpoint at(asio::ip::make_address(listen.address, ec), listen.port);
    if (!ec) acceptor_.open(at.protocol(), ec);
    if (!ec) acceptor_.set_option(asio::socket_base::reuse_address(true), ec);
    if (!ec) acceptor_.bind(at, ec);
    if (!ec) acceptor_.listen(asio::socket_base::max_listen_connections, ec);
    if (ec) throw std::runtime_error("tcp " + listen.text + ": cannot listen: " + ec.message());
  }

  void start() { accept(); }

  void send(const std::vector<std::string>& sentences) override {
    counters_.sentences += sentences.size();
    if (clients_.empty() || sentences.empty()) return;
    const std::string bytes = join(sentences);
    for (auto it = clients_.begin(); it != clients_.end();) {
      auto& c = **it;
      if (!c.out.push(bytes)) {
        // The client has not taken kNmeaQueueBytes: it is too slow (or gone without a word);
        // stale headings help nobody, and memory must stay bounded.
        ++counters_.tcp_dropped;
        spdlog::info("nmea tcp {} ({}): client {} too slow, dropped ({} dropped so far)", text_, device_, c.peer,
                     counters_.tcp_dropped);
        close(c);
        it = clients_.erase(it);
        continue;
      }
      write(*it);
      ++it;
    }
  }

  void stop() override {
    error_code ec;
    acceptor_.close(ec);
    for (auto& c : clients_) close(*c);
    clients_.clear();
  }
  NmeaSinkCounters counters() const override { return counters_; }

 private:
  struct Client {
    explicit Client(asio::io_context& io) : socket(io) {}
    asio::ip::tcp::socket socket;
    std::string peer;
    ByteQueue out;
    char discard[256];
    bool closed = false;
  };
  using ClientPtr = std::shared_ptr<Client>;

  static void close(Client& c) {
    c.closed = true;
    error_code ec;
    c.socket.shutdown(asio::socket_base::shutdown_both, ec);
    c.socket.close(ec);
  }

  void remove(const ClientPtr& c) {
    if (c->closed) return;
    close(*c);
    clients_.remove(c);
  }

  void accept() {
    auto c = std::make_shared<Client>(io_);
    acceptor_.async_accept(c->socket, [self = shared_from_this(), c](const error_code& ec) {
      if (ec == asio::error::operation_aborted || !self->acceptor_.is_open()) return;
      if (!ec) self->admit(c);
      self->accept();
    });
  }

  void admit(const ClientPtr& c) {
    error_code ec;
    const auto peer = c->socket.remote_endpoint(ec);
    c->peer = ec ? "?" : peer.address().to_string() + ":" + std::to_string(peer.port());
    if (clients_.size() >= kNmeaMaxTcpClients) {
      ++counters_.tcp_refused;
      spdlog::warn("nmea tcp {} ({}): client {} refused, {} clients already", text_, device_, c->peer, clients_.size());
      close(*c);
      return;
    }
    // A small kernel send buffer keeps what a stalled client has not taken close to our own bound.
    c->socket.set_option(asio::socket_base::send_buffer_size(static_cast<int>(kNmeaQueueBytes)), ec);
    c->socket.set_option(asio::ip::tcp::no_delay(true), ec);
    c->socket.non_blocking(true, ec);
    ++counters_.tcp_accepted;
    spdlog::info("nmea tcp {} ({}): client {} connected", text_, device_, c->peer);
    clients_.push_back(c);
    read(c);
  }

  // What a client sends is read and thrown away; the read notices when it goes.
  void read(const ClientPtr& c) {
    c->socket.async_read_some(asio::buffer(c->discard),
                              [self = shared_from_this(), c](const error_code& ec, std::size_t) {
                                if (c->closed) return;
                                if (ec) {
                                  spdlog::info("nmea tcp {} ({}): client {} left", self->text_, self->device_, c->peer);
                                  self->remove(c);
                                  return;
                                }
                                self->read(c);
                              });
  }

  void write(const ClientPtr& c) {
    if (c->out.writing || c->out.queue_.empty() || c->closed) return;
    c->out.writing = true;
    asio::async_write(c->socket, asio::buffer(c->out.queue_.front()),
                      [self = shared_from_this(), c](const error_code& ec, std::size_t) {
                        c->out.writing = false;
                        if (c->closed) return;
                        if (ec) {
                          self->remove(c);
                          return;
                        }
                        c->out.queued_ -= c->out.queue_.front().size();
                        c->out.queue_.pop_front();
                        self->write(c);
                      });
  }

  asio::io_context& io_;
  asio::ip::tcp::acceptor acceptor_;
  std::string text_, device_;
  std::list<ClientPtr> clients_;
  NmeaSinkCounters counters_;
};

class PtySink final : public NmeaSink, public std::enable_shared_from_this<PtySink> {
 public:
  PtySink(asio::io_context& io, std::string link_path) : master_(io), link_(std::move(link_path)) {
    const int master = posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (master < 0) throw std::runtime_error("pty " + link_ + ": posix_openpt: " + std::strerror(errno));
    master_.assign(master);
    if (grantpt(master) != 0 || unlockpt(master) != 0) {
      throw std::runtime_error("pty " + link_ + ": grantpt/unlockpt: " + std::strerror(errno));
    }
    const char* name = ptsname(master);
    if (name == nullptr) throw std::runtime_error("pty " + link_ + ": ptsname: " + std::strerror(errno));
    slave_path_ = name;
    // Holding the slave open keeps the master writable while no reader has it open (else EIO),
    // and lets the line discipline be raw: "\r\n" must not become "\r\r\n".
    slave_ = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
    if (slave_ < 0) throw std::runtime_error("pty " + link_ + ": " + slave_path_ + ": " + std::strerror(errno));
    const auto fail = [&](const std::string& why) {
      ::close(slave_);
      slave_ = -1;
      throw std::runtime_error("pty " + link_ + ": " + why);
    };
    termios tio{};
    if (tcgetattr(slave_, &tio) == 0) {
      cfmakeraw(&tio);
      tcsetattr(slave_, TCSANOW, &tio);
    }
    ::chmod(name, 0644);
    master_.non_blocking(true);
    namespace fs = std::filesystem;
    std::error_code fec;
    if (fs::is_symlink(link_, fec)) fs::remove(link_, fec);
    if (fs::exists(link_, fec)) {
      fail("exists and is not a symbolic link (not replaced)");
    }
    fs::create_directories(fs::path(link_).parent_path(), fec);
    fs::create_symlink(slave_path_, link_, fec);
    if (fec) fail("cannot link to " + slave_path_ + ": " + fec.message());
    spdlog::info("nmea pty {} -> {}", link_, slave_path_);
  }
  ~PtySink() override {
    if (slave_ >= 0) ::close(slave_);
  }

  void send(const std::vector<std::string>& sentences) override {
    counters_.sentences += sentences.size();
    if (sentences.empty() || stopped_) return;
    // The pty buffers far more than a heading stays useful (tens of kilobytes): beyond a second or
    // so of unread sentences, throw the backlog away so that whoever reads gets current headings.
    int unread = 0;
    if (ioctl(slave_, TIOCINQ, &unread) == 0 && unread > static_cast<int>(kNmeaPtyBacklogBytes)) {
      ++counters_.pty_dropped;
      tcflush(slave_, TCIFLUSH);
    }
    if (!out_.push(join(sentences))) {
      // Nobody reads: what is waiting in the pty is stale; throw it away so that a reader who
      // opens the port later starts with current headings.
      ++counters_.pty_dropped;
      tcflush(slave_, TCIFLUSH);
      return;
    }
    write();
  }

  void stop() override {
    if (stopped_) return;
    stopped_ = true;
    error_code ec;
    master_.close(ec);
    std::error_code fec;
    if (std::filesystem::read_symlink(link_, fec) == slave_path_) std::filesystem::remove(link_, fec);
  }
  NmeaSinkCounters counters() const override { return counters_; }

 private:
  void write() {
    if (out_.writing || out_.queue_.empty() || stopped_) return;
    out_.writing = true;
    asio::async_write(master_, asio::buffer(out_.queue_.front()),
                      [self = shared_from_this()](const error_code& ec, std::size_t) {
                        self->out_.writing = false;
                        if (ec || self->stopped_) return;
                        self->out_.queued_ -= self->out_.queue_.front().size();
                        self->out_.queue_.pop_front();
                        self->write();
                      });
  }

  asio::posix::stream_descriptor master_;
  int slave_ = -1;
  std::string link_, slave_path_;
  ByteQueue out_;
  NmeaSinkCounters counters_;
  bool stopped_ = false;
};

}  // namespace

std::shared_ptr<NmeaSink> make_udp_sink(asio::io_context& io, const std::vector<NmeaEndpoint>& to) {
  return std::make_shared<UdpSink>(io, to);
}

std::shared_ptr<NmeaSink> make_tcp_sink(asio::io_context& io, const NmeaEndpoint& listen,
                                        const std::string& device_name) {
  auto sink = std::make_shared<TcpSink>(io, listen, device_name);
  sink->start();
  return sink;
}

std::shared_ptr<NmeaSink> make_pty_sink(asio::io_context& io, const std::string& link_path) {
  return std::make_shared<PtySink>(io, link_path);
}

}  // namespace compass::service
