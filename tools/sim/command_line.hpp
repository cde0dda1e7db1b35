#pragma once
// rimu-sim's command line and its exit statuses (docs/sim.md, "Exit status").

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>

namespace rimu::sim {

// sysexits.h values, spelled out so the contract is visible here.
enum ExitStatus : int {
  kExitOk = 0,
  kExitUsage = 2,        // bad command line (as CLI tools and getopt users do)
  kExitDataError = 65,   // EX_DATAERR: the scenario or its trajectory CSV is wrong
  kExitNoInput = 66,     // EX_NOINPUT: the scenario or its CSV cannot be opened
  kExitSoftware = 70,    // EX_SOFTWARE: an internal error (a bug)
  kExitCantCreate = 73,  // EX_CANTCREAT: an output file cannot be created
  kExitIoError = 74,     // EX_IOERR: writing an output failed
};

struct SimOptions {
  std::string scenario_path;
  std::string log_path;    // -o; "-" for standard output
  std::string truth_path;  // --truth
  std::string slcan_path;  // --slcan
  bool slcan_timestamps = false;
  std::optional<std::uint64_t> seed;
  std::optional<double> duration_s;
  std::optional<double> rate_hz;
  bool check_only = false;
};

// The whole program: parses argv, simulates, writes. Messages go to `err`, the --check
// summary to `out`. Returns the exit status.
int run_rimu_sim(int argc, char** argv, std::ostream& out, std::ostream& err);

// After parsing: simulate and write (exposed for tests that build options directly).
int run_rimu_sim(const SimOptions& options, std::ostream& out, std::ostream& err);

}  // namespace rimu::sim
