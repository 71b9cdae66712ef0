#include "protocol/codec.hpp"

#include <type_traits>

#include "protocol/cobs.hpp"
#include "protocol/crc32c.hpp"

namespace compass::protocol {
namespace {

// One field list per message, shared by the writer and the reader, so the two cannot disagree.
// Writer and Reader are "archives": operator() moves one scalar, array() a fixed array.
class Writer {
 public:
  Writer(std::uint8_t* out, std::size_t capacity) : out_(out), capacity_(capacity) {}

  template <typename T>
  void operator()(T& value) {
    if constexpr (std::is_enum_v<T>) {
      auto raw = static_cast<std::underlying_type_t<T>>(value);
      (*this)(raw);
    } else if constexpr (std::is_same_v<T, float>) {
      std::uint32_t bits;
      __builtin_memcpy(&bits, &value, sizeof bits);
      (*this)(bits);
    } else if constexpr (std::is_same_v<T, char>) {
      auto raw = static_cast<std::uint8_t>(value);
      (*this)(raw);
    } else {
      static_assert(std::is_integral_v<T>);
      using U = std::make_unsigned_t<T>;
      const U u = static_cast<U>(value);
      if (size_ + sizeof(T) > capacity_) {
        ok_ = false;
        return;
      }
      for (std::size_t i = 0; i < sizeof(T); ++i) out_[size_++] = static_cast<std::uint8_t>(u >> (8 * i));
    }
  }
  template <typename T, std::size_t N>
  void array(T (&values)[N]) {
    for (auto& v : values) (*this)(v);
  }
  bool more() const { return true; }  // a writer always writes the whole current layout
  void text(Text& t) {
    const std::size_t n = t.length <= kMaxTextSize ? t.length : kMaxTextSize;
    for (std::size_t i = 0; i < n; ++i) (*this)(t.text[i]);
  }

  std::size_t size() const { return size_; }
  bool ok() const { return ok_; }

 private:
  std::uint8_t* out_;
  std::size_t capacity_;
  std::size_t size_{0};
  bool ok_{true};
};

class Reader {
 public:
  Reader(const std::uint8_t* in, std::size_t size) : in_(in), size_(size) {}

  template <typename T>
  void operator()(T& value) {
    if constexpr (std::is_enum_v<T>) {
      std::underlying_type_t<T> raw{};
      (*this)(raw);
      value = static_cast<T>(raw);  // unknown enum values are kept, not guessed at
    } else if constexpr (std::is_same_v<T, float>) {
      std::uint32_t bits{};
      (*this)(bits);
      __builtin_memcpy(&value, &bits, sizeof bits);
    } else if constexpr (std::is_same_v<T, char>) {
      std::uint8_t raw{};
      (*this)(raw);
      value = static_cast<char>(raw);
    } else {
      static_assert(std::is_integral_v<T>);
      using U = std::make_unsigned_t<T>;
      if (read_ + sizeof(T) > size_) {
        ok_ = false;
        value = 0;
        return;
      }
      U u = 0;
      for (std::size_t i = 0; i < sizeof(T); ++i) u = static_cast<U>(u | (static_cast<U>(in_[read_++]) << (8 * i)));
      value = static_cast<T>(u);
    }
  }
  template <typename T, std::size_t N>
  void array(T (&values)[N]) {
    for (auto& v : values) (*this)(v);
  }
  // False at the end of an older (shorter) layout: the fields a later minor appended are absent.
  bool more() const { return read_ < size_; }
  void text(Text& t) {
    const std::size_t left = size_ - read_;
    const std::size_t n = left <= kMaxTextSize ? left : kMaxTextSize;
    for (std::size_t i = 0; i < n; ++i) t.text[i] = static_cast<char>(in_[read_++]);
    for (std::size_t i = n; i < kMaxTextSize; ++i) t.text[i] = 0;
    t.length = static_cast<std::uint8_t>(n);
  }

  bool ok() const { return ok_; }

 private:
  const std::uint8_t* in_;
  std::size_t size_;
  std::size_t read_{0};
  bool ok_{true};
};

template <typename A>
void fields(A& a, Rates& r) {
  a(r.imu_rate_chz);
  a(r.mag_rate_chz);
  a(r.attitude_rate_chz);
  a(r.environment_rate_chz);
  a(r.status_rate_chz);
  a(r.info_period_ms);
}

template <typename A>
void fields(A& a, CalibrationModel& c) {
  a(c.calibration_id);
  a.array(c.hard_iron_ut);
  a.array(c.soft_iron);
  a.array(c.mag_to_imu_wxyz);
  a.array(c.gyro_bias_rad_s);
  a.array(c.acc_bias_m_s2);
  a.array(c.acc_scale);
  a(c.fit_residual_ut);
  a(c.coverage);
  if (!a.more()) return;  // a 1.0 payload ends here; the 1.1 fields keep their defaults
  a.array(c.acc_misalignment);
  a.array(c.gyro_matrix);
  a.array(c.acc_bias_tempco_m_s2_per_c);
  a.array(c.gyro_bias_tempco_rad_s_per_c);
  a(c.reference_temperature_c);
}

template <typename A>
void fields(A& a, DeviceInfo& m) {
  a(m.proto_major);
  a(m.proto_minor);
  a(m.fw_major);
  a(m.fw_minor);
  a(m.fw_patch);
  a(m.fw_build_id);
  a.array(m.uid);
  a(m.boot_counter);
  a(m.reset_cause);
  a(m.imu_chip_id);
  a(m.imu_revision);
  a(m.mag_chip_id);
  a(m.baro_chip_id);
  a(m.acc_full_scale_m_s2);
  a(m.gyro_full_scale_rad_s);
  a(m.mag_full_scale_ut);
  a(m.acc_m_s2_per_count);
  a(m.gyro_rad_s_per_count);
  a(m.imu_temp_c_per_count);
  a(m.mag_ut_per_count);
  a(m.mag_temp_c_per_count);
  a(m.pressure_pa_per_count);
  a(m.baro_temp_c_per_count);
  fields(a, m.rates);
  a(m.estimator_id);
  a(m.uart_baud);
  a(m.calibration_id);
}

template <typename A>
void fields(A& a, RawImu& m) {
  a.array(m.acc_counts);
  a.array(m.gyro_counts);
  a(m.temp_counts);
  a(m.saturation);
}

template <typename A>
void fields(A& a, RawMag& m) {
  a.array(m.mag_counts);
  a(m.temp_counts);
  a(m.status);
}

template <typename A>
void fields(A& a, Environment& m) {
  a(m.pressure_counts);
  a(m.temp_counts);
  a(m.valid);
}

template <typename A>
void fields(A& a, Attitude& m) {
  a.array(m.q_counts);
  a(m.estimator_id);
  a(m.flags);
  a(m.heading_accuracy_counts);
}

template <typename A>
void fields(A& a, Status& m) {
  a(m.uptime_us);
  a(m.loop_load_permyriad);
  a(m.sensor_health);
  a(m.i2c_errors_imu);
  a(m.i2c_errors_mag);
  a(m.i2c_errors_baro);
  a(m.dropped_samples);
  a(m.tx_frames_dropped);
  a(m.rx_frames_rejected);
  a(m.calibration_state);
  a(m.self_test);
}

template <typename A>
void fields(A& a, Calibration& m) { fields(a, m.model); }

template <typename A>
void fields(A& a, Ack& m) {
  a(m.command_seq);
  a(m.command_type);
  a(m.result);
}

template <typename A>
void fields(A& a, Nack& m) {
  a(m.command_seq);
  a(m.command_type);
  a(m.result);
}

template <typename A>
void fields(A& a, TimeSyncReply& m) {
  a(m.host_time_us);
  a(m.device_rx_us);
  a(m.device_tx_us);
}

template <typename A>
void fields(A& a, Text& m) {
  a(m.severity);
  a.text(m);
}

template <typename A>
void fields(A&, GetInfo&) {}

template <typename A>
void fields(A& a, SetRates& m) { fields(a, m.rates); }

template <typename A>
void fields(A& a, SetEstimator& m) { a(m.estimator_id); }

template <typename A>
void fields(A& a, StartCalibration& m) {
  a(m.kind);
  a(m.duration_s);
}

template <typename A>
void fields(A& a, SetCalibration& m) { fields(a, m.model); }

template <typename A>
void fields(A& a, SaveParams& m) { a(m.magic); }

template <typename A>
void fields(A& a, Reboot& m) {
  a(m.magic);
  a(m.mode);
}

template <typename A>
void fields(A& a, TimeSync& m) { a(m.host_time_us); }

// Calls f(T*) with the payload member that the type tag selects; false for an unknown type.
template <typename F>
bool visit(MessageType type, Message::Payload& p, F&& f) {
  switch (type) {
    case MessageType::kDeviceInfo: f(&p.device_info); return true;
    case MessageType::kRawImu: f(&p.raw_imu); return true;
    case MessageType::kRawMag: f(&p.raw_mag); return true;
    case MessageType::kEnvironment: f(&p.environment); return true;
    case MessageType::kAttitude: f(&p.attitude); return true;
    case MessageType::kStatus: f(&p.status); return true;
    case MessageType::kCalibration: f(&p.calibration); return true;
    case MessageType::kAck: f(&p.ack); return true;
    case MessageType::kNack: f(&p.nack); return true;
    case MessageType::kTimeSyncReply: f(&p.time_sync_reply); return true;
    case MessageType::kText: f(&p.text); return true;
    case MessageType::kGetInfo: f(&p.get_info); return true;
    case MessageType::kSetRates: f(&p.set_rates); return true;
    case MessageType::kSetEstimator: f(&p.set_estimator); return true;
    case MessageType::kStartCalibration: f(&p.start_calibration); return true;
    case MessageType::kSetCalibration: f(&p.set_calibration); return true;
    case MessageType::kSaveParams: f(&p.save_params); return true;
    case MessageType::kReboot: f(&p.reboot); return true;
    case MessageType::kTimeSync: f(&p.time_sync); return true;
  }
  return false;
}

void put_header(std::uint8_t* out, const Header& h) {
  out[0] = h.proto_major;
  out[1] = h.proto_minor;
  out[2] = static_cast<std::uint8_t>(h.type);
  out[3] = h.flags;
  out[4] = static_cast<std::uint8_t>(h.seq);
  out[5] = static_cast<std::uint8_t>(h.seq >> 8);
  for (int i = 0; i < 4; ++i) out[6 + i] = static_cast<std::uint8_t>(h.t_dev_us >> (8 * i));
}

Header get_header(const std::uint8_t* in) {
  Header h;
  h.proto_major = in[0];
  h.proto_minor = in[1];
  h.type = static_cast<MessageType>(in[2]);
  h.flags = in[3];
  h.seq = static_cast<std::uint16_t>(in[4] | (in[5] << 8));
  h.t_dev_us = static_cast<std::uint32_t>(in[6]) | (static_cast<std::uint32_t>(in[7]) << 8) |
               (static_cast<std::uint32_t>(in[8]) << 16) | (static_cast<std::uint32_t>(in[9]) << 24);
  return h;
}

}  // namespace

const char* message_type_name(MessageType type) {
  const char* name = nullptr;
  Message::Payload scratch{};
  visit(type, scratch, [&](auto* p) { name = MessageTraits<std::remove_pointer_t<decltype(p)>>::name; });
  return name;
}

bool known_payload_size(MessageType type, std::size_t* size) {
  Message::Payload scratch{};
  return visit(type, scratch,
               [&](auto* p) { *size = MessageTraits<std::remove_pointer_t<decltype(p)>>::payload_size; });
}

bool minor0_payload_size(MessageType type, std::size_t* size) {
  Message::Payload scratch{};
  return visit(type, scratch,
               [&](auto* p) { *size = MessageTraits<std::remove_pointer_t<decltype(p)>>::minor0_payload_size; });
}

std::size_t write_payload(const Message& m, std::uint8_t* out, std::size_t capacity, bool* ok) {
  Writer w(out, capacity);
  // The writer only reads the fields; fields() takes them by reference for the shared list.
  auto& payload = const_cast<Message::Payload&>(m.payload);
  const bool known = visit(m.header.type, payload, [&](auto* p) { fields(w, *p); });
  *ok = known && w.ok();
  return *ok ? w.size() : 0;
}

ParseResult parse_payload(MessageType type, const std::uint8_t* payload, std::size_t size, Message* out) {
  std::size_t need = 0;
  if (!known_payload_size(type, &need)) return ParseResult::kUnknownType;
  if (size < need) {
    // A 1.0 sender's payload of a type that 1.1 extended: exactly the old size decodes, the
    // appended fields keep their defaults. Anything else short is malformed (no sender makes it).
    std::size_t old_size = need;
    minor0_payload_size(type, &old_size);
    if (size != old_size || old_size == need) return ParseResult::kShortPayload;
  }
  Reader r(payload, size);
  visit(type, out->payload, [&](auto* p) {
    *p = {};
    fields(r, *p);
  });
  out->header.type = type;
  return r.ok() ? ParseResult::kOk : ParseResult::kShortPayload;
}

std::size_t encode_frame(const Message& m, std::uint8_t* out, std::size_t capacity) {
  std::uint8_t raw[kMaxFrameSize];
  put_header(raw, m.header);
  bool ok = false;
  const std::size_t payload_size = write_payload(m, raw + kHeaderSize, kMaxPayloadSize, &ok);
  if (!ok) return 0;
  const std::size_t body = kHeaderSize + payload_size;
  const std::uint32_t crc = crc32c(raw, body);
  for (int i = 0; i < 4; ++i) raw[body + i] = static_cast<std::uint8_t>(crc >> (8 * i));
  const std::size_t frame = body + kCrcSize;
  if (capacity < frame + 3) return 0;
  out[0] = 0;
  const std::size_t encoded = cobs_encode(raw, frame, out + 1, capacity - 2);
  if (encoded == 0) return 0;
  out[1 + encoded] = 0;
  return encoded + 2;
}

std::size_t wire_size(const Message& m) {
  std::uint8_t scratch[kMaxPayloadSize];
  bool ok = false;
  const std::size_t n = write_payload(m, scratch, sizeof scratch, &ok);
  return ok ? n + kWireOverhead : 0;
}

std::size_t Encoder::encode_message(Message* m, std::uint32_t t_dev_us, std::uint8_t flags, std::uint8_t* out,
                                    std::size_t capacity) {
  m->header.proto_major = kProtoMajor;
  m->header.proto_minor = kProtoMinor;
  m->header.seq = next_seq_;
  m->header.t_dev_us = t_dev_us;
  m->header.flags = static_cast<std::uint8_t>(flags | (started_ ? 0 : kHeaderFlagSeqRestart));
  const std::size_t n = encode_frame(*m, out, capacity);
  if (n != 0) {
    ++next_seq_;
    started_ = true;
  }
  return n;
}

// ---------------------------------------------------------------------------------------------

std::size_t Decoder::feed_until_message(const std::uint8_t* data, std::size_t size) {
  std::size_t i = 0;
  while (i < size) {
    const std::uint8_t b = data[i++];
    ++offset_;
    ++counters_.bytes;
    if (b == 0) {
      if (!synced_) {
        synced_ = true;
      } else if (overflowing_) {
        overflowing_ = false;
      } else if (fill_ > 0) {
        end_of_frame();
      }
      fill_ = 0;
      frame_offset_ = offset_;
      if (has_message_) return i;
      continue;
    }
    if (!synced_) {
      ++counters_.skipped_bytes;
      continue;
    }
    if (overflowing_) continue;
    if (fill_ == kMaxEncodedSize) {
      ++counters_.oversize;
      overflowing_ = true;
      fill_ = 0;
      continue;
    }
    buffer_[fill_++] = b;
  }
  return i;
}

void Decoder::finish() {
  if (synced_ && (fill_ > 0 || overflowing_)) ++counters_.truncated_tail;
  fill_ = 0;
  overflowing_ = false;
  synced_ = false;  // a new stream starts unsynchronised
}

void Decoder::end_of_frame() {
  std::size_t size = 0;
  if (!cobs_decode(buffer_, fill_, buffer_, &size)) {
    ++counters_.cobs_errors;
    return;
  }
  if (size < kHeaderSize + kCrcSize) {
    ++counters_.short_frames;
    return;
  }
  const std::size_t body = size - kCrcSize;
  const std::uint32_t sent = static_cast<std::uint32_t>(buffer_[body]) |
                             (static_cast<std::uint32_t>(buffer_[body + 1]) << 8) |
                             (static_cast<std::uint32_t>(buffer_[body + 2]) << 16) |
                             (static_cast<std::uint32_t>(buffer_[body + 3]) << 24);
  if (crc32c(buffer_, body) != sent) {
    ++counters_.crc_errors;
    return;
  }
  const Header h = get_header(buffer_);
  if (h.proto_major != kProtoMajor) {
    ++counters_.bad_version;
    return;
  }
  // The sequence runs across all types, so even a frame we cannot parse moves it on.
  const std::uint64_t gaps_before = counters_.seq_gaps;
  const std::uint64_t lost_before = counters_.frames_lost;
  track_sequence(h);
  const ParseResult r = parse_payload(h.type, buffer_ + kHeaderSize, body - kHeaderSize, &message_);
  if (r == ParseResult::kUnknownType) {
    ++counters_.unknown_type;
    return;
  }
  if (r == ParseResult::kShortPayload) {
    ++counters_.short_frames;
    return;
  }
  message_.header = h;
  last_frame_.offset = frame_offset_;
  last_frame_.encoded_size = static_cast<std::uint16_t>(fill_);
  last_frame_.seq_gap = counters_.seq_gaps != gaps_before;
  last_frame_.lost_before = static_cast<std::uint32_t>(counters_.frames_lost - lost_before);
  ++counters_.frames_ok;
  has_message_ = true;
}

void Decoder::track_sequence(const Header& h) {
  if (have_seq_ && !(h.flags & kHeaderFlagSeqRestart) && h.seq != expected_seq_) {
    ++counters_.seq_gaps;
    const std::uint16_t ahead = static_cast<std::uint16_t>(h.seq - expected_seq_);
    // Less than half the sequence space ahead: that many frames went missing. Further "ahead"
    // is really a step back (a restart whose first frame was lost): a gap of unknown size.
    if (ahead < 0x8000u) counters_.frames_lost += ahead;
  }
  have_seq_ = true;
  expected_seq_ = static_cast<std::uint16_t>(h.seq + 1);
}

}  // namespace compass::protocol
