#include "links.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace compass::sim_cli {

namespace {
std::string json_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += c;
    }
  }
  return out;
}
}  // namespace

// ---- pty

PtyLink::PtyLink(std::string name, std::string dir) : name_(std::move(name)), dir_(std::move(dir)) {
  if (open_pty()) announce();
}

PtyLink::~PtyLink() {
  close_pty();
  if (!dir_.empty()) ::unlink((dir_ + "/" + name_).c_str());
}

bool PtyLink::open_pty() {
  master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (master_ < 0 || ::grantpt(master_) != 0 || ::unlockpt(master_) != 0) {
    std::fprintf(stderr, "compass-sim: %s: cannot create a pty: %s\n", name_.c_str(), std::strerror(errno));
    close_pty();
    return false;
  }
  const char* path = ::ptsname(master_);
  slave_path_ = path ? path : "";
  // Hold the slave open in raw mode: no line discipline mangles the binary stream, and writes do
  // not fail while no reader is attached (a serial line without a listener just loses bytes).
  slave_ = ::open(slave_path_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (slave_ >= 0) {
    termios t{};
    if (::tcgetattr(slave_, &t) == 0) {
      ::cfmakeraw(&t);
      ::tcsetattr(slave_, TCSANOW, &t);
    }
  }
  if (!dir_.empty()) {
    // Re-point atomically: a reader never sees the link missing.
    const std::string link = dir_ + "/" + name_, tmp = link + ".new";
    ::unlink(tmp.c_str());
    if (::symlink(slave_path_.c_str(), tmp.c_str()) != 0 || ::rename(tmp.c_str(), link.c_str()) != 0) {
      std::fprintf(stderr, "compass-sim: %s: cannot link %s -> %s: %s\n", name_.c_str(), link.c_str(),
                   slave_path_.c_str(), std::strerror(errno));
    }
  }
  return true;
}

void PtyLink::close_pty() {
  if (slave_ >= 0) ::close(slave_);
  if (master_ >= 0) ::close(master_);
  slave_ = master_ = -1;
}

void PtyLink::announce() {
  const std::string link = dir_.empty() ? slave_path_ : dir_ + "/" + name_;
  std::printf("{\"device\":\"%s\",\"pty\":\"%s\",\"link\":\"%s\"}\n", json_escape(name_).c_str(),
              json_escape(slave_path_).c_str(), json_escape(link).c_str());
  std::fflush(stdout);
}

void PtyLink::unplug() {
  close_pty();
  if (!dir_.empty()) ::unlink((dir_ + "/" + name_).c_str());  // the device node is gone while unplugged
}

void PtyLink::plug() {
  if (open_pty()) announce();
}

void PtyLink::replug() {
  close_pty();
  if (open_pty()) announce();
}

void PtyLink::write(const std::uint8_t* data, std::size_t size) {
  std::size_t done = 0;
  while (master_ >= 0 && done < size) {
    const ssize_t n = ::write(master_, data + done, size - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      break;  // EAGAIN: the pty buffer is full, nobody reads
    }
  }
  bytes_written_ += done;
  bytes_dropped_ += size - done;
}

std::size_t PtyLink::read(std::uint8_t* out, std::size_t capacity) {
  if (master_ < 0) return 0;
  const ssize_t n = ::read(master_, out, capacity);
  return n > 0 ? static_cast<std::size_t>(n) : 0;
}

// ---- stdout

void StdoutLink::write(const std::uint8_t* data, std::size_t size) {
  std::size_t done = 0;
  while (!broken_ && done < size) {
    const ssize_t n = ::write(1, data + done, size - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else if (n < 0 && errno == EAGAIN) {
      // stdout was handed to us non-blocking: wait for it, never drop bytes here
      ::usleep(1000);
    } else {
      broken_ = true;  // EPIPE: the reader has gone
    }
  }
  bytes_written_ += done;
  bytes_dropped_ += size - done;
}

std::size_t StdoutLink::read(std::uint8_t* out, std::size_t capacity) {
  if (!read_stdin_ || stdin_eof_) return 0;
  const ssize_t n = ::read(0, out, capacity);
  if (n == 0) stdin_eof_ = true;
  return n > 0 ? static_cast<std::size_t>(n) : 0;
}

// ---- tcp

TcpLink::TcpLink(std::string name, std::uint16_t port) : name_(std::move(name)), port_(port) { listen_on_port(); }

bool TcpLink::listen_on_port() {
  listen_ = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  const int one = 1;
  ::setsockopt(listen_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port_);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);  // loopback only
  if (listen_ < 0 || ::bind(listen_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(listen_, 1) != 0) {
    std::fprintf(stderr, "compass-sim: %s: cannot listen on 127.0.0.1:%u: %s\n", name_.c_str(), port_, std::strerror(errno));
    if (listen_ >= 0) ::close(listen_);
    listen_ = -1;
    return false;
  }
  std::printf("{\"device\":\"%s\",\"tcp\":\"127.0.0.1:%u\"}\n", json_escape(name_).c_str(), port_);
  std::fflush(stdout);
  return true;
}

TcpLink::~TcpLink() {
  if (client_ >= 0) ::close(client_);
  if (listen_ >= 0) ::close(listen_);
}

void TcpLink::accept_client() {
  if (listen_ < 0) return;
  const int c = ::accept4(listen_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
  if (c < 0) return;
  if (client_ >= 0) {  // one client at a time, as ser2net
    ::close(c);
    return;
  }
  const int one = 1;
  ::setsockopt(c, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  client_ = c;
}

void TcpLink::fds(std::vector<int>& out) const {
  if (listen_ >= 0) out.push_back(listen_);
  if (client_ >= 0) out.push_back(client_);
}

void TcpLink::write(const std::uint8_t* data, std::size_t size) {
  accept_client();
  std::size_t done = 0;
  while (client_ >= 0 && done < size) {
    const ssize_t n = ::send(client_, data + done, size - done, MSG_NOSIGNAL);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else if (n < 0 && errno == EAGAIN) {
      break;
    } else {
      ::close(client_);
      client_ = -1;
    }
  }
  bytes_written_ += done;
  bytes_dropped_ += size - done;
}

std::size_t TcpLink::read(std::uint8_t* out, std::size_t capacity) {
  accept_client();
  if (client_ < 0) return 0;
  const ssize_t n = ::recv(client_, out, capacity, 0);
  if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) {
    ::close(client_);
    client_ = -1;
    return 0;
  }
  return n > 0 ? static_cast<std::size_t>(n) : 0;
}

void TcpLink::unplug() {
  if (client_ >= 0) ::close(client_);
  if (listen_ >= 0) ::close(listen_);
  client_ = listen_ = -1;
}

void TcpLink::plug() { listen_on_port(); }

void TcpLink::replug() {
  if (client_ >= 0) ::close(client_);
  client_ = -1;
}

}  // namespace compass::sim_cli
