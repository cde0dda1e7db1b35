#pragma once
// What `rimud --replay LOG` says at the end on stderr and in STATS' "replay" object: the
// reader's line counts, the frames the pipeline ignored (not a configured node's sample), and
// for a file with no candump log line at all, what it looks like instead.

#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "daemon/pipeline/pipeline.hpp"
#include "replay/log_replay.hpp"

namespace rimu::daemon {

// Frames the pipeline took no sample from, summed over the sources. Error frames are not
// among them: they are read, as the bus state.
struct IgnoredFrames {
  std::uint64_t unknown_id = 0;       // 11-bit identifiers that are no configured node's
  std::uint64_t wrong_length = 0;     // a node's identifier with a DLC other than 8
  std::uint64_t extended = 0;         // 29-bit identifiers
  std::uint64_t remote = 0;           // RTR
  std::uint64_t fd = 0;               // CAN FD
  std::uint64_t foreign_samples = 0;  // a node's sample on a source that is not that node's

  std::uint64_t total() const { return unknown_id + wrong_length + extended + remote + fd + foreign_samples; }
};

IgnoredFrames ignored_frames(const Pipeline& pipeline);

// STATS' "replay" object.
nlohmann::json replay_stats_json(const std::string& path, const replay::LogReplay& replay, const Pipeline& pipeline);

// "rimud: replayed LOG: L lines, F frames, E epochs, H health changes, M malformed lines, I
// frames ignored (...)\n", and the reader's problem report when lines were malformed.
std::string replay_summary(const std::string& path, const replay::LogReplay& replay, const Pipeline& pipeline);

// For a log with lines but not one frame among them, of which some were refused: the message
// naming the format it looks like and what to do (the replay exits kExitDataError). nullopt
// for a log with frames, or with nothing but comments and blank lines.
std::optional<std::string> unreadable_log_message(const std::string& path, const replay::LogReplay& replay);

}  // namespace rimu::daemon
