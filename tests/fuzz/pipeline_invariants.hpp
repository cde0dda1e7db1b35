#pragma once
// What must hold after every epoch of the pipeline, whatever frames came in: no sensor is
// both faulty and in use (or faulty without a fault reason, or back to ok without a reset),
// every value is finite and every confidence in [0, 1], the capability matches the sensors
// in use, and every counter only grows. One checker for both pipeline fuzz targets.

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "drivers/alignment/aligned_epoch.hpp"
#include "drivers/transport/sample_codec.hpp"
#include "fdi/health/health_status.hpp"

namespace rimu::fuzz {

class PipelineInvariants {
 public:
  PipelineInvariants(int sensor_count, std::int64_t epoch_period_ns);

  void on_epoch(const drivers::alignment::AlignedEpoch& epoch, const drivers::alignment::AlignerStats& stats,
                const fdi::HealthStatus& health);
  // node is 1-based.
  void on_node_stats(int node, const drivers::alignment::NodeAlignmentStats& s);
  // Counts of one decoder (index: which), after `offered` frames were given to it.
  void on_frame_counts(std::size_t which, const drivers::FrameCounts& c, std::optional<std::uint64_t> offered);
  void on_bus_state(std::size_t which, const drivers::BusState& b);
  // A reset of `sensor` (0-based) was asked for: it may leave faulty at the next epoch.
  void note_reset(int sensor);

  std::uint64_t epochs() const { return epochs_; }

 private:
  int n_;
  std::int64_t period_ns_;
  std::uint64_t epochs_ = 0;
  std::optional<std::int64_t> last_index_;
  drivers::alignment::AlignerStats last_stats_{};
  fdi::HealthStatus last_health_{};
  std::array<bool, fdi::kMaxSensors> reset_pending_{};
  std::array<drivers::alignment::NodeAlignmentStats, drivers::kMaxNodes> last_nodes_{};
  std::vector<drivers::FrameCounts> last_counts_;
  std::vector<drivers::BusState> last_bus_;
};

}  // namespace rimu::fuzz
