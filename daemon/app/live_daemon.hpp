#pragma once
// The daemon proper: the configured sources, the pipeline, the health socket, the recorder,
// systemd's notify/watchdog and the signals, all on one io_context in one thread (the
// recorder's disk I/O and the log lines have threads of their own: it never waits on them).
//   SIGTERM, SIGINT: clean shutdown (sources closed, final HEALTH journalled, recorder
//                    drained and synced, socket removed), exit 0.
//   SIGHUP:          the recorder reopens its files (after logrotate); the configuration
//                    file is read again and a change is reported (it applies at restart).

#include <optional>
#include <string>

#include "daemon/app/command_line.hpp"
#include "daemon/config/daemon_config.hpp"

namespace rimu::daemon {

int run_daemon(const DaemonConfig& config, const CommandLine& command_line);

}  // namespace rimu::daemon
