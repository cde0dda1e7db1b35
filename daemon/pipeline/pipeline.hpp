#pragma once
// The pipeline of rimud, one epoch at a time:
//   frames (any source) -> SampleRouter (codec, per-node source) -> EpochAligner
//   -> HealthEngine -> the epoch listener (socket, journal, replay output).
// It owns no I/O and reads no clock: frames come with their receive time and advance() is
// told what time it is, so a replay of a log runs exactly as the live daemon ran. Nothing
// allocates per frame or per epoch (the setup check judges once a second of frame time, and
// that builds its messages).

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "daemon/config/daemon_config.hpp"
#include "daemon/pipeline/latency_histogram.hpp"
#include "daemon/pipeline/setup_check.hpp"
#include "drivers/alignment/epoch_aligner.hpp"
#include "drivers/alignment/saturating_time.hpp"
#include "drivers/can_frame.hpp"
#include "drivers/transport/frame_source.hpp"
#include "drivers/transport/sample_router.hpp"
#include "fdi/health/health_engine.hpp"

namespace rimu::daemon {

// The bus as HEALTH reports it: per source, whether it is up and what its error frames said.
enum class BusLevel : std::uint8_t { ok, error_warning, error_passive, bus_off, down };
const char* to_string(BusLevel level);

struct SourceView {
  std::string name;
  drivers::SourceStatus status;
  const drivers::FrameSource* source = nullptr;  // for its counters; may be null (tests)
};

// What one epoch produced, valid during the listener call.
struct EpochReport {
  const drivers::alignment::AlignedEpoch& epoch;
  const fdi::HealthStatus& health;
  bool changed;  // health, capability or bus state differs from the previous epoch (always true for the first)
};

class Pipeline {
 public:
  using EpochListener = std::function<void(const EpochReport&)>;
  using SetupListener = std::function<void(const SetupWarning&)>;

  // Throws ConfigError (line 0, naming the layer's key) when a layer refuses the
  // configuration; DaemonConfig from the loader has passed those checks already.
  explicit Pipeline(const DaemonConfig& config);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  void set_epoch_listener(EpochListener listener) { on_epoch_ = std::move(listener); }
  // Called once for each setup warning when it is first raised (the daemon logs it); the
  // configuration's own are raised by the first check.
  void set_setup_listener(SetupListener listener) { on_setup_ = std::move(listener); }

  // The FrameSource with index i is config.sources[i]; the pipeline reads its status and
  // counters for HEALTH and STATS. Non-owning.
  void attach_source(std::uint16_t index, const drivers::FrameSource* source);
  void note_source_status(std::uint16_t index, const drivers::SourceStatus& status);

  // One received frame. First the epochs that fell due before it (what the deadline timer
  // emits live; in a replay, where time moves only with the frames, this is the timer) with
  // the state from before it, then the frame is decoded, routed and handed to the aligner,
  // then the epochs it completes. Returns the number of epochs emitted.
  std::size_t receive(const drivers::ReceivedFrame& frame);
  // Emits every epoch that is due at now_host_ns (host ns: the receive time of the frame just
  // handled, or the current time when a deadline timer fires; the log's CLOCK_REALTIME in a
  // replay, the schedule clock live), runs the health
  // engine on each and calls the listener. Returns the number of epochs.
  std::size_t advance(std::int64_t now_host_ns);
  // The host time at which the next epoch falls due even if no frame arrives (its latency
  // budget runs out); nullopt before the first sample.
  std::optional<std::int64_t> next_deadline_ns() const;

  // Judges the setup now (receive() does, once a second of frame time; a replay at its end).
  void check_setup(std::int64_t now_host_ns);
  const SetupCheck& setup() const { return setup_; }

  // Clears the latched fault of a sensor (1-based). The message says what changed, or why not.
  bool reset_sensor(int sensor_1based, std::string& message);

  // A reload: the health engine rebuilt with `fresh`'s FDI settings, noise and geometry, the
  // running one's latched faults and counts carried over (HealthEngine::carry_over); the
  // alignment, the nodes' identifiers and the sources stay (daemon/app/config_reload.hpp says
  // which keys may differ). Throws ConfigError, with nothing changed, when the engine refuses.
  void apply_health_settings(const DaemonConfig& fresh);

  // The live daemon runs the pipeline on its schedule clock (schedule_clock.hpp) and tells it
  // how far the wall clock is from it; HEALTH and STATS print times through wall_time_ns, so
  // they follow the wall clock through a step. Zero (the default, and always in a replay):
  // times print as they came in.
  void set_wall_offset_ns(std::int64_t offset_ns) { wall_offset_ns_ = offset_ns; }
  std::int64_t wall_time_ns(std::int64_t pipeline_ns) const {
    return drivers::alignment::saturating_add(pipeline_ns, wall_offset_ns_);
  }

  // For the live daemon to record frame-receipt-to-push latency (it has the clock).
  void record_push_latency(std::int64_t latency_ns) { push_latency_.record(latency_ns); }

  const DaemonConfig& config() const { return config_; }
  const fdi::HealthStatus& health() const { return engine_.status(); }
  // The engine's per-epoch statistics (parity D and its threshold, the sequential evidence).
  const fdi::HealthEngine& engine() const { return engine_; }
  bool has_health() const { return epochs_ != 0; }
  const drivers::SampleRouter& router() const { return router_; }
  const drivers::alignment::EpochAligner& aligner() const { return aligner_; }
  const std::vector<SourceView>& sources() const { return sources_; }
  std::int64_t last_frame_ns() const { return last_frame_ns_; }
  std::uint64_t epochs() const { return epochs_; }
  std::uint64_t health_changes() const { return changes_; }
  // Epochs whose latency budget ran out before every node was in (alignment wait).
  const LatencyHistogram& alignment_wait() const { return alignment_wait_; }
  const LatencyHistogram& push_latency() const { return push_latency_; }
  BusLevel bus_level(std::size_t source_index) const;
  BusLevel bus_level() const;  // the worst source's

 private:
  void on_sample(const drivers::NodeSample& sample);
  void process(const drivers::alignment::AlignedEpoch& epoch, std::int64_t now_host_ns);
  bool bus_changed();

  DaemonConfig config_;
  drivers::NodeIdMap map_;
  drivers::SampleRouter router_;
  drivers::alignment::EpochAligner aligner_;
  fdi::HealthEngine engine_;
  std::vector<SourceView> sources_;
  std::array<fdi::SensorReading, fdi::kMaxSensors> readings_{};
  EpochListener on_epoch_;
  SetupCheck setup_;
  SetupListener on_setup_;
  bool setup_announced_ = false;      // the configuration's hints went to the listener
  std::uint64_t setup_revision_ = 0;  // at the previous epoch: a new warning is a health change
  std::uint64_t epochs_ = 0;
  std::uint64_t changes_ = 0;
  std::vector<BusLevel> last_bus_levels_;  // per source, at the previous epoch
  std::int64_t last_frame_ns_ = 0;
  std::int64_t wall_offset_ns_ = 0;
  LatencyHistogram alignment_wait_;
  LatencyHistogram push_latency_;
};

}  // namespace rimu::daemon
