// Level names and the journal or stderr sink of compassd's logger.
#include "service/logging.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/sinks/systemd_sink.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

namespace compass::service {

std::optional<spdlog::level::level_enum> parse_log_level(std::string name) {
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  using spdlog::level::level_enum;
  static const std::pair<const char*, level_enum> levels[] = {
      {"trace", level_enum::trace}, {"debug", level_enum::debug}, {"info", level_enum::info},
      {"warn", level_enum::warn},   {"error", level_enum::err},   {"critical", level_enum::critical},
      {"off", level_enum::off}};
  for (const auto& [n, level] : levels) {
    if (name == n) return level;
  }
  return std::nullopt;
}

bool is_journal_stream(const char* journal_stream, int fd) {
  if (journal_stream == nullptr) return false;
  unsigned long long dev = 0, ino = 0;
  char tail = 0;
  if (std::sscanf(journal_stream, "%llu:%llu%c", &dev, &ino, &tail) != 2) return false;
  struct stat st {};
  if (fstat(fd, &st) != 0) return false;
  return static_cast<unsigned long long>(st.st_dev) == dev && static_cast<unsigned long long>(st.st_ino) == ino;
}

void install_logger() {
  std::shared_ptr<spdlog::logger> logger;
  if (is_journal_stream(std::getenv("JOURNAL_STREAM"), STDERR_FILENO)) {
    // journald stamps and prioritises each entry itself: the message alone, the level as PRIORITY.
    logger = std::make_shared<spdlog::logger>("compassd", std::make_shared<spdlog::sinks::systemd_sink_mt>("compassd"));
  } else {
    logger = spdlog::stderr_color_mt("compassd");
    logger->set_pattern("%Y-%m-%d %H:%M:%S.%e %l: %v");
  }
  spdlog::set_default_logger(logger);
}

}  // namespace compass::service
