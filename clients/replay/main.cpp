// compass-replay FILE [--pty | --stdout] [--speed X]: plays the device → host bytes of a capture
// (bridge/capture/CAPTURE.md) with their recorded timing, as gpsfake does for gpsd. --pty creates a
// pseudo-terminal, prints {"device":NAME,"pty":PATH,"link":LINK} like compass-sim, waits until a
// program opens it, plays, and keeps the pty open --hold seconds before closing it (an unplug).
// Bytes the daemon writes (GET_INFO, SET_RATES, ...) are read and discarded: a recording cannot
// answer. A gap between records longer than kMaxStep is played as kMaxStep (and counted), so a
// corrupt or clock-stepped timestamp cannot stall playback. Exit 0 when played, 2 when the file
// cannot be read or is damaged (a truncated or corrupt record ends playback there; its header JSON
// must parse), 64 on a usage error. Every message is one line of its own on stderr.
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "bridge/capture/capture.hpp"
#include "compass/version.hpp"

using namespace compass::capture;
using Clock = std::chrono::steady_clock;

namespace {
// The longest pause between two records that is played as recorded.
constexpr std::int64_t kMaxStepNs = 10'000'000'000;

// The recorded gap from one record to the next, bounded to [0, kMaxStepNs] without overflowing
// on hostile timestamps; `over` counts the gaps that were cut.
std::int64_t bounded_step_ns(std::int64_t from_ns, std::int64_t to_ns, std::uint64_t& over) {
  if (to_ns <= from_ns) return 0;  // a clock stepped back: play at once
  const auto gap = static_cast<std::uint64_t>(to_ns) - static_cast<std::uint64_t>(from_ns);
  if (gap <= static_cast<std::uint64_t>(kMaxStepNs)) return static_cast<std::int64_t>(gap);
  ++over;
  return kMaxStepNs;
}

// Drains what the other side wrote; returns false once it has closed the slave (POLLHUP).
void drain(int master) {
  char buf[1024];
  while (::read(master, buf, sizeof buf) > 0) {
  }
}

bool write_all(int fd, const std::uint8_t* data, std::size_t n, int master_to_drain) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w > 0) {
      data += w;
      n -= static_cast<std::size_t>(w);
      continue;
    }
    if (w < 0 && errno != EAGAIN && errno != EINTR) return false;
    if (master_to_drain >= 0) drain(master_to_drain);
    pollfd p{fd, POLLOUT, 0};
    poll(&p, 1, 50);
  }
  return true;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"compass-replay: play a compassd capture through a pty or to stdout"};
  app.name("compass-replay");
  app.set_version_flag("--version", std::string("compass-replay ") + compass::kVersion);
  std::string file, link, name;
  bool use_pty = false, use_stdout = false;
  double speed = 1.0, hold_s = 1.0, wait_s = 30.0;
  app.add_option("FILE", file, "capture file (.ccap)")->required();
  app.add_flag("--pty", use_pty, "serve the bytes on a new pty (the default)");
  app.add_flag("--stdout", use_stdout, "write the bytes to stdout");
  app.add_option("--speed", speed, "playback speed (1 = as recorded, 0 = as fast as possible)")->check(CLI::Range(0.0, 1000.0));
  app.add_option("--link", link, "with --pty: also make this symlink to the pty (like compass-sim's link)");
  app.add_option("--name", name, "device name printed with --pty (default: the capture's)");
  app.add_option("--hold", hold_s, "with --pty: seconds to keep the pty open after the end")->check(CLI::Range(0.0, 3600.0));
  app.add_option("--wait", wait_s, "with --pty: seconds to wait for a reader to open the pty")->check(CLI::Range(0.0, 3600.0));
  try {
    app.parse(argc, argv);
    if (use_pty && use_stdout) throw CLI::ValidationError("--pty and --stdout exclude each other");
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 64;
  }

  CaptureReader reader;
  std::string error;
  if (!reader.open(file, error)) {
    std::cerr << "compass-replay: " << error << "\n";
    return 2;
  }
  const auto header = nlohmann::json::parse(reader.header_json(), nullptr, false);
  if (header.is_discarded() || !header.is_object()) {
    std::cerr << "compass-replay: " << file << ": the header is not a JSON object\n";
    return 2;
  }
  if (name.empty() && header.contains("device") && header["device"].is_string()) name = header["device"].get<std::string>();
  if (name.empty()) name = "replay0";

  int out = STDOUT_FILENO, master = -1;
  if (!use_stdout) {
    int slave = -1;
    termios tio{};
    cfmakeraw(&tio);
    if (openpty(&master, &slave, nullptr, &tio, nullptr) != 0) {
      std::perror("compass-replay: openpty");
      return 2;
    }
    const std::string slave_path = ttyname(slave);
    close(slave);
    fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
    // Packet mode: the master learns when the reader flushes its input (see below).
    int packet = 1;
    ioctl(master, TIOCPKT, &packet);
    if (!link.empty()) {
      const std::string tmp = link + ".tmp";
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      std::filesystem::create_symlink(slave_path, tmp, ec);
      std::filesystem::rename(tmp, link, ec);
      if (ec) {
        std::cerr << "compass-replay: cannot create the link " << link << ": " << ec.message() << "\n";
        return 2;
      }
    }
    std::printf("{\"device\":\"%s\",\"pty\":\"%s\",\"link\":\"%s\"}\n", name.c_str(), slave_path.c_str(),
                link.empty() ? slave_path.c_str() : link.c_str());
    std::fflush(stdout);
    // A master reports POLLHUP until someone opens the slave.
    const auto give_up = Clock::now() + std::chrono::duration<double>(wait_s);
    for (;;) {
      pollfd p{master, POLLIN, 0};
      poll(&p, 1, 20);
      if ((p.revents & POLLHUP) == 0) break;
      if (Clock::now() > give_up) {
        std::cerr << "compass-replay: nobody opened " << slave_path << " within " << wait_s << " s\n";
        return 2;
      }
    }
    // A reader that configures the tty after opening it flushes what was queued before (compassd
    // does, as stale bytes carry stale times): bytes played before that flush would be lost.
    // Wait for it, a moment at most for a reader that never flushes.
    const auto settle_until = Clock::now() + std::chrono::milliseconds(500);
    for (bool flushed = false; !flushed && Clock::now() < settle_until;) {
      pollfd p{master, POLLIN | POLLPRI, 0};
      if (poll(&p, 1, 20) <= 0) continue;
      unsigned char packet_buf[256];
      const ssize_t n = read(master, packet_buf, sizeof packet_buf);
      flushed = n > 0 && packet_buf[0] != TIOCPKT_DATA && (packet_buf[0] & TIOCPKT_FLUSHREAD) != 0;
    }
    out = master;
  }

  std::uint64_t bytes = 0, records = 0, long_steps = 0;
  std::optional<std::int64_t> previous_ns;
  double timeline_ns = 0.0;  // playback time of this record, recorded gaps bounded
  const auto start = Clock::now();
  while (auto rec = reader.next()) {
    if (rec->kind != CaptureRecordKind::kRx || rec->data.empty()) continue;
    if (previous_ns) timeline_ns += static_cast<double>(bounded_step_ns(*previous_ns, rec->host_ns, long_steps));
    previous_ns = rec->host_ns;
    if (speed > 0.0) {
      const auto due = start + std::chrono::nanoseconds(static_cast<std::int64_t>(timeline_ns / speed));
      while (Clock::now() < due) {
        if (master >= 0) drain(master);
        std::this_thread::sleep_until(std::min(due, Clock::now() + std::chrono::milliseconds(5)));
      }
    }
    if (!write_all(out, rec->data.data(), rec->data.size(), master)) {
      std::perror("compass-replay: write");
      return 2;
    }
    bytes += rec->data.size();
    ++records;
  }
  if (master >= 0) {
    const auto until = Clock::now() + std::chrono::duration<double>(hold_s);
    while (Clock::now() < until) {
      drain(master);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    close(master);
    if (!link.empty()) std::filesystem::remove(link);
  }
  std::cerr << "compass-replay: " << records << " records, " << bytes << " bytes\n";
  if (long_steps > 0) {
    std::cerr << "compass-replay: " << long_steps << " gap(s) between records longer than " << kMaxStepNs / 1'000'000'000
              << " s played as " << kMaxStepNs / 1'000'000'000 << " s\n";
  }
  if (reader.truncated()) {
    std::cerr << "compass-replay: " << file << ": " << reader.error() << "; playback stopped there\n";
    return 2;
  }
  return 0;
}
