// A pty pair the test owns, reachable through a symlink that can be re-pointed (a simulated
// replug, as compass-sim does it).
#pragma once

#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>
#include <utility>

namespace compass::test {

class PtyPair {
 public:
  PtyPair() { open_pair(); }
  ~PtyPair() { close_master(); }
  PtyPair(const PtyPair&) = delete;
  PtyPair& operator=(const PtyPair&) = delete;

  void open_pair() {
    int slave = -1;
    termios tio{};
    cfmakeraw(&tio);
    if (openpty(&master_, &slave, nullptr, &tio, nullptr) != 0) throw std::runtime_error("openpty");
    slave_path_ = ttyname(slave);
    // Kept open: a master whose slave was never opened, or closed by everyone, reads EIO.
    slave_ = slave;
    fcntl(master_, F_SETFL, fcntl(master_, F_GETFL) | O_NONBLOCK);
  }
  void close_master() {
    if (master_ >= 0) close(master_);
    if (slave_ >= 0) close(slave_);
    master_ = slave_ = -1;
  }
  int master() const { return master_; }
  const std::string& slave_path() const { return slave_path_; }

  // Reads whatever the daemon side wrote.
  std::string read_all() {
    std::string out;
    char buf[4096];
    for (;;) {
      const ssize_t n = ::read(master_, buf, sizeof buf);
      if (n <= 0) break;
      out.append(buf, static_cast<std::size_t>(n));
    }
    return out;
  }
  bool write_all(const void* data, std::size_t n) { return ::write(master_, data, n) == static_cast<ssize_t>(n); }

 private:
  int master_ = -1;
  int slave_ = -1;
  std::string slave_path_;
};

// Points `link` at `target`, atomically (as udev and compass-sim do).
inline void point_link(const std::string& link, const std::string& target) {
  const std::string tmp = link + ".tmp";
  std::filesystem::remove(tmp);
  std::filesystem::create_symlink(target, tmp);
  std::filesystem::rename(tmp, link);
}

// A pty behind a symlink of its own, as a compass behind udev's by-id link: unplug() closes the
// pty (the daemon's side reads EIO), replug() puts a new one behind the same link.
struct LinkedPty {
  explicit LinkedPty(std::string link_path) : path(std::move(link_path)) { replug(); }
  void unplug() { pty.reset(); }
  void replug() {
    pty = std::make_unique<PtyPair>();
    point_link(path, pty->slave_path());
  }
  std::string path;
  std::unique_ptr<PtyPair> pty;
};

}  // namespace compass::test
