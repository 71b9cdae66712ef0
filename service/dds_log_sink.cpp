// dds_set_log_sink into spdlog, rate-limited.
#include "service/dds_log_sink.hpp"

#include <dds/dds.h>
#include <dds/ddsrt/log.h>

#include <string>
#include <string_view>

#include "service/log_limiter.hpp"

namespace compass::service {

namespace {
spdlog::level::level_enum level_of(uint32_t priority) {
  if (priority & (DDS_LC_FATAL | DDS_LC_ERROR)) return spdlog::level::err;
  if (priority & DDS_LC_WARNING) return spdlog::level::warn;
  if (priority & DDS_LC_INFO) return spdlog::level::info;
  return spdlog::level::debug;
}

void sink(void*, const dds_log_data_t* data) {
  if (data == nullptr || data->message == nullptr) return;
  std::string_view text(data->message, data->size);
  // A message may start with Cyclone's own header ("1797488847.379830 [0] thread: "): spdlog
  // adds its own time. (hdrsize does not always describe what the message holds.)
  if (!text.empty() && text.front() >= '0' && text.front() <= '9') {
    const std::size_t bracket = text.find(" [");
    const std::size_t colon = text.find(": ", bracket == std::string_view::npos ? 0 : bracket);
    if (bracket != std::string_view::npos && colon != std::string_view::npos && bracket < 24) text.remove_prefix(colon + 2);
  }
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.remove_suffix(1);
  if (text.empty()) return;
  const std::string kind = std::string("cyclone:") + (data->file ? data->file : "?") + ":" + std::to_string(data->line);
  limited_log(level_of(data->priority), kind, "cyclone dds: {}", text);
}
}  // namespace

void install_dds_log_sink() {
  dds_set_log_sink(&sink, nullptr);
  // A profile's <Tracing> (compassd's own LAN and security profiles send warnings there, for the
  // programs that keep Cyclone's stderr) would print each warning a second time, raw, around this
  // log. Cyclone writes a line once when both sinks are the same function and argument; what only
  // the trace asks for (finer verbosity) arrives here as debug.
  dds_set_trace_sink(&sink, nullptr);
}

}  // namespace compass::service
