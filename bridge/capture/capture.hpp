// Capture files: the raw bytes of one device link with the host time each chunk was read, plus the
// bytes compassd sent and link events, so compass-replay can feed a recording back through a pty
// with its original timing. Format in CAPTURE.md beside this file (little-endian, append-only records).
// Its own small library (compass_capture): compassd writes captures, compass-replay reads them.
#pragma once

#include <cstdint>
#include <cstdio>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace compass::capture {

inline constexpr char kCaptureMagic[8] = {'C', 'C', 'A', 'P', 'T', 'U', 'R', '1'};
inline constexpr std::uint32_t kCaptureVersion = 1;

enum class CaptureRecordKind : std::uint8_t {
  kRx = 1,     // bytes read from the device
  kTx = 2,     // bytes compassd wrote to the device
  kEvent = 3,  // link event, UTF-8 text ("opened", "closed: end of file", …)
};

struct CaptureRecord {
  CaptureRecordKind kind = CaptureRecordKind::kRx;
  std::int64_t host_ns = 0;  // CLOCK_REALTIME when the read completed / the write was queued
  std::vector<std::uint8_t> data;
};

class CaptureWriter {
 public:
  CaptureWriter() = default;
  CaptureWriter(const CaptureWriter&) = delete;
  CaptureWriter& operator=(const CaptureWriter&) = delete;
  ~CaptureWriter() { close(); }

  // Creates `path` (truncating) and writes the header; `header_json` describes the source.
  bool open(const std::string& path, const std::string& header_json, std::string& error);
  bool write(CaptureRecordKind kind, std::int64_t host_ns, std::span<const std::uint8_t> data);
  void flush();
  void close();
  bool is_open() const { return file_ != nullptr; }
  std::uint64_t bytes_written() const { return bytes_; }
  std::uint64_t write_errors() const { return errors_; }

 private:
  std::FILE* file_ = nullptr;
  std::uint64_t bytes_ = 0;
  std::uint64_t errors_ = 0;
};

class CaptureReader {
 public:
  CaptureReader() = default;
  CaptureReader(const CaptureReader&) = delete;
  CaptureReader& operator=(const CaptureReader&) = delete;
  ~CaptureReader();

  bool open(const std::string& path, std::string& error);
  const std::string& header_json() const { return header_json_; }
  // The next record; nullopt at the end. A truncated or corrupt record ends the file
  // (truncated() = true, error() says what and at which byte offset).
  std::optional<CaptureRecord> next();
  bool truncated() const { return truncated_; }
  const std::string& error() const { return error_; }

 private:
  std::FILE* file_ = nullptr;
  std::string header_json_;
  bool truncated_ = false;
  std::string error_;
  std::uint64_t offset_ = 0;  // of the next record
};

}  // namespace compass::capture
