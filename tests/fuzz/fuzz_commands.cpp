// Host → device command handling under libFuzzer: the firmware's Device fed arbitrary bytes on its
// serial link. Half of the inputs are raw bytes (framing attacks), half are turned into valid frames
// of arbitrary type and payload (so the command handlers see every field value). The device must
// survive everything and answer every valid command frame exactly once (ACK, NACK, or the reply).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <vector>

#include "../device/capture_link.hpp"
#include "core/device/device.hpp"
#include "protocol/codec.hpp"

namespace {

using namespace compass;

// No sensors answer: the command paths do not depend on them, and the fuzz build has no models.
struct AbsentBus final : core::bus::I2cBus {
  core::bus::I2cResult write(std::uint8_t, const std::uint8_t*, std::size_t) override { return core::bus::I2cResult::kNack; }
  core::bus::I2cResult write_read(std::uint8_t, const std::uint8_t*, std::size_t, std::uint8_t*, std::size_t) override {
    return core::bus::I2cResult::kNack;
  }
  bool recover() override { return true; }
};

struct FakeClock final : core::bus::Clock {
  std::uint64_t t{0};
  std::uint64_t now_us() override { return t += 7; }  // time moves on with every look
  void delay_us(std::uint32_t us) override { t += us; }
};

bool is_command(protocol::MessageType t) { return static_cast<std::uint8_t>(t) >= 0x80; }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  AbsentBus bus;
  FakeClock clock;
  test::CaptureLink link;
  link.space = 1u << 16;
  core::device::RamParamStorage storage;
  core::device::DeviceIdentity identity{};
  std::optional<core::device::Device> device;
  device.emplace(bus, clock, link, storage, identity);
  device->init();
  link.tx.clear();

  std::size_t valid_frames = 0;  // frames the device's decoder will accept and must answer
  if (data[0] & 1) {
    link.rx.insert(link.rx.end(), data + 1, data + size);
  } else {
    // Records: [type byte][length byte][payload...] → a valid frame of that type.
    protocol::Encoder host;
    for (std::size_t i = 1; i + 2 <= size;) {
      const auto type = static_cast<protocol::MessageType>(data[i]);  // device → host types too: NACKed
      std::size_t len = data[i + 1];
      i += 2;
      if (len > size - i) len = size - i;
      protocol::Message m{};
      if (protocol::parse_payload(type, data + i, len, &m) == protocol::ParseResult::kOk) {
        std::uint8_t buf[protocol::kMaxWireSize];
        const std::size_t n = host.encode_message(&m, 0, 0, buf, sizeof buf);
        if (n) {
          link.rx.insert(link.rx.end(), buf, buf + n);
          ++valid_frames;
        }
      }
      i += len;
    }
  }

  std::size_t replies = 0;
  bool rebooted = false;  // a reset loses a frame half read into the old instance's buffer
  protocol::Decoder out;
  for (int round = 0; round < 64 && !link.rx.empty(); ++round) {
    device->poll();
    clock.t += 1000;
    out.feed(link.tx.data(), link.tx.size(), [&](const protocol::Message& m) {
      if (m.header.flags & protocol::kHeaderFlagReply) ++replies;
      if (is_command(m.type())) std::abort();  // the device never sends host → device types
    });
    link.tx.clear();
    if (device->reboot_requested()) {  // the platform would reset here
      rebooted = true;
      device.emplace(bus, clock, link, storage, identity);
      device->init();
      link.tx.clear();
    }
  }
  if (out.counters().crc_errors != 0) std::abort();  // the device's own frames are always intact
  if (link.rx.empty() && !(data[0] & 1) && !rebooted && replies != valid_frames) std::abort();
  return 0;
}
