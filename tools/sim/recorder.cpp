#include "tools/sim/recorder.hpp"

#include <optional>
#include <string>

#include "drivers/transport/slcan_encoder.hpp"

namespace rimu::sim {
namespace {

constexpr std::int64_t kNsPerMs = 1'000'000;
constexpr std::int64_t kSlcanTimestampModulus_ms = 60'000;

}  // namespace

RecorderTotals record(Simulation& simulation, const RecorderSinks& sinks) {
  RecorderTotals totals;
  const std::string& interface = simulation.scenario().interface;
  const std::int64_t start_ns = simulation.start_time_ns();
  SimulatedFrame f;
  while (simulation.next(f)) {
    if (sinks.candump != nullptr) {
      sinks.candump->write(f.received.host_time_ns, interface, f.received.frame);
      ++totals.candump_lines;
    }
    if (sinks.slcan != nullptr) {
      if (f.received.frame.error || f.received.frame.fd) {
        ++totals.slcan_skipped;
        continue;
      }
      std::optional<std::uint16_t> ms;
      if (sinks.slcan_timestamps) {
        ms = static_cast<std::uint16_t>(((f.received.host_time_ns - start_ns) / kNsPerMs) % kSlcanTimestampModulus_ms);
      }
      const std::string line = drivers::encode_slcan(f.received.frame, ms);
      sinks.slcan->write(line.data(), static_cast<std::streamsize>(line.size()));
      ++totals.slcan_frames;
    }
  }
  return totals;
}

}  // namespace rimu::sim
