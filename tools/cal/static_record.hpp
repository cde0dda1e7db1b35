#pragma once
// A static recording as one series of samples per channel: the sensor nodes of a candump log
// (decoded by the drivers' sample codec through the node ID map) or the axes of a
// `time_s,fx,fy,fz` CSV (the EuRoC files of ../shared/real-data/imu). Samples are taken in
// the order they arrived; a lost frame shortens the series rather than leaving a hole, which
// the Allan deviation of white and slowly wandering noise does not notice.

#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace rimu::cal {

// Bad input: the message names the file (and line, node or column); exit_status is
// sysexits' EX_DATAERR (65) or EX_NOINPUT (66).
class RecordError : public std::runtime_error {
 public:
  RecordError(const std::string& message, int exit_status) : std::runtime_error(message), exit_status_(exit_status) {}
  int exit_status() const { return exit_status_; }

 private:
  int exit_status_;
};
inline constexpr int kExitDataError = 65;
inline constexpr int kExitNoInput = 66;

struct Channel {
  std::string name;                     // "node 3" or the CSV column's header ("fx")
  int number = 0;                       // 1-based: the node, or the column after time
  std::optional<std::uint32_t> can_id;  // candump only
  std::vector<double> samples;          // m/s^2
  double first_time_s = 0.0;            // of the first and last sample kept
  double last_time_s = 0.0;
  std::uint64_t no_value = 0;   // candump: frames that carried "no valid measurement", skipped
  std::uint64_t saturated = 0;  // candump: samples with the saturated flag (kept)

  // The rate the samples came at, from their count and time span; 0 for fewer than 2.
  double measured_rate_hz() const;
};

// Which part of the record to use, in seconds from its first frame or row.
struct RecordWindow {
  double start_s = 0.0;
  std::optional<double> duration_s;
};

struct NodeSelection {
  std::uint32_t base_id = 0x100;  // node k is base_id + k
  int node_count = 7;
};

struct StaticRecord {
  std::string source;  // the file
  std::vector<Channel> channels;
  std::uint64_t frames = 0;
  std::uint64_t invalid_lines = 0;
  // 11-bit identifiers that are no node's, with their frame counts (for the "wrong base ID?"
  // hint when a node has no samples).
  std::map<std::uint32_t, std::uint64_t> unknown_ids;
};

// Throws RecordError: the file cannot be opened (66); it holds no frame at all, or a node of
// the selection has no sample in the window (65, naming the node, its identifier and the
// identifiers seen instead).
StaticRecord read_candump_record(const std::string& path, const NodeSelection& nodes, const RecordWindow& window);

// `time_s,c1,c2,...` with a header row; every column after the first is a channel. Throws
// RecordError naming the file, line and column of the first malformed value (65), or the file (66).
StaticRecord read_csv_record(const std::string& path, const RecordWindow& window);

// True when the file's first line that is not blank or a '#' comment starts with '(' (a
// candump -l line); false for anything else, which is then read as CSV.
bool looks_like_candump(const std::string& path);

}  // namespace rimu::cal
