#include "bridge/link_decoder.hpp"

#include "bridge/fixed_string.hpp"

#include <algorithm>
#include <cstring>

namespace compass::bridge {

namespace {
using C = protocol::DecoderCounters;
constexpr LinkErrorKind kKinds[] = {
    {&C::skipped_bytes, "framing", "bytes before the first frame delimiter (attached mid-frame)",
     "bytes before the first frame delimiter", false},
    {&C::truncated_tail, "framing", "partial frame at the end of a connection", "partial frames at the end of a connection",
     true},
    {&C::seq_gaps, "sequence", "frames lost", "sequence gaps", true},
    {&C::unknown_type, "protocol", "frame of an unknown message type", "unknown message types", true},
    {&C::bad_version, "protocol", "frame of another protocol major version", "frames of another protocol version", true},
    {&C::short_frames, "framing", "frame shorter than its header and CRC", "short frames", true},
    {&C::oversize, "framing", "oversize frame (no delimiter within the bound)", "oversize frames", true},
    {&C::cobs_errors, "cobs", "malformed COBS frame", "COBS errors", true},
    {&C::crc_errors, "crc", "CRC-32C mismatch", "CRC errors", true},
};
}  // namespace

std::span<const LinkErrorKind> link_error_kinds() { return kKinds; }

void LinkDecoder::connection_ended() {
  decoder_.finish();  // a partial frame from before the reopen is a truncated tail, not garbage
  decoder_.reset_sequence();
  note_errors();
}

void LinkDecoder::reconnected() {
  ++reconnects_;
  connection_ended();
}

uint64_t LinkDecoder::resyncs() const {
  const auto& c = decoder_.counters();
  return c.crc_errors + c.cobs_errors + c.short_frames + c.oversize;
}

void LinkDecoder::account(size_t n, int64_t now_ns) {
  window_.push_back({now_ns, n});
  window_bytes_ += n;
  while (!window_.empty() && window_.front().t_ns < now_ns - settings_.load_window_ns) {
    window_bytes_ -= window_.front().bytes;
    window_.pop_front();
  }
}

double LinkDecoder::link_load(int64_t now_ns) const {
  if (settings_.baud == 0) return 0.0;
  uint64_t bytes = 0;
  for (const auto& c : window_)
    if (c.t_ns >= now_ns - settings_.load_window_ns) bytes += c.bytes;
  const double seconds = static_cast<double>(settings_.load_window_ns) * 1e-9;
  return static_cast<double>(bytes) / seconds / (settings_.baud / 10.0);
}

void LinkDecoder::note_errors() {
  const auto& c = decoder_.counters();
  const uint64_t offset = decoder_.last_frame().offset;
  for (unsigned i = 0; i < std::size(kKinds); ++i) {
    const LinkErrorKind& k = kKinds[i];
    const uint64_t now = c.*k.counter;
    if (now == seen_.*k.counter) continue;
    if (k.damage) newest_ = LinkError{&k, now};
    last_error_ = std::string(k.what) + " (" + std::to_string(now) + " so far, near byte " +
                  std::to_string(offset) + " of the stream)";
    if (!(reported_kinds_ & (1u << i))) {
      reported_kinds_ |= 1u << i;
      pending_ = pending_ ? *pending_ + "; " + last_error_ : last_error_;
    }
  }
  seen_ = c;
}

std::optional<LinkError> LinkDecoder::take_newest_error() {
  std::optional<LinkError> out;
  out.swap(newest_);
  return out;
}

std::optional<std::string> LinkDecoder::take_new_error() {
  std::optional<std::string> out;
  out.swap(pending_);
  return out;
}

void LinkDecoder::fill_status(compass_msg_DeviceStatus& s, int64_t now_ns) const {
  const auto& c = decoder_.counters();
  s.bytes_received = c.bytes;
  s.frames_ok = c.frames_ok;
  s.crc_errors = c.crc_errors;
  s.cobs_errors = c.cobs_errors;
  s.resyncs = resyncs();
  s.sequence_gaps = c.seq_gaps;
  s.frames_lost = c.frames_lost;
  s.unknown_types = c.unknown_type;
  s.bad_versions = c.bad_version;
  s.short_frames = c.short_frames;
  s.reconnects = reconnects_;
  s.link_load = link_load(now_ns);
  copy_string(s.last_error, last_error_);
}

}  // namespace compass::bridge
