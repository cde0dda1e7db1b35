#pragma once
// Running the real rimud binary from a test: its exit status, stdout and stderr.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rimu::test {

struct ProcessResult {
  int exit_status = -1;  // -1: did not exit normally
  std::string out;
  std::string err;
};

// Runs argv[0] with the arguments, waits, collects both streams (through files, so a large
// output cannot dead-lock a pipe).
ProcessResult run_process(const std::vector<std::string>& argv);

// The JSON object of each line; a line that is not a JSON object fails the calling test
// with its number.
std::vector<nlohmann::json> parse_json_lines(const std::string& text);

std::string read_file(const std::string& path);
void write_file(const std::string& path, const std::string& text);
// A fresh directory under the test's temporary directory.
std::string make_temp_dir(const std::string& stem);

}  // namespace rimu::test
