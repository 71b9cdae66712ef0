// The line budget of PROTOCOL.md §6, recomputed from the real encoded sizes of the messages.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "golden.hpp"
#include "protocol/profiles.hpp"

namespace {

using namespace compass::protocol;
using namespace compass::protocol::testing;

TEST(Budget, FrameSizesAreTheEncodedSizes) {
  for (const auto& s : sample_messages()) {
    if (s.message.type() == MessageType::kText) continue;
    std::size_t payload = 0;
    ASSERT_TRUE(known_payload_size(s.message.type(), &payload));
    EXPECT_EQ(encode(s.message).size(), payload + kWireOverhead) << s.name;
  }
  EXPECT_EQ(frame_bytes<RawImu>(), 32.0);
  EXPECT_EQ(frame_bytes<RawMag>(), 26.0);
  EXPECT_EQ(frame_bytes<Attitude>(), 30.0);
  EXPECT_EQ(frame_bytes<Environment>(), 24.0);
  EXPECT_EQ(frame_bytes<Status>(), 46.0);
  EXPECT_EQ(frame_bytes<DeviceInfo>(), 109.0);
}

TEST(Budget, EveryProfileFitsItsLine) {
  for (std::uint32_t baud : {230400u, 115200u, 9600u}) {
    const Rates r = line_profile(baud);
    const double used = stream_bytes_per_s(r);
    std::printf("%6u baud: %8.1f of %7.1f bytes/s = %5.1f %%\n", baud, used, line_bytes_per_s(baud),
                100.0 * used / line_bytes_per_s(baud));
    EXPECT_TRUE(fits_line(r, baud)) << baud;
  }
  // The default stream of the issue at 230400: IMU 224.2 Hz, mag 100, attitude 100, env 10, status 1.
  EXPECT_NEAR(stream_bytes_per_s(kProfile230400), 13082.2, 0.05);
  EXPECT_NEAR(stream_bytes_per_s(kProfile115200), 6695.0, 0.05);
  EXPECT_NEAR(stream_bytes_per_s(kProfile9600), 651.8, 0.05);
  // The default profile does not fit the slower lines: that is why they have their own.
  EXPECT_FALSE(fits_line(kProfile230400, 115200));
  EXPECT_FALSE(fits_line(kProfile115200, 9600));
}

// fits_line is the integer form of "streams <= 3/4 of the line": it must agree with the bytes per
// second computed in double, away from the exact boundary where double rounds.
TEST(Budget, FitsLineAgreesWithTheBytesPerSecond) {
  std::uint32_t seed = 12345u;
  const auto next = [&seed](std::uint32_t range) {
    seed = seed * 1664525u + 1013904223u;
    return (seed >> 8) % range;
  };
  int fits = 0, does_not = 0;
  for (int n = 0; n < 20000; ++n) {
    Rates r{};
    r.imu_rate_chz = static_cast<std::uint16_t>(next(30000));
    r.mag_rate_chz = static_cast<std::uint16_t>(next(20000));
    r.attitude_rate_chz = static_cast<std::uint16_t>(next(30000));
    r.environment_rate_chz = static_cast<std::uint16_t>(next(5000));
    r.status_rate_chz = static_cast<std::uint16_t>(next(1000));
    r.info_period_ms = static_cast<std::uint16_t>(next(4) == 0 ? 0 : next(10000));
    const std::uint32_t baud = next(2) ? 230400u : 115200u;
    const double used = stream_bytes_per_s(r), limit = kMaxLineShare * line_bytes_per_s(baud);
    if (std::fabs(used - limit) < 1e-6 * limit) continue;
    EXPECT_EQ(fits_line(r, baud), used <= limit) << used << " of " << limit;
    ++(used <= limit ? fits : does_not);
  }
  // Both sides of the boundary were tried.
  EXPECT_GT(fits, 1000);
  EXPECT_GT(does_not, 1000);
}

}  // namespace
