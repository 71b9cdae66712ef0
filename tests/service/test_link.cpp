// Link: opens a pty exclusively in raw mode, delivers bytes with receive times, reports EIO on
// unplug at once, reopens through a re-pointed symlink with backoff; the same over TCP.
#include <gtest/gtest.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/write.hpp>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <functional>

#include "pty_pair.hpp"
#include "run_io.hpp"
#include "service/link.hpp"
#include "service/tty_open.hpp"

using namespace compass::service;
using compass::test::PtyPair;
using compass::test::run_until;
namespace asio = boost::asio;

namespace {
struct Recorder {
  std::string bytes;
  int opened = 0;
  int closed_open = 0;     // closes of an open link
  int failed_opens = 0;
  std::int64_t last_ns = 0;
  Link::Callbacks callbacks() {
    return {[this] { ++opened; },
            {},
            [this](std::span<const std::uint8_t> b, std::int64_t ns) {
              bytes.append(reinterpret_cast<const char*>(b.data()), b.size());
              last_ns = ns;
            },
            [this](const std::string&, bool was_open, std::chrono::milliseconds) {
              (was_open ? closed_open : failed_opens)++;
            }};
  }
};

// A link on `port` with the default settings, started, reporting to rec.
std::shared_ptr<Link> start_link(asio::io_context& io, const std::string& port, Recorder& rec) {
  LinkSettings s;
  s.port = port;
  auto link = Link::create(io, s, rec.callbacks());
  link->start();
  return link;
}

}  // namespace

TEST(Link, PtyBytesWritesAndExclusiveRawMode) {
  asio::io_context io;
  PtyPair pty;
  Recorder rec;
  auto link = start_link(io, pty.slave_path(), rec);
  ASSERT_TRUE(run_until(io, [&] { return rec.opened == 1; }, std::chrono::seconds(2)));

  // The daemon's fd is exclusive: a second opener sees TIOCEXCL set.
  const int other = open(pty.slave_path().c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  ASSERT_GE(other, 0);
  int excl = 0;
  ASSERT_EQ(ioctl(other, TIOCGEXCL, &excl), 0);
  EXPECT_EQ(excl, 1);
  termios tio{};
  ASSERT_EQ(tcgetattr(other, &tio), 0);
  EXPECT_EQ(tio.c_lflag & (ICANON | ECHO), 0u);  // raw
  EXPECT_EQ(tio.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  EXPECT_EQ(tio.c_cflag & PARENB, 0u);
  EXPECT_EQ(cfgetispeed(&tio), static_cast<speed_t>(B230400));
  close(other);

  const std::string payload("\x00\x01\x02\xff\x00", 5);  // binary, with NULs: no line discipline
  ASSERT_TRUE(pty.write_all(payload.data(), payload.size()));
  ASSERT_TRUE(run_until(io, [&] { return rec.bytes.size() == payload.size(); }, std::chrono::seconds(2)));
  EXPECT_EQ(rec.bytes, payload);
  EXPECT_GT(rec.last_ns, 1'600'000'000'000'000'000);  // CLOCK_REALTIME
  EXPECT_EQ(link->counters().bytes_in, payload.size());

  ASSERT_TRUE(link->write({0x10, 0x20, 0x00}));
  std::string got;
  ASSERT_TRUE(run_until(io, [&] { got += pty.read_all(); return got.size() == 3; }, std::chrono::seconds(2)));
  EXPECT_EQ(got, std::string("\x10\x20\x00", 3));
  link->stop();
}

TEST(Link, UnplugIsReportedAtOnceAndReplugReopens) {
  asio::io_context io;
  const std::string dir = compass::test::temp_dir("compass-link");
  compass::test::LinkedPty plug(dir + "/dev0");
  Recorder rec;
  LinkSettings s;
  s.port = plug.path;
  s.backoff_initial = std::chrono::milliseconds(20);
  s.backoff_max = std::chrono::milliseconds(100);
  auto link = Link::create(io, s, rec.callbacks());
  link->start();
  ASSERT_TRUE(run_until(io, [&] { return rec.opened == 1; }, std::chrono::seconds(2)));
  ASSERT_TRUE(plug.pty->write_all("a", 1));
  ASSERT_TRUE(run_until(io, [&] { return rec.bytes == "a"; }, std::chrono::seconds(2)));

  const auto t0 = std::chrono::steady_clock::now();
  plug.unplug();  // the master closes, the slave reads EIO
  ASSERT_TRUE(run_until(io, [&] { return rec.closed_open == 1; }, std::chrono::seconds(2)));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(500));
  EXPECT_FALSE(link->is_open());
  EXPECT_EQ(link->counters().disconnects, 1u);
  // While unplugged, opens fail (the pty is gone) and are retried.
  ASSERT_TRUE(run_until(io, [&] { return rec.failed_opens >= 2; }, std::chrono::seconds(2)));

  plug.replug();  // a new pty behind the same link
  ASSERT_TRUE(run_until(io, [&] { return rec.opened == 2; }, std::chrono::seconds(2)));
  ASSERT_TRUE(plug.pty->write_all("b", 1));
  ASSERT_TRUE(run_until(io, [&] { return rec.bytes == "ab"; }, std::chrono::seconds(2)));
  link->stop();
  std::filesystem::remove_all(dir);
}

TEST(Link, BackoffGrowsToTheMaximum) {
  asio::io_context io;
  Recorder rec;
  std::vector<std::chrono::milliseconds> waits;
  LinkSettings s;
  s.port = "/nonexistent/tty-compass";
  s.backoff_initial = std::chrono::milliseconds(10);
  s.backoff_max = std::chrono::milliseconds(40);
  auto cb = rec.callbacks();
  cb.closed = [&](const std::string&, bool, std::chrono::milliseconds wait) { waits.push_back(wait); };
  auto link = Link::create(io, s, cb);
  link->start();
  ASSERT_TRUE(run_until(io, [&] { return waits.size() >= 5; }, std::chrono::seconds(2)));
  link->stop();
  EXPECT_EQ(waits[0].count(), 10);
  EXPECT_EQ(waits[1].count(), 20);
  EXPECT_EQ(waits[2].count(), 40);
  EXPECT_EQ(waits[3].count(), 40);
  EXPECT_NE(link->last_error().find("/nonexistent/tty-compass"), std::string::npos);
  EXPECT_GE(link->counters().open_failures, 5u);
}

TEST(Link, TcpConnectsReadsAndReconnects) {
  asio::io_context io;
  asio::ip::tcp::acceptor acceptor(io, asio::ip::tcp::endpoint(asio::ip::address_v4::loopback(), 0));
  const auto port = acceptor.local_endpoint().port();
  Recorder rec;
  LinkSettings s;
  s.kind = PortKind::kTcp;
  s.port = "tcp:127.0.0.1:" + std::to_string(port);
  s.tcp_host = "127.0.0.1";
  s.tcp_port = port;
  s.backoff_initial = std::chrono::milliseconds(20);
  auto link = Link::create(io, s, rec.callbacks());
  link->start();
  for (int round = 1; round <= 2; ++round) {
    asio::ip::tcp::socket peer(io);
    bool accepted = false;
    acceptor.async_accept(peer, [&](const boost::system::error_code& ec) { accepted = !ec; });
    ASSERT_TRUE(run_until(io, [&] { return accepted && rec.opened == round; }, std::chrono::seconds(3)));
    asio::write(peer, asio::buffer(std::string("xy")));
    ASSERT_TRUE(run_until(io, [&] { return rec.bytes.size() == 2u * static_cast<unsigned>(round); }, std::chrono::seconds(2)));
    peer.close();  // the server goes away: EOF, then the link reconnects
    ASSERT_TRUE(run_until(io, [&] { return rec.closed_open == round; }, std::chrono::seconds(2)));
  }
  link->stop();
}

TEST(Link, NoCallbackAfterStop) {
  asio::io_context io;
  PtyPair pty;
  Recorder rec;
  auto link = start_link(io, pty.slave_path(), rec);
  ASSERT_TRUE(run_until(io, [&] { return rec.opened == 1; }, std::chrono::seconds(2)));
  pty.write_all("zz", 2);
  link->stop();
  link.reset();
  io.restart();
  io.run_for(std::chrono::milliseconds(100));
  EXPECT_TRUE(rec.bytes.empty());
}

// The causes errno does not name: a path that is no serial device, a node the user may not open.
TEST(TtyOpen, ErrorsCarryTheirLikelyCause) {
  const std::string file = ::testing::TempDir() + "tty_open_" + std::to_string(getpid());
  { std::ofstream(file) << "not a device"; }
  ::chmod(file.c_str(), 0600);
  const TtyOpenResult plain = open_tty(file, 230400);
  EXPECT_LT(plain.fd, 0);
  EXPECT_EQ(plain.error, ENOTTY);
  EXPECT_NE(plain.message.find("(not a tty)"), std::string::npos) << plain.message;

  // Permission denied as an unprivileged user (root opens anything): a child drops to nobody.
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    std::string message = "setuid failed";
    if (setgid(65534) == 0 && setuid(65534) == 0) message = open_tty(file, 230400).message;
    (void)!write(fds[1], message.data(), message.size());
    _exit(0);
  }
  close(fds[1]);
  std::string denied;
  char buf[512];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) denied.append(buf, static_cast<std::size_t>(n));
  close(fds[0]);
  waitpid(pid, nullptr, 0);
  std::filesystem::remove(file);
  if (getuid() != 0 || denied == "setuid failed") GTEST_SKIP() << "needs real root to drop to an unprivileged user";
  EXPECT_NE(denied.find("Permission denied (dialout group? udev rule?)"), std::string::npos) << denied;
}
