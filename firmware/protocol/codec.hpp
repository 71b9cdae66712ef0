// Encoder and incremental decoder of the compassd wire protocol (PROTOCOL.md).
//
// Firmware: `Encoder enc; size_t n = enc.encode(raw_imu, t_dev_us, tx, sizeof tx);` writes one
// whole delimited frame (0x00, COBS(header, payload, CRC-32C), 0x00) and advances the sequence.
// Host:     `Decoder dec; dec.feed(bytes, n, [&](const Message& m) { ... }); dec.finish();`
// accepts chunks of any size and calls the sink once per accepted message; dec.counters() says
// what was rejected and why. No heap, no exceptions, no RTTI: the same code runs on both sides.
#pragma once

#include <cstddef>
#include <cstdint>

#include "protocol/messages.hpp"

namespace compass::protocol {

// ---------------------------------------------------------------------------------------------
// Payload serialisation (little-endian, packed, field by field as in PROTOCOL.md).

// Writes the payload of m (per m.header.type) into out. Returns the payload size, or 0 with
// *ok = false when the type is unknown or capacity is too small. (GET_INFO has size 0 and ok.)
std::size_t write_payload(const Message& m, std::uint8_t* out, std::size_t capacity, bool* ok);

enum class ParseResult : std::uint8_t { kOk, kUnknownType, kShortPayload };

// Reads a payload of the given type. Extra trailing bytes (fields appended by a newer minor
// version) are ignored; a payload shorter than the type's size is kShortPayload, except one of
// exactly the type's 1.0 size (minor0_payload_size: CALIBRATION, SET_CALIBRATION), which decodes
// with the fields 1.1 appended at their defaults.
ParseResult parse_payload(MessageType type, const std::uint8_t* payload, std::size_t size, Message* out);

// ---------------------------------------------------------------------------------------------
// Encoding

// Encodes m with its header exactly as given (version, seq, flags, time) as a delimited frame.
// Returns the number of bytes written (payload + 17, at most kMaxWireSize), 0 if it did not fit.
std::size_t encode_frame(const Message& m, std::uint8_t* out, std::size_t capacity);

// The wire size of a message (both delimiters included), 0 for an unknown type.
std::size_t wire_size(const Message& m);

// Stateful encoder for one direction: owns the sequence counter. The first frame it sends
// carries kHeaderFlagSeqRestart so a receiver does not count a reboot as a gap.
class Encoder {
 public:
  explicit Encoder(std::uint16_t first_seq = 0) : next_seq_(first_seq) {}

  template <typename T>
  std::size_t encode(const T& payload, std::uint32_t t_dev_us, std::uint8_t* out, std::size_t capacity,
                     std::uint8_t flags = 0) {
    Message m{};
    m.set(payload);
    return encode_message(&m, t_dev_us, flags, out, capacity);
  }

  // Fills m's header (version, seq, time, flags) and encodes it. The sequence advances only
  // when the frame was written, so a frame that did not fit leaves no gap.
  std::size_t encode_message(Message* m, std::uint32_t t_dev_us, std::uint8_t flags, std::uint8_t* out,
                             std::size_t capacity);

  std::uint16_t next_seq() const { return next_seq_; }

 private:
  std::uint16_t next_seq_;
  bool started_{false};
};

// ---------------------------------------------------------------------------------------------
// Decoding

struct DecoderCounters {
  std::uint64_t bytes{0};           // every byte fed
  std::uint64_t frames_ok{0};       // messages delivered
  std::uint64_t crc_errors{0};      // CRC-32C mismatch
  std::uint64_t cobs_errors{0};     // malformed COBS between two delimiters
  std::uint64_t short_frames{0};    // shorter than header + CRC, or payload shorter than its type
  std::uint64_t oversize{0};        // more than kMaxEncodedSize bytes between delimiters
  std::uint64_t unknown_type{0};    // valid frame of a type this version does not know (skipped)
  std::uint64_t bad_version{0};     // valid CRC, protocol major version not ours
  std::uint64_t seq_gaps{0};        // discontinuities of the sequence number
  std::uint64_t frames_lost{0};     // frames missing according to the sequence numbers
  std::uint64_t skipped_bytes{0};   // bytes before the first delimiter (attached mid-frame)
  std::uint64_t truncated_tail{0};  // a partial frame at finish()
};

// What the receiver knows about the frame just delivered (valid inside the sink).
struct FrameInfo {
  std::uint64_t offset{0};        // stream offset of the frame's first encoded byte
  std::uint16_t encoded_size{0};  // COBS bytes between the delimiters
  std::uint32_t lost_before{0};   // frames lost right before this one (per seq)
  bool seq_gap{false};            // a sequence discontinuity right before this frame
};

class Decoder {
 public:
  // Feed any number of bytes; sink(const Message&) is called for each accepted message, in order.
  template <typename Sink>
  void feed(const std::uint8_t* data, std::size_t size, Sink&& sink) {
    while (size > 0) {
      const std::size_t used = feed_until_message(data, size);
      data += used;
      size -= used;
      if (has_message_) {
        has_message_ = false;
        sink(static_cast<const Message&>(message_));
      }
    }
  }

  // Lower-level form: consumes bytes up to and including the delimiter that completes the next
  // accepted message (or all of them) and returns how many it consumed; then take_message().
  std::size_t feed_until_message(const std::uint8_t* data, std::size_t size);
  bool has_message() const { return has_message_; }
  const Message& take_message() {
    has_message_ = false;
    return message_;
  }

  // End of input: a partial frame left in the buffer counts as truncated_tail.
  void finish();

  // Forget the sequence history (e.g. after reopening the port); counters are kept.
  void reset_sequence() { have_seq_ = false; }

  const DecoderCounters& counters() const { return counters_; }
  const FrameInfo& last_frame() const { return last_frame_; }

 private:
  void end_of_frame();
  void track_sequence(const Header& h);

  std::uint8_t buffer_[kMaxEncodedSize]{};
  std::size_t fill_{0};
  std::uint64_t offset_{0};        // stream offset of the next byte
  std::uint64_t frame_offset_{0};  // offset of buffer_[0]
  bool synced_{false};             // a delimiter has been seen
  bool overflowing_{false};        // discarding an oversize frame until the next delimiter
  bool have_seq_{false};
  std::uint16_t expected_seq_{0};
  bool has_message_{false};
  DecoderCounters counters_{};
  FrameInfo last_frame_{};
  Message message_{};
};

}  // namespace compass::protocol
