// Hand-built XCDR1 little-endian (plain CDR) bytes: encapsulation 00 01 00 00, then each primitive
// aligned to its own size relative to the start of the payload (8-byte doubles at 8 — XCDR2 would
// align them at 4, which is how a wrong encoding shows up in a byte comparison).
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace compass::test {

class CdrBuilder {
 public:
  CdrBuilder() : bytes_{0x00, 0x01, 0x00, 0x00} {}
  CdrBuilder& u8(uint8_t v) { return put(&v, 1); }
  CdrBuilder& u32(uint32_t v) { return put(&v, 4); }
  CdrBuilder& i32(int32_t v) { return put(&v, 4); }
  CdrBuilder& f64(double v) { return put(&v, 8); }
  CdrBuilder& str(const std::string& s) {
    u32(static_cast<uint32_t>(s.size() + 1));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
    bytes_.push_back(0);
    return *this;
  }
  CdrBuilder& f64s(const double* v, int n) {
    for (int i = 0; i < n; ++i) f64(v[i]);
    return *this;
  }
  const std::vector<uint8_t>& bytes() const { return bytes_; }

 private:
  CdrBuilder& put(const void* p, size_t n) {
    while ((bytes_.size() - 4) % n != 0) bytes_.push_back(0);
    const auto* b = static_cast<const uint8_t*>(p);
    bytes_.insert(bytes_.end(), b, b + n);
    return *this;
  }
  std::vector<uint8_t> bytes_;
};

// Reads a little-endian double at a payload offset (after the 4-byte encapsulation header).
inline double cdr_f64_at(const std::vector<uint8_t>& bytes, size_t payload_offset) {
  double v;
  std::memcpy(&v, bytes.data() + 4 + payload_offset, 8);
  return v;
}

}  // namespace compass::test
