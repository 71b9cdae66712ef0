// compassd's logger: the level names it accepts, and where the lines go. Under systemd (stderr is
// the journal stream named by $JOURNAL_STREAM) each line goes to the journal with the priority of
// its level, so `journalctl -p warning -u compassd` shows warnings and worse; elsewhere to stderr.
#pragma once

#include <spdlog/common.h>

#include <optional>
#include <string>

namespace compass::service {

// The documented names, case-insensitively.
inline constexpr const char* kLogLevelNames = "trace, debug, info, warn, error, critical, off";
std::optional<spdlog::level::level_enum> parse_log_level(std::string name);

// True when fd is the stream $JOURNAL_STREAM ("DEVICE:INODE") names: systemd connected it to journald.
bool is_journal_stream(const char* journal_stream, int fd);

// Installs the default logger "compassd": the journal sink when stderr is the journal, else stderr.
void install_logger();

}  // namespace compass::service
