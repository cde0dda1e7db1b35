#include "tools/align/log_alignment.hpp"

#include <algorithm>
#include <cinttypes>
#include <cstdio>

#include "tools/align/epoch_line.hpp"

namespace rimu::align {

LogAlignment::LogAlignment(const LogAlignmentOptions& options)
    : options_(options),
      decoder_(drivers::NodeIdMap(options.id_base, options.aligner.node_count)),
      aligner_(options.aligner) {}

LogAlignmentResult LogAlignment::run(replay::CandumpReader& reader, std::ostream& out) {
  LogAlignmentResult result;
  std::string line;
  const auto write = [&](const drivers::alignment::AlignedEpoch& e) {
    line.clear();
    append_epoch_line(line, e);
    out << line;
    ++result.epochs;
  };
  out << epoch_stream_header(options_.aligner.node_count);
  replay::CandumpRecord record;
  std::int64_t latest_ns = 0;
  bool any = false;
  while (reader.next(record)) {
    if (options_.interface && record.interface != *options_.interface) {
      ++result.frames_other_interfaces;
      continue;
    }
    if (any && record.time_ns < latest_ns) ++result.frames_out_of_time_order;
    // "now" never runs backwards within a log: a frame stamped earlier than one already
    // seen is still aligned by its own timestamp, but it cannot make time go back.
    latest_ns = any ? std::max(latest_ns, record.time_ns) : record.time_ns;
    any = true;
    const drivers::ReceivedFrame received{record.frame, record.time_ns, 0};
    if (const auto sample = decoder_.decode(received)) aligner_.push(*sample);
    aligner_.poll(latest_ns, write);
  }
  if (any) aligner_.poll(latest_ns + options_.aligner.latency_budget_ns, write);
  result.frames = decoder_.counts();
  return result;
}

std::string LogAlignment::summary() const {
  std::string s;
  char buf[320];
  s += "node samples lost duplicates out_of_order reboots late fresh missing stale invalid "
       "clock_offset_ns drift_ppm\n";
  for (int k = 1; k <= options_.aligner.node_count; ++k) {
    const auto n = aligner_.node_stats(k);
    std::snprintf(buf, sizeof buf,
                  "%d %" PRIu64 " %" PRIu64 " %" PRIu64 " %" PRIu64 " %" PRIu64 " %" PRIu64 " %" PRIu64 " %" PRIu64
                  " %" PRIu64 " %" PRIu64 " %s %s\n",
                  k, n.samples, n.lost, n.duplicates, n.out_of_order, n.reboots, n.late, n.fresh_epochs,
                  n.missing_epochs, n.stale_epochs, n.invalid_epochs,
                  n.clock_valid ? std::to_string(n.clock_offset_ns).c_str() : "-",
                  n.clock_valid ? std::to_string(n.clock_drift_ppm).c_str() : "-");
    s += buf;
  }
  return s;
}

}  // namespace rimu::align
