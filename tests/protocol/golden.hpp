// The golden vectors: reading firmware/protocol/golden_vectors.txt, and the hand-built frames
// (future minor version, damaged frames) that the encoder cannot produce.
#pragma once

#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "protocol/cobs.hpp"
#include "protocol/crc32c.hpp"
#include "sample_messages.hpp"

namespace compass::protocol::testing {

struct GoldenVector {
  std::string name;
  std::string expect;  // "ok" or the name of the decoder counter the frame must raise
  std::vector<std::uint8_t> wire;
};

inline std::string to_hex(const std::vector<std::uint8_t>& bytes) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (auto b : bytes) {
    s += digits[b >> 4];
    s += digits[b & 15];
  }
  return s;
}

inline bool from_hex(const std::string& hex, std::vector<std::uint8_t>* out) {
  if (hex.size() % 2) return false;
  auto nibble = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  out->clear();
  for (std::size_t i = 0; i < hex.size(); i += 2) {
    const int hi = nibble(hex[i]), lo = nibble(hex[i + 1]);
    if (hi < 0 || lo < 0) return false;
    out->push_back(static_cast<std::uint8_t>(hi * 16 + lo));
  }
  return true;
}

// 0x00 COBS(raw [+ CRC]) 0x00 around arbitrary bytes.
inline std::vector<std::uint8_t> wrap_frame(std::vector<std::uint8_t> raw, bool append_crc = true) {
  if (append_crc) {
    const std::uint32_t crc = crc32c(raw.data(), raw.size());
    for (int i = 0; i < 4; ++i) raw.push_back(static_cast<std::uint8_t>(crc >> (8 * i)));
  }
  std::vector<std::uint8_t> out(raw.size() + 3);
  out[0] = 0;
  const std::size_t n = cobs_encode(raw.data(), raw.size(), out.data() + 1, out.size() - 2);
  out.resize(n + 2);
  out[n + 1] = 0;
  return out;
}

inline std::vector<std::uint8_t> encode(const Message& m) {
  std::vector<std::uint8_t> out(kMaxWireSize);
  out.resize(encode_frame(m, out.data(), out.size()));
  return out;
}

// Header + payload bytes (no CRC) of an encodable message.
inline std::vector<std::uint8_t> raw_body(const Message& m) {
  std::vector<std::uint8_t> wire = encode(m);
  std::vector<std::uint8_t> raw(wire.size());
  std::size_t n = 0;
  cobs_decode(wire.data() + 1, wire.size() - 2, raw.data(), &n);
  raw.resize(n - kCrcSize);
  return raw;
}

// The frame of FUTURE_MINOR: RAW_MAG as a receiver of v1.0 must accept it from a v1.7 sender
// that appended two bytes of a new field.
inline Message future_minor_message() {
  for (auto& s : sample_messages())
    if (s.name == "RAW_MAG") {
      Message m = s.message;
      m.header.proto_minor = 7;
      return m;
    }
  return {};
}

// What a 1.0 sender sent for the CALIBRATION-layout samples: minor 0 and the 1.0 fields only
// (the golden lines of protocol 1.0, byte for byte). Decodes to minor0_part() of the sample.
inline const char* const kMinor0Vectors[][2] = {{"CALIBRATION_MINOR0", "CALIBRATION"},
                                                {"CALIBRATION_EDGE_MINOR0", "CALIBRATION_EDGE"},
                                                {"SET_CALIBRATION_MINOR0", "SET_CALIBRATION"}};

inline Message minor0_message(const Message& sample) {
  Message m = sample;
  m.header.proto_minor = 0;
  if (auto* c = m.get<Calibration>()) c->model = minor0_part(c->model);
  if (auto* c = m.get<SetCalibration>()) c->model = minor0_part(c->model);
  return m;
}

// The message a golden line named `name` must decode to (the sample of that name, or the 1.0
// form of one, or FUTURE_MINOR's); header.type stays kText-default when nothing matches.
inline Message expected_message(const std::string& name);

inline std::vector<GoldenVector> hand_built_vectors() {
  std::vector<GoldenVector> v;
  const auto samples = sample_messages();
  auto find = [&](const char* name) {
    for (auto& s : samples)
      if (s.name == name) return s.message;
    return Message{};
  };
  {
    auto raw = raw_body(future_minor_message());
    raw.push_back(0xAB);
    raw.push_back(0x00);
    v.push_back({"FUTURE_MINOR", "ok", wrap_frame(raw)});
  }
  {
    auto raw = raw_body(find("RAW_IMU"));
    const std::uint32_t crc = crc32c(raw.data(), raw.size()) ^ 0x00010000u;  // one bit off
    for (int i = 0; i < 4; ++i) raw.push_back(static_cast<std::uint8_t>(crc >> (8 * i)));
    v.push_back({"BAD_CRC", "crc_errors", wrap_frame(raw, false)});
  }
  {
    Message m = find("RAW_IMU");
    m.header.proto_major = 2;
    v.push_back({"BAD_VERSION", "bad_version", wrap_frame(raw_body(m))});
  }
  {
    auto raw = raw_body(find("GET_INFO"));
    raw[2] = 0x7E;  // a type this version does not know
    raw.push_back(1);
    raw.push_back(2);
    raw.push_back(3);
    v.push_back({"UNKNOWN_TYPE", "unknown_type", wrap_frame(raw)});
  }
  {
    auto raw = raw_body(find("RAW_IMU"));
    raw.pop_back();  // 14 of the 15 payload bytes, CRC valid
    v.push_back({"SHORT_PAYLOAD", "short_frames", wrap_frame(raw)});
  }
  for (const auto& names : kMinor0Vectors) {
    auto raw = raw_body(minor0_message(find(names[1])));
    raw.resize(kHeaderSize + 112);  // the 1.0 payload: the 1.1 fields are not sent
    v.push_back({names[0], "ok", wrap_frame(raw)});
  }
  {
    auto raw = raw_body(find("CALIBRATION"));
    raw.resize(kHeaderSize + 111);  // one byte short of even the 1.0 layout
    v.push_back({"CALIBRATION_SHORT", "short_frames", wrap_frame(raw)});
  }
  {
    auto raw = raw_body(find("CALIBRATION"));
    raw.resize(kHeaderSize + 160);  // part of the 1.1 fields: no sender makes this
    v.push_back({"CALIBRATION_PARTIAL", "short_frames", wrap_frame(raw)});
  }
  v.push_back({"SHORT_FRAME", "short_frames", wrap_frame({1, 0, 2, 3, 4}, false)});
  v.push_back({"BAD_COBS", "cobs_errors", {0x00, 0x05, 0x11, 0x22, 0x00}});
  return v;
}

inline Message expected_message(const std::string& name) {
  if (name == "FUTURE_MINOR") return future_minor_message();
  for (const auto& names : kMinor0Vectors)
    if (name == names[0])
      for (auto& s : sample_messages())
        if (s.name == names[1]) return minor0_message(s.message);
  for (auto& s : sample_messages())
    if (s.name == name) return s.message;
  return Message{};
}

inline std::string golden_path() { return std::string(COMPASS_SOURCE_DIR) + "/firmware/protocol/golden_vectors.txt"; }

// Lines: "<name> <expect> <hex of the whole wire frame, both delimiters included>"; '#' comments.
inline std::vector<GoldenVector> read_golden(const std::string& path, std::string* error) {
  std::vector<GoldenVector> out;
  std::ifstream in(path);
  if (!in) {
    *error = "cannot open " + path;
    return out;
  }
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    GoldenVector g;
    std::string hex;
    if (!(fields >> g.name >> g.expect >> hex) || !from_hex(hex, &g.wire)) {
      *error = path + ":" + std::to_string(number) + ": malformed line";
      return {};
    }
    out.push_back(std::move(g));
  }
  return out;
}

}  // namespace compass::protocol::testing
