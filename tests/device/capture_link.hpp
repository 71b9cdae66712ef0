// The device's serial link in a test: what the test queued in rx is what the device reads, what
// the device writes lands in tx, up to `space` bytes a write (a full UART buffer when small).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <vector>

#include "core/bus/byte_transport.hpp"

namespace compass::test {

class CaptureLink final : public core::bus::ByteTransport {
 public:
  std::size_t read(std::uint8_t* out, std::size_t capacity) override {
    std::size_t n = 0;
    while (n < capacity && !rx.empty()) {
      out[n++] = rx.front();
      rx.pop_front();
    }
    return n;
  }
  std::size_t write_space() override { return space; }
  std::size_t write(const std::uint8_t* data, std::size_t size) override {
    const std::size_t n = std::min(size, space);
    tx.insert(tx.end(), data, data + n);
    return n;
  }
  std::size_t space{1u << 20};
  std::deque<std::uint8_t> rx;
  std::vector<std::uint8_t> tx;
};

}  // namespace compass::test
