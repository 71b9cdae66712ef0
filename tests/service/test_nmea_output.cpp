// The NMEA output's sampling (which attitude, how fresh, how trustworthy, the rate of turn) and
// its pty sink: what a serial-port reader gets through the link, and that nobody reading costs
// nothing but dropped, counted sentences.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <unistd.h>

#include <boost/asio/io_context.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>

#include "run_io.hpp"
#include "service/nmea_output.hpp"

using namespace compass::service;
using namespace std::chrono_literals;
using Clock = NmeaSampler::Clock;

namespace {
compass_msg_Attitude attitude(compass_msg_Source source, std::uint64_t t_us, double heading_deg,
                              std::uint32_t flags = 0) {
  compass_msg_Attitude a{};
  a.source = source;
  a.device_time_us = t_us;
  a.heading_magnetic_deg = heading_deg;
  a.pitch_deg = 1.5;
  a.roll_deg = -2.5;
  a.declination_deg = 3.0;
  a.heading_true_deg = heading_deg + 3.0;
  a.flags = flags | compass_msg_ATTITUDE_TRUE_HEADING;
  return a;
}
}  // namespace

TEST(NmeaSampler, PrefersAFreshHostAttitude) {
  NmeaSampler s;
  const auto t0 = Clock::now();
  EXPECT_FALSE(s.sample(t0));
  s.on_attitude(attitude(compass_msg_DEVICE, 1'000'000, 20.0), t0);
  auto x = s.sample(t0);
  ASSERT_TRUE(x);
  EXPECT_EQ(s.source(), compass_msg_DEVICE);
  EXPECT_EQ(x->heading_magnetic_deg, 20.0);
  s.on_attitude(attitude(compass_msg_HOST, 1'000'000, 21.0), t0);
  x = s.sample(t0 + 100ms);
  ASSERT_TRUE(x);
  EXPECT_EQ(s.source(), compass_msg_HOST);
  EXPECT_EQ(x->heading_magnetic_deg, 21.0);
  EXPECT_EQ(x->declination_deg, 3.0);
  EXPECT_EQ(x->pitch_deg, 1.5);
  EXPECT_EQ(x->roll_deg, -2.5);
  EXPECT_TRUE(x->trustworthy);
  // The host goes quiet, the device does not: DEVICE.
  s.on_attitude(attitude(compass_msg_DEVICE, 2'000'000, 22.0), t0 + 1500ms);
  x = s.sample(t0 + 1600ms);
  ASSERT_TRUE(x);
  EXPECT_EQ(s.source(), compass_msg_DEVICE);
  EXPECT_EQ(x->heading_magnetic_deg, 22.0);
  // Both quiet: nothing.
  EXPECT_FALSE(s.sample(t0 + 3s));
}

TEST(NmeaSampler, DeclinationOnlyWhenTheTrueHeadingIsKnown) {
  NmeaSampler s;
  const auto t0 = Clock::now();
  auto a = attitude(compass_msg_HOST, 1, 10.0);
  a.flags &= ~compass_msg_ATTITUDE_TRUE_HEADING;
  s.on_attitude(a, t0);
  EXPECT_FALSE(s.sample(t0)->declination_deg);
}

TEST(NmeaSampler, Trust) {
  NmeaSampler s;
  const auto t0 = Clock::now();
  s.on_attitude(attitude(compass_msg_HOST, 1, 10.0, compass_msg_ATTITUDE_INITIALISING), t0);
  EXPECT_FALSE(s.sample(t0)->trustworthy);
  // Heading from the gyroscope alone is fine for a while, not for long.
  s.on_attitude(attitude(compass_msg_HOST, 2, 10.0, compass_msg_ATTITUDE_MAG_UNAVAILABLE), t0);
  EXPECT_TRUE(s.sample(t0)->trustworthy);
  s.on_attitude(attitude(compass_msg_HOST, 3, 10.0, compass_msg_ATTITUDE_MAG_UNAVAILABLE), t0 + 9s);
  EXPECT_TRUE(s.sample(t0 + 9s)->trustworthy);
  s.on_attitude(attitude(compass_msg_HOST, 4, 10.0, compass_msg_ATTITUDE_MAG_UNAVAILABLE), t0 + 11s);
  EXPECT_FALSE(s.sample(t0 + 11s)->trustworthy);
  // The magnetometer is back: trusted again at once.
  s.on_attitude(attitude(compass_msg_HOST, 5, 10.0), t0 + 12s);
  EXPECT_TRUE(s.sample(t0 + 12s)->trustworthy);
  s.on_attitude(attitude(compass_msg_HOST, 6, NAN), t0 + 12s);
  EXPECT_FALSE(s.sample(t0 + 12s)->trustworthy);
}

TEST(NmeaSampler, RateOfTurnOverTheLastSecond) {
  NmeaSampler s;
  const auto t0 = Clock::now();
  // Turning to port at 3°/s (-180°/min) through north, sampled at 10 Hz on the device's clock.
  std::optional<double> rot;
  for (int i = 0; i <= 30; ++i) {
    double h = std::fmod(5.0 - 0.3 * i + 360.0, 360.0);
    s.on_attitude(attitude(compass_msg_HOST, 10'000'000 + 100'000ull * static_cast<unsigned>(i), h), t0 + i * 100ms);
    const auto x = s.sample(t0 + i * 100ms);
    ASSERT_TRUE(x);
    if (i == 0) {
      EXPECT_FALSE(x->rate_of_turn_deg_min) << "one sample has no rate";
    }
    rot = x->rate_of_turn_deg_min;
  }
  ASSERT_TRUE(rot);
  EXPECT_NEAR(*rot, -180.0, 1e-6);
  // A device restart (time going back) starts the rate over.
  s.on_attitude(attitude(compass_msg_HOST, 5'000, 90.0), t0 + 4s);
  EXPECT_FALSE(s.sample(t0 + 4s)->rate_of_turn_deg_min);
}

using compass::test::run_until;

TEST(NmeaOutputPty, AReaderGetsTheSentencesUnchanged) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("nmea-pty-" + std::to_string(getpid()));
  fs::remove_all(dir);
  boost::asio::io_context io;
  NmeaConfig cfg;
  cfg.enabled = true;
  cfg.pty = (dir / "nmea-bow").string();  // the directory is made for the link
  cfg.rate_hz = 50;
  auto out = std::make_unique<NmeaOutput>(io, "bow", cfg);
  ASSERT_TRUE(fs::is_symlink(cfg.pty));

  // Nobody reads yet: sets are dropped and counted, memory stays bounded, the loop never waits.
  std::uint64_t t_us = 1'000'000;
  const auto feed = [&] { out->on_attitude(attitude(compass_msg_HOST, t_us += 20'000, 359.97)); };
  const auto t_start = std::chrono::steady_clock::now();
  EXPECT_TRUE(run_until(
      io,
      [&] {
        feed();
        return out->counters().sinks.pty_dropped > 5;
      },
      30s));
  std::printf("pty with no reader: first sets dropped after %.1f s\n",
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count());

  const int fd = ::open(cfg.pty.c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK);
  ASSERT_GE(fd, 0) << std::strerror(errno);
  // What waited for the reader is a bounded, recent backlog, not everything since the start.
  std::string got;
  {
    char buf[65536];
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n > 0) got.assign(buf, static_cast<std::size_t>(n));
    std::printf("pty backlog at open: %zd bytes\n", n);
    EXPECT_LE(got.size(), kNmeaPtyBacklogBytes + kNmeaQueueBytes);
  }
  EXPECT_TRUE(run_until(
      io,
      [&] {
        feed();
        char buf[1024];
        for (ssize_t n; (n = ::read(fd, buf, sizeof buf)) > 0;) got.append(buf, static_cast<std::size_t>(n));
        return got.find("$HCXDR") != std::string::npos && got.find("$HCHDG", got.find("$HCXDR")) != std::string::npos;
      },
      10s))
      << got;
  ::close(fd);
  // Raw line discipline: "\r\n" as sent, no "\r\r\n"; 359.97 goes out as 0.0.
  EXPECT_EQ(got.find("\r\r\n"), std::string::npos);
  const auto hdg = got.find("$HCHDG", got.find("$HCXDR"));
  EXPECT_EQ(got.substr(hdg, got.find('\n', hdg) - hdg + 1), "$HCHDG,0.0,,,3.0,E*2A\r\n");
  EXPECT_NE(got.find("$HCHDT,3.0,T*"), std::string::npos);
  out.reset();
  EXPECT_FALSE(fs::exists(cfg.pty)) << "the link goes with the output";
  fs::remove_all(dir);
}
