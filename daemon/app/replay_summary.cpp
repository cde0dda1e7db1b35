#include "daemon/app/replay_summary.hpp"

#include <string_view>
#include <vector>

#include "replay/candump/log_format_guess.hpp"

namespace rimu::daemon {
namespace {

// Refused lines quoted under the hint: enough to recognise the file, not a screenful.
constexpr std::size_t kQuotedLines = 3;

}  // namespace

IgnoredFrames ignored_frames(const Pipeline& pipeline) {
  IgnoredFrames out;
  for (const drivers::SourceTraffic& t : pipeline.router().traffic()) {
    out.unknown_id += t.frames.unknown_id;
    out.wrong_length += t.frames.wrong_length;
    out.extended += t.frames.extended_frames;
    out.remote += t.frames.remote_frames;
    out.fd += t.frames.fd_frames;
    out.foreign_samples += t.foreign_samples;
  }
  return out;
}

nlohmann::json replay_stats_json(const std::string& path, const replay::LogReplay& replay, const Pipeline& pipeline) {
  const replay::CandumpReadCounts& c = replay.read_counts();
  const IgnoredFrames ignored = ignored_frames(pipeline);
  return nlohmann::json{{"log", path},
                        {"finished", replay.counts().finished},
                        {"lines", c.lines},
                        {"frames", c.frames},
                        {"comments", c.comments},
                        {"dropcount_lines", c.dropcount_lines},
                        {"dropped_frames", c.dropped_frames},
                        {"blank", c.blank},
                        {"malformed", c.invalid},
                        {"unmatched_interface", replay.counts().unmatched_interface},
                        {"ignored_frames",
                         {{"total", ignored.total()},
                          {"unknown_id", ignored.unknown_id},
                          {"wrong_length", ignored.wrong_length},
                          {"extended", ignored.extended},
                          {"remote", ignored.remote},
                          {"fd", ignored.fd},
                          {"foreign_samples", ignored.foreign_samples}}}};
}

std::string replay_summary(const std::string& path, const replay::LogReplay& replay, const Pipeline& pipeline) {
  const replay::CandumpReadCounts& c = replay.read_counts();
  std::string out = "rimud: replayed " + path + ": " + std::to_string(c.lines) + " lines, " + std::to_string(c.frames) +
                    " frames, " + std::to_string(pipeline.epochs()) + " epochs, " +
                    std::to_string(pipeline.health_changes()) + " health changes, " + std::to_string(c.invalid) +
                    " malformed lines";
  const IgnoredFrames ignored = ignored_frames(pipeline);
  out += ", " + std::to_string(ignored.total()) + " frames ignored";
  if (ignored.total() != 0) {
    std::string parts;
    const auto part = [&parts](std::uint64_t n, const char* what) {
      if (n == 0) return;
      if (!parts.empty()) parts += ", ";
      parts += std::to_string(n) + " " + what;
    };
    part(ignored.unknown_id, "with no node's ID");
    part(ignored.wrong_length, "with a node's ID but a DLC other than 8");
    part(ignored.extended, "with 29-bit IDs");
    part(ignored.remote, "RTR");
    part(ignored.fd, "CAN FD");
    part(ignored.foreign_samples, "node samples on another node's source");
    out += " (" + parts + ")";
  }
  if (replay.counts().unmatched_interface != 0) {
    out +=
        ", " + std::to_string(replay.counts().unmatched_interface) + " frames on interfaces no source is named after";
  }
  out += "\n";
  if (c.invalid != 0) out += replay.problem_report();
  return out;
}

std::optional<std::string> unreadable_log_message(const std::string& path, const replay::LogReplay& replay) {
  const replay::CandumpReadCounts& c = replay.read_counts();
  const std::vector<replay::CandumpProblem>& problems = replay.problems();
  if (c.frames != 0 || c.invalid == 0) return std::nullopt;
  std::vector<std::string_view> refused;
  refused.reserve(problems.size());
  for (const replay::CandumpProblem& p : problems) refused.emplace_back(p.text);
  const replay::LogFormatGuess guess = replay::guess_log_format(refused);
  std::string out = "rimud: " + path + ": no candump log line in " + std::to_string(c.lines) +
                    " lines: it looks like " + guess.looks_like + "; " + guess.hint + "\n";
  for (std::size_t i = 0; i < problems.size() && i < kQuotedLines; ++i) {
    const replay::CandumpProblem& p = problems[i];
    out += path + ":" + std::to_string(p.line_number) + ": " + p.reason + ": " + p.text + "\n";
  }
  return out;
}

}  // namespace rimu::daemon
