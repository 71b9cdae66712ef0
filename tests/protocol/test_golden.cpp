// The golden vectors file against the encoder (bytes equal) and the decoder (messages equal, the
// right counter raised), plus offsets checked against the PROTOCOL.md tables by hand.
#include <gtest/gtest.h>

#include <map>

#include "golden.hpp"
#include "core/estimator.hpp"

namespace {

using namespace compass::protocol;
using namespace compass::protocol::testing;

std::vector<GoldenVector> load() {
  std::string error;
  auto v = read_golden(golden_path(), &error);
  EXPECT_TRUE(error.empty()) << error;
  return v;
}

std::uint64_t counter(const DecoderCounters& c, const std::string& name) {
  const std::map<std::string, std::uint64_t> all = {
      {"crc_errors", c.crc_errors},     {"cobs_errors", c.cobs_errors},   {"short_frames", c.short_frames},
      {"oversize", c.oversize},         {"unknown_type", c.unknown_type}, {"bad_version", c.bad_version},
      {"seq_gaps", c.seq_gaps},         {"frames_lost", c.frames_lost},   {"skipped_bytes", c.skipped_bytes},
      {"truncated_tail", c.truncated_tail}};
  auto it = all.find(name);
  return it == all.end() ? ~0ull : it->second;
}

TEST(Golden, FileListsEverySampleAndHandBuiltVectorInOrder) {
  const auto golden = load();
  const auto samples = sample_messages();
  const auto hand = hand_built_vectors();
  ASSERT_EQ(golden.size(), samples.size() + hand.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(golden[i].name, samples[i].name);
    EXPECT_EQ(golden[i].expect, "ok");
  }
  for (std::size_t i = 0; i < hand.size(); ++i) {
    EXPECT_EQ(golden[samples.size() + i].name, hand[i].name);
    EXPECT_EQ(golden[samples.size() + i].expect, hand[i].expect);
    EXPECT_EQ(to_hex(golden[samples.size() + i].wire), to_hex(hand[i].wire)) << hand[i].name;
  }
}

TEST(Golden, EncoderProducesTheGoldenBytes) {
  const auto golden = load();
  const auto samples = sample_messages();
  ASSERT_GE(golden.size(), samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i)
    EXPECT_EQ(to_hex(encode(samples[i].message)), to_hex(golden[i].wire)) << samples[i].name;
}

TEST(Golden, EveryMessageTypeHasAVector) {
  const auto samples = sample_messages();
  for (int t = 0; t < 256; ++t) {
    if (!message_type_name(static_cast<MessageType>(t))) continue;
    bool found = false;
    for (auto& s : samples) found = found || static_cast<int>(s.message.header.type) == t;
    EXPECT_TRUE(found) << message_type_name(static_cast<MessageType>(t));
  }
}

TEST(Golden, DecoderAcceptsGoodVectorsAndCountsBadOnes) {
  const auto golden = load();
  ASSERT_FALSE(golden.empty());
  for (const auto& g : golden) {
    Decoder dec;
    std::vector<Message> got;
    dec.feed(g.wire.data(), g.wire.size(), [&](const Message& m) { got.push_back(m); });
    dec.finish();
    const auto& c = dec.counters();
    EXPECT_EQ(c.bytes, g.wire.size());
    EXPECT_EQ(c.skipped_bytes, 0u) << g.name;
    EXPECT_EQ(c.truncated_tail, 0u) << g.name;
    if (g.expect == "ok") {
      ASSERT_EQ(got.size(), 1u) << g.name;
      EXPECT_EQ(c.frames_ok, 1u);
      const Message want = expected_message(g.name);
      EXPECT_TRUE(messages_equal(got[0], want)) << g.name;
      EXPECT_EQ(got[0].type(), want.type());
    } else {
      EXPECT_TRUE(got.empty()) << g.name;
      EXPECT_EQ(counter(c, g.expect), 1u) << g.name << " expected " << g.expect;
      EXPECT_EQ(c.crc_errors + c.cobs_errors + c.short_frames + c.oversize + c.unknown_type + c.bad_version, 1u)
          << g.name;
    }
  }
}

// Decoded frame bytes (header + payload + CRC) of a golden vector.
std::vector<std::uint8_t> frame_of(const std::string& name) {
  for (const auto& g : load())
    if (g.name == name) {
      std::vector<std::uint8_t> raw(g.wire.size());
      std::size_t n = 0;
      EXPECT_TRUE(cobs_decode(g.wire.data() + 1, g.wire.size() - 2, raw.data(), &n));
      raw.resize(n);
      return raw;
    }
  ADD_FAILURE() << "no vector " << name;
  return {};
}

std::vector<std::uint8_t> frame_of_vector(const std::string& name) {
  for (const auto& g : load())
    if (g.name == name) return g.wire;
  ADD_FAILURE() << "no vector " << name;
  return {};
}

std::uint32_t le32(const std::vector<std::uint8_t>& b, std::size_t at) {
  return b[at] | (b[at + 1] << 8) | (b[at + 2] << 16) | (static_cast<std::uint32_t>(b[at + 3]) << 24);
}

TEST(Golden, OffsetsMatchTheProtocolTables) {
  // Header: 01 00 <type> <flags> <seq LE> <t LE>, then payload at offset 10.
  auto info = frame_of("DEVICE_INFO");
  ASSERT_EQ(info.size(), 10u + 92u + 4u);
  EXPECT_EQ(info[0], 1);
  EXPECT_EQ(info[1], 0);
  EXPECT_EQ(info[2], 0x01);
  EXPECT_EQ(info[3], kHeaderFlagSeqRestart);
  EXPECT_EQ(le32(info, 6), 1500u);
  const std::size_t p = 10;
  EXPECT_EQ(info[p + 10], 0x36);                 // uid[0]
  EXPECT_EQ(le32(info, p + 22), 0xFFFFFFFFu);    // boot_counter
  EXPECT_EQ(info[p + 26], 4);                    // reset_cause IWDG
  EXPECT_EQ(info[p + 27], 0x05);                 // WHO_AM_I
  EXPECT_EQ(info[p + 71] | (info[p + 72] << 8), 22420);  // imu_rate_chz
  EXPECT_EQ(info[p + 83], 2);                    // estimator ahrs
  EXPECT_EQ(le32(info, p + 84), 230400u);        // uart_baud
  EXPECT_EQ(le32(info, p + 88), 42u);            // calibration_id
  float per_count = 0;
  const std::uint32_t bits = le32(info, p + 63);
  std::memcpy(&per_count, &bits, 4);
  EXPECT_EQ(per_count, 1.0f / 64.0f);            // pressure_pa_per_count
  EXPECT_EQ(le32(info, info.size() - 4), crc32c(info.data(), info.size() - 4));

  auto imu = frame_of("RAW_IMU");
  ASSERT_EQ(imu.size(), 10u + 15u + 4u);
  EXPECT_EQ(imu[10], 0x00);  // acc x = -32768 = 0x8000 LE
  EXPECT_EQ(imu[11], 0x80);
  EXPECT_EQ(imu[14], 0xFF);  // acc z = 32767
  EXPECT_EQ(imu[15], 0x7F);
  EXPECT_EQ(imu[22] | (imu[23] << 8), 25 * 256 + 128);  // temp
  EXPECT_EQ(imu[24], kSatAccX | kSatAccZ);

  auto att = frame_of("ATTITUDE");
  EXPECT_EQ(att[10] | (att[11] << 8), 11585);
  EXPECT_EQ(att[18], 1);  // estimator thesis
  EXPECT_EQ(att[19] | (att[20] << 8), compass::core::kFlagMagDisturbance | compass::core::kFlagAccRejected | compass::core::kFlagGyroBiasConverged);
  EXPECT_EQ(att[21] | (att[22] << 8), 349);

  auto st = frame_of("STATUS");
  EXPECT_EQ(le32(st, 10), 0x23456789u);  // uptime low word == t_dev_us
  EXPECT_EQ(le32(st, 14), 0x1u);
  EXPECT_EQ(st[10 + 27], 1);  // calibration_state loaded

  // CALIBRATION 1.1: the appended fields at offsets 112..211 of the payload.
  auto cal = frame_of("CALIBRATION");
  ASSERT_EQ(cal.size(), 10u + 212u + 4u);
  EXPECT_EQ(cal[1], 1);  // proto_minor
  auto f32_at = [&](std::size_t at) {
    float v = 0;
    const std::uint32_t b = le32(cal, 10 + at);
    std::memcpy(&v, &b, 4);
    return v;
  };
  EXPECT_EQ(f32_at(108), 0.87f);       // coverage, as in 1.0
  EXPECT_EQ(f32_at(112), 1.0f);        // acc_misalignment[0]
  EXPECT_EQ(f32_at(116), -0.0021f);    // acc_misalignment[1]
  EXPECT_EQ(f32_at(148), 1.0031f);     // gyro_matrix[0]
  EXPECT_EQ(f32_at(184), 0.0012f);     // acc_bias_tempco x
  EXPECT_EQ(f32_at(196), -1.5e-5f);    // gyro_bias_tempco x
  EXPECT_EQ(f32_at(208), 23.5f);       // reference_temperature_c
  auto cal0 = frame_of("CALIBRATION_MINOR0");
  ASSERT_EQ(cal0.size(), 10u + 112u + 4u);
  EXPECT_EQ(cal0[1], 0);
  EXPECT_TRUE(std::equal(cal0.begin() + 2, cal0.end() - 4, cal.begin() + 2));  // same 1.0 fields

  auto text_max = frame_of("TEXT_MAX");
  EXPECT_EQ(text_max.size(), kMaxFrameSize);
}

// A 1.0 sender's CALIBRATION decodes with the defaults of the 1.1 fields, which apply the 1.0 model.
TEST(Golden, Minor0CalibrationDecodesWithDefaults) {
  for (const auto& g : load()) {
    if (g.name != "CALIBRATION_MINOR0" && g.name != "SET_CALIBRATION_MINOR0") continue;
    Decoder dec;
    int n = 0;
    dec.feed(g.wire.data(), g.wire.size(), [&](const Message& m) {
      ++n;
      EXPECT_EQ(m.header.proto_minor, 0);
      const CalibrationModel& c = m.get<Calibration>() ? m.get<Calibration>()->model : m.get<SetCalibration>()->model;
      EXPECT_EQ(c.calibration_id, 42u);
      EXPECT_EQ(c.coverage, 0.87f);
      for (int i = 0; i < 9; ++i) {
        EXPECT_EQ(c.acc_misalignment[i], i % 4 == 0 ? 1.0f : 0.0f) << i;
        EXPECT_EQ(c.gyro_matrix[i], i % 4 == 0 ? 1.0f : 0.0f) << i;
      }
      for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(c.acc_bias_tempco_m_s2_per_c[i], 0.0f);
        EXPECT_EQ(c.gyro_bias_tempco_rad_s_per_c[i], 0.0f);
      }
      EXPECT_EQ(c.reference_temperature_c, 25.0f);
    });
    EXPECT_EQ(n, 1) << g.name;
  }
  std::size_t old_size = 0, size = 0;
  ASSERT_TRUE(minor0_payload_size(MessageType::kCalibration, &old_size));
  ASSERT_TRUE(known_payload_size(MessageType::kCalibration, &size));
  EXPECT_EQ(old_size, 112u);
  EXPECT_EQ(size, 212u);
  ASSERT_TRUE(minor0_payload_size(MessageType::kRawImu, &old_size));
  EXPECT_EQ(old_size, 15u);  // types 1.1 left alone: no short form
}

TEST(Golden, PayloadSizesMatchTheTraits) {
  for (const auto& s : sample_messages()) {
    std::size_t size = 0;
    ASSERT_TRUE(known_payload_size(s.message.type(), &size));
    std::uint8_t buf[kMaxPayloadSize];
    bool ok = false;
    const std::size_t n = write_payload(s.message, buf, sizeof buf, &ok);
    ASSERT_TRUE(ok);
    if (s.message.type() == MessageType::kText)
      EXPECT_EQ(n, 1u + s.message.payload.text.length);
    else
      EXPECT_EQ(n, size) << s.name;
    EXPECT_EQ(wire_size(s.message), n + kWireOverhead);
  }
}

}  // namespace

namespace {

// The worked example of PROTOCOL.md §7, byte by byte, independent of the codec.
TEST(Golden, WorkedExampleOfTheSpec) {
  const std::vector<std::uint8_t> want = {0x00, 0x02, 0x01, 0x03, 0x81, 0x01, 0x01, 0x02, 0x64,
                                          0x01, 0x01, 0x05, 0xda, 0x36, 0x14, 0x3a, 0x00};
  EXPECT_EQ(to_hex(frame_of_vector("GET_INFO")), to_hex(want));
  Message m{};
  m.set(GetInfo{});
  m.header.proto_minor = 0;  // the example is a 1.0 frame
  m.header.seq = 0;
  m.header.t_dev_us = 100;
  m.header.flags = kHeaderFlagSeqRestart;
  EXPECT_EQ(to_hex(encode(m)), to_hex(want));
}

}  // namespace

namespace {

// The fuzz seeds are the golden vectors (make_golden_vectors --seeds): they must not drift apart.
TEST(Golden, FuzzSeedsAreTheGoldenVectors) {
  std::string error;
  const auto golden = read_golden(golden_path(), &error);
  ASSERT_TRUE(error.empty()) << error;
  std::vector<std::uint8_t> stream;
  auto read_bin = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  const std::string dir = std::string(COMPASS_SOURCE_DIR) + "/tests/fuzz/seeds/decoder/";
  for (const auto& g : golden) {
    EXPECT_EQ(to_hex(read_bin(dir + g.name + ".bin")), to_hex(g.wire)) << g.name;
    stream.insert(stream.end(), g.wire.begin(), g.wire.end());
  }
  EXPECT_EQ(to_hex(read_bin(dir + "ALL_STREAM.bin")), to_hex(stream));
}

}  // namespace
