#pragma once
// docs/reproduction.md: a markdown template whose {{placeholders}} are replaced by tables
// that set our numbers beside the paper's, each deviation in Monte Carlo standard errors.

#include <ostream>
#include <string>

namespace rimu::mc {

// Throws std::runtime_error naming the file (unreadable) or the placeholder (unknown).
void write_reproduction_report(std::ostream& out, const std::string& template_path, int threads);

}  // namespace rimu::mc
