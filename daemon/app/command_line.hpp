#pragma once
// rimud's command line (CLI11):
//   rimud [--config FILE] [--socket PATH]                  the daemon
//   rimud --check-config FILE                              validate, print the effective configuration
//   rimud --replay LOG [--speed 1|N|max] [--config FILE] [--socket PATH [--hold]] [--epoch-csv FILE]

#include <optional>
#include <string>

#include "replay/log_replay.hpp"

namespace rimu::daemon {

// sysexits.h
inline constexpr int kExitUsage = 64;        // EX_USAGE
inline constexpr int kExitDataError = 65;    // EX_DATAERR: the replay log holds no candump log line
inline constexpr int kExitNoInput = 66;      // EX_NOINPUT: the replay log cannot be read
inline constexpr int kExitUnavailable = 69;  // EX_UNAVAILABLE: the socket cannot be served
inline constexpr int kExitSoftware = 70;     // EX_SOFTWARE: an error that is rimud's own
inline constexpr int kExitCantCreate = 73;   // EX_CANTCREAT: the epoch CSV cannot be created
inline constexpr int kExitIoError = 74;      // EX_IOERR: writing the epoch CSV failed

struct CommandLine {
  std::optional<std::string> config_path;
  std::optional<std::string> check_config_path;
  std::optional<std::string> replay_path;
  replay::ReplaySpeed speed;
  std::optional<std::string> socket_path;
  bool hold = false;
  std::optional<std::string> epoch_csv_path;  // replay: every epoch as a CSV row (daemon/app/epoch_csv.hpp)
};

// Parses argv. Returns nullopt to go on; otherwise the exit status (0 after --help or
// --version, kExitUsage after a usage error, with the message printed).
std::optional<int> parse_command_line(int argc, const char* const* argv, CommandLine& out);

}  // namespace rimu::daemon
