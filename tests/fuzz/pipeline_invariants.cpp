#include "tests/fuzz/pipeline_invariants.hpp"

#include <cmath>

#include "tests/fuzz/fuzz_check.hpp"

namespace rimu::fuzz {
namespace {

using drivers::alignment::NodeEpochState;
using fdi::HealthReason;
using fdi::SensorState;

// The largest magnitude a sample carries (int32 at 1e-6 m/s^2); interpolation stays within.
constexpr double kMaxSample_mps2 = 2147.483648;

fdi::FdiCapability capability_for(int in_use) {
  if (in_use >= 6) return fdi::FdiCapability::single_and_double;
  if (in_use == 5) return fdi::FdiCapability::single_only;
  if (in_use == 4) return fdi::FdiCapability::detection_only;
  return fdi::FdiCapability::none;
}

bool reason_fits(SensorState s, HealthReason r) {
  switch (s) {
    case SensorState::ok: return r == HealthReason::none || r == HealthReason::dynamics;
    // The hypothesis the evidence points at, or the alignment's uncertainty that weakens it.
    case SensorState::suspect:
      return r == HealthReason::parity_single || r == HealthReason::parity_double || r == HealthReason::dynamics;
    case SensorState::faulty:
      return r == HealthReason::parity_single || r == HealthReason::parity_double || r == HealthReason::flat_line ||
             r == HealthReason::bias_drift;
    case SensorState::stale: return r == HealthReason::no_data;
    case SensorState::invalid:
      return r == HealthReason::no_measurement || r == HealthReason::node_saturated ||
             r == HealthReason::node_self_test_failed || r == HealthReason::node_over_temperature ||
             r == HealthReason::non_finite;
    case SensorState::settling: return r == HealthReason::not_judged || r == HealthReason::clock_settling;
  }
  return false;
}

#define RIMU_FUZZ_MONOTONE(now, then, field)                                         \
  RIMU_FUZZ_CHECK((now).field >= (then).field, "%s went down: %llu -> %llu", #field, \
                  static_cast<unsigned long long>((then).field), static_cast<unsigned long long>((now).field))

}  // namespace

PipelineInvariants::PipelineInvariants(int sensor_count, std::int64_t epoch_period_ns)
    : n_(sensor_count), period_ns_(epoch_period_ns) {}

void PipelineInvariants::note_reset(int sensor) {
  if (sensor >= 0 && sensor < n_) reset_pending_[static_cast<std::size_t>(sensor)] = true;
}

void PipelineInvariants::on_epoch(const drivers::alignment::AlignedEpoch& epoch,
                                  const drivers::alignment::AlignerStats& stats, const fdi::HealthStatus& h) {
  ++epochs_;
  // The aligner's epoch.
  RIMU_FUZZ_CHECK(epoch.node_count == n_, "epoch for %d nodes", epoch.node_count);
  RIMU_FUZZ_CHECK(epoch.host_time_ns == epoch.index * period_ns_, "epoch %lld off the grid",
                  static_cast<long long>(epoch.index));
  RIMU_FUZZ_CHECK(stats.epochs == epochs_, "aligner counts %llu epochs, %llu seen",
                  static_cast<unsigned long long>(stats.epochs), static_cast<unsigned long long>(epochs_));
  RIMU_FUZZ_MONOTONE(stats, last_stats_, epochs_skipped);
  RIMU_FUZZ_MONOTONE(stats, last_stats_, grid_resyncs);
  RIMU_FUZZ_MONOTONE(stats, last_stats_, unknown_node_samples);
  // The grid only goes back when the aligner says it resynchronised to a host clock step.
  if (last_index_ && stats.grid_resyncs == last_stats_.grid_resyncs) {
    RIMU_FUZZ_CHECK(epoch.index > *last_index_, "epoch index %lld after %lld without a resync",
                    static_cast<long long>(epoch.index), static_cast<long long>(*last_index_));
  }
  last_index_ = epoch.index;
  last_stats_ = stats;
  for (int k = 0; k < n_; ++k) {
    const auto& e = epoch.nodes[static_cast<std::size_t>(k)];
    if (e.has_value) {
      RIMU_FUZZ_CHECK(std::isfinite(e.specific_force_mps2) && std::fabs(e.specific_force_mps2) <= kMaxSample_mps2,
                      "node %d: aligned value %g", k + 1, e.specific_force_mps2);
    }
    switch (e.state) {
      case NodeEpochState::kFresh: RIMU_FUZZ_CHECK(e.has_value, "node %d fresh without a value", k + 1); break;
      case NodeEpochState::kMissing:
      case NodeEpochState::kStale: RIMU_FUZZ_CHECK(!e.has_value, "node %d missing/stale with a value", k + 1); break;
      case NodeEpochState::kInvalid:
        RIMU_FUZZ_CHECK((e.flags & (drivers::alignment::kEpochStatusFlags | drivers::alignment::kEpochNoValue)) != 0,
                        "node %d invalid without a reason flag", k + 1);
        break;
    }
  }

  // The health engine's status.
  RIMU_FUZZ_CHECK(h.sensor_count == n_, "status for %d sensors", h.sensor_count);
  RIMU_FUZZ_CHECK(h.epoch == last_health_.epoch + 1, "health epoch %llu after %llu",
                  static_cast<unsigned long long>(h.epoch), static_cast<unsigned long long>(last_health_.epoch));
  RIMU_FUZZ_CHECK(h.time_ns == epoch.host_time_ns, "health time is not the epoch's");
  // `settling` stands in for the count's capability only while settling sensors keep it down.
  int settling = 0;
  for (int k = 0; k < n_; ++k) settling += h.sensors[static_cast<std::size_t>(k)].state == SensorState::settling;
  const fdi::FdiCapability by_count = capability_for(h.in_use.size());
  const bool settling_lowers = settling > 0 && capability_for(h.in_use.size() + settling) != by_count;
  RIMU_FUZZ_CHECK(h.capability == (settling_lowers ? fdi::FdiCapability::settling : by_count),
                  "capability for %d sensors in use, %d settling", h.in_use.size(), settling);
  RIMU_FUZZ_CHECK(h.in_use.is_subset_of(fdi::SensorSet::first(n_)), "in-use set past the sensor count");
  RIMU_FUZZ_MONOTONE(h, last_health_, isolations_total);
  std::uint64_t isolations = 0;
  for (int k = 0; k < n_; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const fdi::SensorHealth& s = h.sensors[i];
    const fdi::SensorHealth& before = last_health_.sensors[i];
    RIMU_FUZZ_CHECK(reason_fits(s.state, s.reason), "sensor %d: state %d with reason %d", k + 1,
                    static_cast<int>(s.state), static_cast<int>(s.reason));
    RIMU_FUZZ_CHECK(s.in_use == h.in_use.contains(k), "sensor %d: in_use flag and set disagree", k + 1);
    RIMU_FUZZ_CHECK(!s.in_use || s.state == SensorState::ok || s.state == SensorState::suspect,
                    "sensor %d in use while %d", k + 1, static_cast<int>(s.state));
    RIMU_FUZZ_CHECK(std::isfinite(s.fault_estimate_mps2), "sensor %d: fault estimate %g", k + 1, s.fault_estimate_mps2);
    RIMU_FUZZ_CHECK(std::isfinite(s.confidence) && s.confidence >= 0.0 && s.confidence <= 1.0,
                    "sensor %d: confidence %g", k + 1, s.confidence);
    // Observed states are certain; a sensor not judged yet has no verdict to be sure of.
    if (s.state == SensorState::stale || s.state == SensorState::invalid) {
      RIMU_FUZZ_CHECK(s.confidence == 1.0, "sensor %d observed excluded with confidence %g", k + 1, s.confidence);
    }
    if (s.state == SensorState::settling) {
      RIMU_FUZZ_CHECK(s.confidence == 0.0, "sensor %d settling with confidence %g", k + 1, s.confidence);
    }
    // Latched: faulty stays faulty until a reset.
    if (before.state == SensorState::faulty && !reset_pending_[i]) {
      RIMU_FUZZ_CHECK(s.state == SensorState::faulty, "sensor %d left faulty without a reset", k + 1);
    }
    if (h.isolated_this_epoch.contains(k)) {
      RIMU_FUZZ_CHECK(s.state == SensorState::faulty && s.isolations == before.isolations + 1,
                      "sensor %d isolated this epoch but not latched", k + 1);
    }
    RIMU_FUZZ_MONOTONE(s, before, epochs_in_use);
    RIMU_FUZZ_MONOTONE(s, before, epochs_suspect);
    RIMU_FUZZ_MONOTONE(s, before, epochs_missing);
    RIMU_FUZZ_MONOTONE(s, before, epochs_stale);
    RIMU_FUZZ_MONOTONE(s, before, epochs_invalid);
    RIMU_FUZZ_MONOTONE(s, before, isolations);
    RIMU_FUZZ_CHECK(s.epochs_in_use <= h.epoch && s.epochs_suspect <= s.epochs_in_use, "sensor %d epoch counts", k + 1);
    isolations += s.isolations;
  }
  RIMU_FUZZ_CHECK(isolations == h.isolations_total, "isolations: %llu per sensor, %llu in total",
                  static_cast<unsigned long long>(isolations), static_cast<unsigned long long>(h.isolations_total));
  RIMU_FUZZ_CHECK(h.isolated_this_epoch.is_subset_of(fdi::SensorSet::first(n_)), "isolated set");
  if (h.specific_force_valid) {
    RIMU_FUZZ_CHECK(h.in_use.size() >= 3, "specific force from %d sensors", h.in_use.size());
    RIMU_FUZZ_CHECK(h.specific_force_mps2.allFinite(), "specific force not finite");
    RIMU_FUZZ_CHECK(h.specific_force_covariance.allFinite(), "specific force covariance not finite");
  }
  last_health_ = h;
  reset_pending_.fill(false);
}

void PipelineInvariants::on_node_stats(int node, const drivers::alignment::NodeAlignmentStats& s) {
  auto& before = last_nodes_[static_cast<std::size_t>(node - 1)];
  RIMU_FUZZ_MONOTONE(s, before, samples);
  // `lost` is not monotone by design: a late sample that shows up is taken back off it.
  RIMU_FUZZ_MONOTONE(s, before, duplicates);
  RIMU_FUZZ_MONOTONE(s, before, out_of_order);
  RIMU_FUZZ_MONOTONE(s, before, reboots);
  RIMU_FUZZ_MONOTONE(s, before, sequence_errors);
  RIMU_FUZZ_MONOTONE(s, before, invalid_samples);
  RIMU_FUZZ_MONOTONE(s, before, flagged_samples);
  RIMU_FUZZ_MONOTONE(s, before, clock_steps);
  RIMU_FUZZ_MONOTONE(s, before, history_overruns);
  RIMU_FUZZ_MONOTONE(s, before, late);
  RIMU_FUZZ_MONOTONE(s, before, fresh_epochs);
  RIMU_FUZZ_MONOTONE(s, before, missing_epochs);
  RIMU_FUZZ_MONOTONE(s, before, stale_epochs);
  RIMU_FUZZ_MONOTONE(s, before, invalid_epochs);
  RIMU_FUZZ_CHECK(s.fresh_epochs + s.missing_epochs + s.stale_epochs + s.invalid_epochs == epochs_,
                  "node %d: epoch states do not add up to the epochs", node);
  RIMU_FUZZ_CHECK(s.invalid_samples <= s.samples && s.flagged_samples <= s.samples, "node %d sample counts", node);
  if (s.clock_valid) RIMU_FUZZ_CHECK(std::isfinite(s.clock_drift_ppm), "node %d drift %g", node, s.clock_drift_ppm);
  before = s;
}

void PipelineInvariants::on_frame_counts(std::size_t which, const drivers::FrameCounts& c,
                                         std::optional<std::uint64_t> offered) {
  if (last_counts_.size() <= which) last_counts_.resize(which + 1);
  const drivers::FrameCounts& before = last_counts_[which];
  RIMU_FUZZ_MONOTONE(c, before, samples);
  RIMU_FUZZ_MONOTONE(c, before, error_frames);
  RIMU_FUZZ_MONOTONE(c, before, fd_frames);
  RIMU_FUZZ_MONOTONE(c, before, remote_frames);
  RIMU_FUZZ_MONOTONE(c, before, extended_frames);
  RIMU_FUZZ_MONOTONE(c, before, unknown_id);
  RIMU_FUZZ_MONOTONE(c, before, wrong_length);
  RIMU_FUZZ_MONOTONE(c, before, reserved_bit_set);
  RIMU_FUZZ_MONOTONE(c, before, no_value);
  if (offered) {
    RIMU_FUZZ_CHECK(c.samples + c.not_samples() == *offered, "frames by kind %llu, offered %llu",
                    static_cast<unsigned long long>(c.samples + c.not_samples()),
                    static_cast<unsigned long long>(*offered));
  }
  last_counts_[which] = c;
}

void PipelineInvariants::on_bus_state(std::size_t which, const drivers::BusState& b) {
  if (last_bus_.size() <= which) last_bus_.resize(which + 1);
  const drivers::BusState& before = last_bus_[which];
  RIMU_FUZZ_CHECK(!b.error_passive || b.error_warning, "error-passive without error-warning");
  RIMU_FUZZ_MONOTONE(b, before, error_frames);
  RIMU_FUZZ_MONOTONE(b, before, warning_entries);
  RIMU_FUZZ_MONOTONE(b, before, passive_entries);
  RIMU_FUZZ_MONOTONE(b, before, bus_off_entries);
  RIMU_FUZZ_MONOTONE(b, before, restarts);
  RIMU_FUZZ_MONOTONE(b, before, rx_overflows);
  RIMU_FUZZ_MONOTONE(b, before, tx_overflows);
  last_bus_[which] = b;
}

}  // namespace rimu::fuzz
