// A Device on simulated hardware with a capturing link: run it for a while in simulated time, send
// it command frames, decode what it sent.
#pragma once

#include <algorithm>
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "core/device/device.hpp"
#include "core/device/flash_ab_storage.hpp"
#include "core/device/sim_flash.hpp"
#include "capture_link.hpp"
#include "protocol/codec.hpp"
#include "sim_rig.hpp"

namespace compass::test {

struct DeviceRig {
  explicit DeviceRig(const sim::SimCompassSettings& s = ideal_settings(),
                     core::device::Preset preset = core::device::Preset::kMoving)
      : rig(s), flash(&rig.clock), storage(flash), preset_(preset) {}

  void boot() {
    device.reset();
    device.emplace(rig.hw.bus(), rig.clock, link, storage, identity, preset_);
    device->init();
  }
  // Run the firmware loop until simulated time t_s (seconds since the rig started).
  void run_until(double t_s) {
    const std::uint64_t end = static_cast<std::uint64_t>(t_s * 1e9);
    while (rig.clock.true_ns() < end) {
      const std::uint64_t due = link.rx.empty() ? rig.clock.true_ns_at_device_us(device->next_due_us()) : rig.clock.true_ns();
      if (due >= end) {
        rig.clock.advance_to_true_ns(end);
        break;
      }
      rig.clock.advance_to_true_ns(due);
      const std::uint64_t before = rig.clock.true_ns();
      device->poll();
      if (rig.clock.true_ns() == before) rig.clock.spend_ns(1000);
    }
  }
  void run_for(double s) { run_until(static_cast<double>(rig.clock.true_ns()) * 1e-9 + s); }

  template <typename T>
  std::uint16_t send(const T& payload) {
    std::uint8_t buf[protocol::kMaxWireSize];
    const std::uint16_t seq = host.next_seq();
    const std::size_t n = host.encode(payload, 0, buf, sizeof buf);
    link.rx.insert(link.rx.end(), buf, buf + n);
    return seq;
  }
  // Decode everything sent since the last call.
  std::vector<protocol::Message> take() {
    std::vector<protocol::Message> out;
    decoder.feed(link.tx.data(), link.tx.size(), [&](const protocol::Message& m) { out.push_back(m); });
    link.tx.clear();
    return out;
  }
  static std::size_t count(const std::vector<protocol::Message>& ms, protocol::MessageType t) {
    return static_cast<std::size_t>(std::count_if(ms.begin(), ms.end(), [&](const auto& m) { return m.type() == t; }));
  }
  static const protocol::Message* find(const std::vector<protocol::Message>& ms, protocol::MessageType t) {
    for (const auto& m : ms)
      if (m.type() == t) return &m;
    return nullptr;
  }

  Rig rig;
  CaptureLink link;
  core::device::SimFlash flash;
  core::device::FlashAbStorage storage;
  core::device::DeviceIdentity identity{};
  core::device::Preset preset_;
  std::optional<core::device::Device> device;
  protocol::Encoder host{};
  protocol::Decoder decoder{};
};

}  // namespace compass::test
