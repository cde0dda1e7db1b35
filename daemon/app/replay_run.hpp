#pragma once
// `rimud --replay`: the pipeline on a candump log (or a health journal played back), the
// health timeline as JSON Lines on `out`, a summary and every malformed line on `err`.
// Exit 0 when the log was read to its end, whatever it contained.

#include <cstdio>
#include <ostream>

#include "daemon/app/command_line.hpp"

namespace rimu::daemon {

int run_replay(const CommandLine& command_line, std::FILE* out, std::ostream& err);

}  // namespace rimu::daemon
