// Cyclone DDS's own log lines (failed handshakes, configuration warnings, ...) through compassd's
// logging: to spdlog (so to journald under systemd) with the per-kind limits of peer_log_limiter(),
// the kind being the line of Cyclone's source that wrote it. A stranger failing its handshake a
// few times a second then costs a few lines and a count, not a line each time on stderr.
#pragma once

namespace compass::service {

// Installs the sink for the whole process (before the first participant, to catch its start-up).
void install_dds_log_sink();

}  // namespace compass::service
