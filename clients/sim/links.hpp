// The outside end of each simulated compass's serial line: a pseudo-terminal (as a USB-serial
// adapter appears), stdout (one device, bytes only), or a loopback TCP port (as ser2net serves a
// real compass). All are non-blocking except stdout, whose bytes are never dropped.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace compass::sim_cli {

class Link {
 public:
  virtual ~Link() = default;
  // Hand bytes to the outside; bytes the other side cannot take now are dropped and counted.
  virtual void write(const std::uint8_t* data, std::size_t size) = 0;
  // Bytes from the outside (host → device), non-blocking.
  virtual std::size_t read(std::uint8_t* out, std::size_t capacity) = 0;
  // File descriptors worth waking up for (input), for poll(2).
  virtual void fds(std::vector<int>& out) const = 0;
  // The cable is pulled: the pty (and its symlink) or the TCP port goes away.
  virtual void unplug() {}
  // The cable is plugged in again: a new pty appears and is announced / the TCP port listens again.
  virtual void plug() {}
  // Pulled and plugged straight back in (the compass reboots on the way).
  virtual void replug() {
    unplug();
    plug();
  }
  virtual bool broken() const { return false; }  // the other side is gone for good (stdout EPIPE)
  std::uint64_t bytes_written() const { return bytes_written_; }
  std::uint64_t bytes_dropped() const { return bytes_dropped_; }

 protected:
  std::uint64_t bytes_written_{0};
  std::uint64_t bytes_dropped_{0};
};

class PtyLink final : public Link {
 public:
  // Opens a pty, points DIR/<name> at it (if dir is given) and prints the JSON line.
  PtyLink(std::string name, std::string dir);
  ~PtyLink() override;
  void write(const std::uint8_t* data, std::size_t size) override;
  std::size_t read(std::uint8_t* out, std::size_t capacity) override;
  void fds(std::vector<int>& out) const override { out.push_back(master_); }
  void unplug() override;
  void plug() override;
  void replug() override;  // the symlink is re-pointed, never missing
  bool open_ok() const { return master_ >= 0; }

 private:
  bool open_pty();
  void close_pty();
  void announce();
  std::string name_, dir_, slave_path_;
  int master_{-1}, slave_{-1};
};

class StdoutLink final : public Link {
 public:
  explicit StdoutLink(bool read_stdin) : read_stdin_(read_stdin) {}
  void write(const std::uint8_t* data, std::size_t size) override;
  std::size_t read(std::uint8_t* out, std::size_t capacity) override;
  void fds(std::vector<int>& out) const override {
    if (read_stdin_ && !stdin_eof_) out.push_back(0);
  }
  bool broken() const override { return broken_; }

 private:
  bool read_stdin_;
  bool stdin_eof_{false};
  bool broken_{false};
};

class TcpLink final : public Link {
 public:
  TcpLink(std::string name, std::uint16_t port);
  ~TcpLink() override;
  void write(const std::uint8_t* data, std::size_t size) override;
  std::size_t read(std::uint8_t* out, std::size_t capacity) override;
  void fds(std::vector<int>& out) const override;
  void unplug() override;
  void plug() override;
  void replug() override;  // the client is disconnected; the port keeps listening
  bool open_ok() const { return listen_ >= 0; }

 private:
  bool listen_on_port();
  void accept_client();
  std::string name_;
  std::uint16_t port_;
  int listen_{-1}, client_{-1};
};

}  // namespace compass::sim_cli
