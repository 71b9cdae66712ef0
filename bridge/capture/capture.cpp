// Reading and writing the capture format (CAPTURE.md).
#include "bridge/capture/capture.hpp"

#include <cerrno>
#include <cstring>

namespace compass::capture {

namespace {
constexpr std::uint32_t kMaxHeader = 1u << 16;
constexpr std::uint32_t kMaxRecord = 1u << 24;

void put_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_i64(std::uint8_t* p, std::int64_t value) {
  const auto v = static_cast<std::uint64_t>(value);
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint32_t get_u32(const std::uint8_t* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}
std::int64_t get_i64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return static_cast<std::int64_t>(v);
}
}  // namespace

bool CaptureWriter::open(const std::string& path, const std::string& header_json, std::string& error) {
  close();
  file_ = std::fopen(path.c_str(), "wbe");
  if (file_ == nullptr) {
    error = "cannot create " + path + ": " + std::strerror(errno);
    return false;
  }
  std::uint8_t head[16];
  std::memcpy(head, kCaptureMagic, 8);
  put_u32(head + 8, kCaptureVersion);
  put_u32(head + 12, static_cast<std::uint32_t>(header_json.size()));
  if (std::fwrite(head, 1, sizeof head, file_) != sizeof head ||
      (!header_json.empty() && std::fwrite(header_json.data(), 1, header_json.size(), file_) != header_json.size())) {
    error = "cannot write " + path + ": " + std::strerror(errno);
    close();
    return false;
  }
  bytes_ = sizeof head + header_json.size();
  return true;
}

bool CaptureWriter::write(CaptureRecordKind kind, std::int64_t host_ns, std::span<const std::uint8_t> data) {
  if (file_ == nullptr) return false;
  std::uint8_t head[16] = {};
  head[0] = static_cast<std::uint8_t>(kind);
  put_u32(head + 4, static_cast<std::uint32_t>(data.size()));
  put_i64(head + 8, host_ns);
  if (std::fwrite(head, 1, sizeof head, file_) != sizeof head ||
      (!data.empty() && std::fwrite(data.data(), 1, data.size(), file_) != data.size())) {
    ++errors_;
    return false;
  }
  bytes_ += sizeof head + data.size();
  return true;
}

void CaptureWriter::flush() {
  if (file_ != nullptr) std::fflush(file_);
}

void CaptureWriter::close() {
  if (file_ != nullptr) {
    std::fclose(file_);
    file_ = nullptr;
  }
}

CaptureReader::~CaptureReader() {
  if (file_ != nullptr) std::fclose(file_);
}

bool CaptureReader::open(const std::string& path, std::string& error) {
  file_ = std::fopen(path.c_str(), "rbe");
  if (file_ == nullptr) {
    error = "cannot open " + path + ": " + std::strerror(errno);
    return false;
  }
  std::uint8_t head[16];
  if (std::fread(head, 1, sizeof head, file_) != sizeof head || std::memcmp(head, kCaptureMagic, 8) != 0) {
    error = path + ": not a compassd capture file (bad magic)";
    return false;
  }
  if (get_u32(head + 8) != kCaptureVersion) {
    error = path + ": capture version " + std::to_string(get_u32(head + 8)) + " is not supported (expected 1)";
    return false;
  }
  const std::uint32_t len = get_u32(head + 12);
  if (len > kMaxHeader) {
    error = path + ": header of " + std::to_string(len) + " bytes is too long";
    return false;
  }
  header_json_.resize(len);
  if (len > 0 && std::fread(header_json_.data(), 1, len, file_) != len) {
    error = path + ": truncated header";
    return false;
  }
  offset_ = sizeof head + len;
  return true;
}

std::optional<CaptureRecord> CaptureReader::next() {
  if (file_ == nullptr || truncated_) return std::nullopt;
  std::uint8_t head[16];
  const std::size_t got = std::fread(head, 1, sizeof head, file_);
  if (got == 0) return std::nullopt;
  const std::uint64_t at = offset_;
  if (got != sizeof head) {
    error_ = "truncated record header at byte " + std::to_string(at) + " (" + std::to_string(got) + " of 16 bytes)";
    truncated_ = true;
    return std::nullopt;
  }
  CaptureRecord rec;
  rec.kind = static_cast<CaptureRecordKind>(head[0]);
  const std::uint32_t len = get_u32(head + 4);
  rec.host_ns = get_i64(head + 8);
  if (len > kMaxRecord || head[0] < 1 || head[0] > 3) {
    error_ = "corrupt record at byte " + std::to_string(at) + " (kind " + std::to_string(head[0]) + ", length " +
             std::to_string(len) + ")";
    truncated_ = true;
    return std::nullopt;
  }
  rec.data.resize(len);
  const std::size_t data = len > 0 ? std::fread(rec.data.data(), 1, len, file_) : 0;
  if (data != len) {
    error_ = "truncated record at byte " + std::to_string(at) + " (" + std::to_string(data) + " of " + std::to_string(len) +
             " data bytes)";
    truncated_ = true;
    return std::nullopt;
  }
  offset_ += sizeof head + len;
  return rec;
}

}  // namespace compass::capture
