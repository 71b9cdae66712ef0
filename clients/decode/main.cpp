// compass-decode [FILE|-]: decodes a compassd protocol byte stream (a file, or stdin for "-" or
// no argument). stdout: one JSON object per accepted message, one per line, nothing else.
// stderr: one JSON line of decoder counters at the end. Exit 0 on any stream content, 2 when the
// input cannot be read, 64 on a usage error.
#include <fcntl.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "clients/decode/message_json.hpp"
#include "compass/version.hpp"
#include "protocol/time_unwrap.hpp"

namespace {

using namespace compass;

constexpr int kExitUnreadable = 2;
constexpr int kExitUsage = 64;

std::string dump(const decode::Json& j) {
  // Invalid UTF-8 in TEXT is replaced, never fatal: the stream is outside input.
  return j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

class StreamPrinter {
 public:
  void on_message(const protocol::Message& m, const protocol::FrameInfo& frame) {
    if (m.header.flags & protocol::kHeaderFlagSeqRestart) time_.reset();  // the device rebooted
    if (auto* info = m.get<protocol::DeviceInfo>()) {
      if (info_ && info_->boot_counter != info->boot_counter) time_.reset();
      info_ = *info;
    }
    if (auto* status = m.get<protocol::Status>()) time_.anchor(status->uptime_us);
    decode::ReceiverState rx;
    rx.offset = frame.offset;
    rx.t_dev_us_unwrapped = time_.unwrap(m.header.t_dev_us);
    rx.time_anchored = time_.anchored();
    rx.lost_before = frame.lost_before;
    rx.seq_gap = frame.seq_gap;
    out_ += dump(decode::message_to_json(m, info_, rx));
    out_ += '\n';
    if (out_.size() > (1u << 16)) flush();
  }

  void flush() {
    if (!out_.empty()) std::fwrite(out_.data(), 1, out_.size(), stdout);
    out_.clear();
    std::fflush(stdout);
  }

 private:
  std::optional<protocol::DeviceInfo> info_;
  protocol::DeviceTimeUnwrapper time_;
  std::string out_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"compass-decode: decodes a compassd protocol byte stream into JSON lines"};
  app.name("compass-decode");
  app.set_version_flag("--version", std::string("compass-decode ") + kVersion);
  app.footer("stdout: one JSON object per accepted message, one per line; stderr: one JSON object of decoder\n"
             "counters at the end. Exit status: 0 on any stream content, 2 when the input cannot be read,\n"
             "64 on a usage error.");
  std::string path = "-";
  app.add_option("FILE", path, "a recorded stream (e.g. compass-sim --link stdout > FILE); - or none: stdin");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kExitUsage;
  }

  const int fd = path == "-" ? STDIN_FILENO : ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    std::fprintf(stderr, "compass-decode: cannot open '%s': %s\n", path.c_str(), std::strerror(errno));
    return kExitUnreadable;
  }

  protocol::Decoder decoder;
  StreamPrinter printer;
  std::vector<std::uint8_t> buf(1 << 16);
  int status = 0;
  for (;;) {
    const ssize_t n = ::read(fd, buf.data(), buf.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      std::fprintf(stderr, "compass-decode: cannot read '%s': %s\n", path.c_str(), std::strerror(errno));
      status = kExitUnreadable;
      break;
    }
    if (n == 0) break;
    decoder.feed(buf.data(), static_cast<std::size_t>(n),
                 [&](const protocol::Message& m) { printer.on_message(m, decoder.last_frame()); });
  }
  if (fd != STDIN_FILENO) ::close(fd);
  if (status == kExitUnreadable && decoder.counters().bytes == 0) return status;  // nothing was read at all
  decoder.finish();
  printer.flush();
  const std::string counters = dump(decode::counters_to_json(decoder.counters())) + "\n";
  std::fputs(counters.c_str(), stderr);
  return status;
}
