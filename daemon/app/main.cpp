// rimud: see daemon/app/command_line.hpp for the modes, docs/daemon.md for the whole story.

#include <csignal>
#include <cstdio>
#include <iostream>

#include "daemon/app/command_line.hpp"
#include "daemon/app/live_daemon.hpp"
#include "daemon/app/replay_run.hpp"
#include "daemon/app/termination_signals.hpp"
#include "daemon/config/config_loader.hpp"
#include "daemon/config/config_render.hpp"
#include "daemon/config/unit_hints.hpp"
#include "daemon/pipeline/pipeline.hpp"

namespace {

using namespace rimu::daemon;

int check_config(const std::string& path) {
  try {
    const DaemonConfig config = load_config_file(path);
    // The layers' own checks too: what the loader accepts, they must run.
    const Pipeline pipeline(config);
    std::cout << effective_config_toml(config);
    // Settings that load but look typed in the wrong unit: the check still passes.
    for (const UnitHint& h : unit_hints(config)) std::cerr << config.origin << ": warning: " << h.message << "\n";
    return 0;
  } catch (const ConfigError& e) {
    std::cerr << e.what() << "\n";
    return kExitConfigError;
  }
}

int run(int argc, char** argv) {
  CommandLine cl;
  if (const std::optional<int> status = parse_command_line(argc, argv, cl)) return *status;
  if (cl.check_config_path) {
    // No handler to wait for: a check is ended by a signal as any command is.
    unblock_termination_signals();
    return check_config(*cl.check_config_path);
  }
  if (cl.replay_path) return run_replay(cl, stdout, std::cerr);
  DaemonConfig config;
  try {
    config = cl.config_path ? load_config_file(*cl.config_path) : embedded_default_config();
  } catch (const ConfigError& e) {
    std::cerr << e.what() << "\n";
    return kExitConfigError;
  }
  return run_daemon(config, cl);
}

}  // namespace

int main(int argc, char** argv) {
  // Past a file-size limit (systemd's LimitFSIZE=, ulimit -f) the kernel sends SIGXFSZ, whose
  // default action ends the process: the health monitor would die of its own recorder. Ignored,
  // the write fails with EFBIG instead, and the recorder counts and reports it (STATS).
  std::signal(SIGXFSZ, SIG_IGN);
  ignore_broken_pipes();
  // Before anything else: a SIGTERM while the configuration loads waits for the daemon's
  // handler (termination_signals.hpp) instead of killing it.
  block_termination_signals();
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "rimud: " << e.what() << "\n";
    return kExitSoftware;
  }
}
