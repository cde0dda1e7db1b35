#pragma once
// rimu-mc's command line, callable in-process: the binary's main() is one call to this, and
// tests run it directly. Output is written only when the whole command succeeded, so a bad
// argument leaves stdout empty.

#include <ostream>
#include <string>
#include <vector>

namespace rimu::mc {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;  // a run that failed after its arguments were accepted
inline constexpr int kExitUsage = 2;    // bad arguments

// args[0] is the program name.
int run_command_line(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace rimu::mc
