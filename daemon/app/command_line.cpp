#include "daemon/app/command_line.hpp"

#include <iostream>

#include <CLI/CLI.hpp>

#ifndef RIMUD_VERSION
#define RIMUD_VERSION "unknown"
#endif

namespace rimu::daemon {

std::optional<int> parse_command_line(int argc, const char* const* argv, CommandLine& out) {
  CLI::App app{"rimud: redundant IMU health daemon (parity-space FDI over SocketCAN or slcan)", "rimud"};
  app.set_version_flag("--version", std::string("rimud ") + RIMUD_VERSION);
  std::string config_path;
  std::string check_path;
  std::string replay_path;
  std::string speed = "1";
  std::string socket_path;
  auto* config_opt = app.add_option("--config", config_path, "configuration file (TOML, docs/configuration.md)");
  auto* check_opt = app.add_option("--check-config", check_path,
                                   "validate FILE and print its effective configuration; exit 78 if bad");
  auto* replay_opt = app.add_option("--replay", replay_path,
                                    "run the pipeline on a candump log (or play back a health journal); "
                                    "the health timeline goes to stdout as JSON Lines");
  auto* speed_opt =
      app.add_option("--speed", speed, "replay pace: 1 = as recorded, N = N times faster, max")->needs(replay_opt);
  auto* socket_opt = app.add_option("--socket", socket_path, "health socket path (replay: serve this socket too)");
  auto* hold_opt = app.add_flag("--hold", out.hold, "replay: keep serving the socket after the log ends, until SIGTERM")
                       ->needs(replay_opt)
                       ->needs(socket_opt);
  std::string epoch_csv_path;
  auto* epoch_csv_opt =
      app.add_option("--epoch-csv", epoch_csv_path,
                     "replay: also write every epoch (states, fault and bias estimates, detection statistics) "
                     "as CSV to FILE")
          ->needs(replay_opt);
  check_opt->excludes(replay_opt)->excludes(config_opt)->excludes(socket_opt);
  (void)hold_opt;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int status = app.exit(e, std::cout, std::cerr);
    return status == 0 ? 0 : kExitUsage;
  }
  if (*config_opt) out.config_path = config_path;
  if (*check_opt) out.check_config_path = check_path;
  if (*replay_opt) out.replay_path = replay_path;
  if (*socket_opt) out.socket_path = socket_path;
  if (*epoch_csv_opt) out.epoch_csv_path = epoch_csv_path;
  if (*speed_opt) {
    try {
      out.speed = replay::ReplaySpeed::parse(speed);
    } catch (const std::invalid_argument& e) {
      std::cerr << "rimud: " << e.what() << "\n";
      return kExitUsage;
    }
  }
  return std::nullopt;
}

}  // namespace rimu::daemon
