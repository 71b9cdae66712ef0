// The protocol decoder of one serial link with the link's own accounting: the decoder's counters
// (kept across reopens), reconnects, the receive load against the line capacity, the newest error
// (for DeviceStatus.last_error) and a readable description of the first error of each kind (so the
// caller can log it once, with context). compassd's device session runs its links through it.
#pragma once

#include "protocol/codec.hpp"

#include "compass.h"

#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <string>

namespace compass::bridge {

struct LinkDecoderSettings {
  uint32_t baud = 230400;              // line rate: capacity = baud / 10 bytes/s (8N1); 0: no line (TCP), load 0
  int64_t load_window_ns = 2'000'000'000;  // link load averaged over this window
};

// One kind of damage or oddity the decoder counts, as it is reported.
struct LinkErrorKind {
  uint64_t protocol::DecoderCounters::*counter;
  const char* tag;     // DeviceStatus.last_error's kind: "crc", "cobs", "framing", "sequence", "protocol"
  const char* what;    // one occurrence: "CRC-32C mismatch"
  const char* plural;  // in log lines: "CRC errors"
  bool damage;         // false for bytes before the first delimiter (attaching mid-stream is normal)
};
// Every kind, in the order one read's errors are noted: the last one is the newest.
std::span<const LinkErrorKind> link_error_kinds();

// The newest error of a read: its kind and how many of that kind so far.
struct LinkError {
  const LinkErrorKind* kind;
  uint64_t so_far;
};

class LinkDecoder {
 public:
  explicit LinkDecoder(LinkDecoderSettings settings = {}) : settings_(settings) {}

  // Feeds bytes read at host_receive_ns; sink(const protocol::Message&) per accepted frame.
  template <class Sink>
  void feed(std::span<const uint8_t> bytes, int64_t host_receive_ns, Sink&& sink) {
    account(bytes.size(), host_receive_ns);
    decoder_.feed(bytes.data(), bytes.size(), sink);
    note_errors();
  }

  // The connection ended (closed, lost): a partial frame is a truncated tail, the sequence history
  // goes; the next bytes start unsynchronised.
  void connection_ended();
  // The port was closed and opened again: connection_ended() and one more reconnect.
  void reconnected();
  // Line rate changed (e.g. the device reported another baud).
  void set_baud(uint32_t baud) { settings_.baud = baud; }

  const protocol::DecoderCounters& counters() const { return decoder_.counters(); }
  const protocol::FrameInfo& last_frame() const { return decoder_.last_frame(); }
  uint64_t reconnects() const { return reconnects_; }
  // Frames thrown away (CRC, COBS, short, oversize): each one cost a resynchronisation.
  uint64_t resyncs() const;
  // Received bytes per second over the window / (baud / 10); 0..1 (more means a wrong baud).
  double link_load(int64_t now_ns) const;

  // A description of each error kind's first occurrence, once: "CRC error in frame at byte 1234".
  // Returns nullopt when nothing new happened since the last call.
  std::optional<std::string> take_new_error();
  // The newest error description (for DeviceStatus.last_error), empty if none.
  const std::string& last_error() const { return last_error_; }
  // The newest damage (not the oddities) noted since the last call; nullopt when none.
  std::optional<LinkError> take_newest_error();

  // Fills DeviceStatus' link counters, link_load and last_error.
  void fill_status(compass_msg_DeviceStatus& status, int64_t now_ns) const;

 private:
  void account(size_t n, int64_t now_ns);
  void note_errors();

  LinkDecoderSettings settings_;
  protocol::Decoder decoder_;
  uint64_t reconnects_ = 0;
  struct Chunk {
    int64_t t_ns;
    size_t bytes;
  };
  std::deque<Chunk> window_;
  uint64_t window_bytes_ = 0;
  protocol::DecoderCounters seen_{};  // counters at the last note_errors()
  uint32_t reported_kinds_ = 0;       // bit per error kind already reported once
  std::optional<std::string> pending_;
  std::optional<LinkError> newest_;
  std::string last_error_;
};

}  // namespace compass::bridge
