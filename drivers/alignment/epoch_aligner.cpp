#include "drivers/alignment/epoch_aligner.hpp"

#include "drivers/alignment/saturating_time.hpp"

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

namespace rimu::drivers::alignment {
namespace {

std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  const std::int64_t q = a / b;
  return (a % b != 0 && (a < 0) != (b < 0)) ? q - 1 : q;
}

std::int64_t ceil_div(std::int64_t a, std::int64_t b) { return -floor_div(-a, b); }

const AlignerConfig& checked(const AlignerConfig& config) {
  if (std::optional<ConfigurationError> error = find_config_error(config)) throw *error;
  return config;
}

}  // namespace

EpochAligner::EpochAligner(const AlignerConfig& config)
    : config_(checked(config)),
      // The grid period is rounded to whole nanoseconds: at most 0.5 ns per epoch off a
      // rate that does not divide 1e9 (0.17 ppm at 300 Hz), and every grid time is exact.
      epoch_period_ns_(std::llround(1e9 / config.epoch_rate_hz)),
      stale_window_ns_(std::llround(1e9 / config.sample_rate_hz * config.stale_after_periods)),
      sample_period_s_(1.0 / config.sample_rate_hz) {
  tracks_.reserve(static_cast<std::size_t>(config_.node_count));
  for (int k = 0; k < config_.node_count; ++k) tracks_.emplace_back(config_);
  epoch_.node_count = config_.node_count;
}

PushOutcome EpochAligner::push(const NodeSample& sample) {
  if (sample.node < 1 || sample.node > config_.node_count) {
    ++stats_.unknown_node_samples;
    return PushOutcome::kUnknownNode;
  }
  NodeTrack& track = tracks_[index_of(sample.node)];
  const Arrival arrival = track.sequencer.classify(sample.node_time_us, sample.counter, sample.host_time_ns);
  if (arrival.sequence_error) ++track.stats.sequence_errors;
  switch (arrival.kind) {
    case ArrivalKind::kDuplicate: ++track.stats.duplicates; return PushOutcome::kDuplicate;
    case ArrivalKind::kOutOfOrder:
      ++track.stats.out_of_order;
      if (arrival.lost_delta < 0 && track.stats.lost > 0) --track.stats.lost;
      return PushOutcome::kOutOfOrder;
    case ArrivalKind::kRestart:
      ++track.stats.reboots;
      track.clock.reset();
      track.history.clear();
      track.cursor = track.history.end();
      accept(track, sample, arrival);
      return PushOutcome::kRestarted;
    case ArrivalKind::kFirst:
    case ArrivalKind::kInOrder: break;
  }
  track.stats.lost += static_cast<std::uint64_t>(arrival.lost_delta);
  accept(track, sample, arrival);
  return PushOutcome::kAccepted;
}

void EpochAligner::accept(NodeTrack& track, const NodeSample& sample, const Arrival& arrival) {
  ++track.stats.samples;
  if (!sample.has_value) ++track.stats.invalid_samples;
  if ((sample.status & kEpochStatusFlags) != 0) ++track.stats.flagged_samples;
  if (track.clock.observe(arrival.node_time_us, sample.host_time_ns) == NodeClock::Observation::kStepReset) {
    ++track.stats.clock_steps;
  }
  HistorySample entry;
  entry.node_time_us = arrival.node_time_us;
  entry.specific_force_mps2 = sample.specific_force_mps2;
  entry.status = static_cast<std::uint8_t>(sample.status & kEpochStatusFlags);
  entry.has_value = sample.has_value;
  entry.after_gap = arrival.after_gap;
  if (!track.history.push(entry)) ++track.stats.history_overruns;
  track.newest_instant_ns = track.clock.host_time_ns(arrival.node_time_us);
  if (!started_) {
    started_ = true;
    next_index_ = ceil_div(track.newest_instant_ns, epoch_period_ns_);
  }
}

bool EpochAligner::all_nodes_in(std::int64_t epoch_ns) const {
  for (const NodeTrack& track : tracks_) {
    if (track.history.empty() || track.newest_instant_ns < epoch_ns) return false;
  }
  return true;
}

std::optional<std::int64_t> EpochAligner::epoch_time_ns(std::int64_t index) const {
  std::int64_t t = 0;
  if (__builtin_mul_overflow(index, epoch_period_ns_, &t)) return std::nullopt;
  return t;
}

std::optional<std::int64_t> EpochAligner::next_deadline_ns() const {
  if (!started_) return std::nullopt;
  const std::optional<std::int64_t> epoch_ns = epoch_time_ns(next_index_);
  if (!epoch_ns) return std::nullopt;
  return saturating_add(*epoch_ns, config_.latency_budget_ns);
}

bool EpochAligner::prepare_next_epoch(std::int64_t now_host_ns) {
  if (!started_) return false;
  const std::int64_t budget = config_.latency_budget_ns;
  const std::int64_t backlog = config_.max_backlog_ns;
  // An index whose time is past the int64 range compares as the latest time: such an epoch
  // is never due, but a host clock stepping back still resynchronises the grid from it.
  const auto grid_ns = [&] {
    return epoch_time_ns(next_index_).value_or(next_index_ > 0 ? kLatestTime_ns : kEarliestTime_ns);
  };
  std::int64_t epoch_ns = grid_ns();
  if (saturating_sub(now_host_ns, saturating_add(epoch_ns, budget)) > backlog) {
    const std::int64_t resume =
        floor_div(saturating_sub(saturating_sub(now_host_ns, budget), backlog), epoch_period_ns_) + 1;
    stats_.epochs_skipped += static_cast<std::uint64_t>(resume - next_index_);
    next_index_ = resume;
  } else if (saturating_sub(epoch_ns, now_host_ns) > backlog) {
    // Behind the grid by more than the backlog: either the host clock went back
    // (CLOCK_REALTIME can be stepped), where a grid ahead of it would hold all output back
    // for as long as the step, or this "now" is an old frame's receive time (a node whose
    // frames reach the daemon seconds late, through a serial adapter or a stalled reader)
    // among current ones. Only the first deserves a move of the grid, which sends epoch and
    // HEALTH times back: it is believed once "now" has stayed behind for a backlog's length
    // of its own time, with no current time in between.
    if (!behind_since_ns_) behind_since_ns_ = now_host_ns;
    if (saturating_sub(now_host_ns, *behind_since_ns_) < backlog) return false;
    next_index_ = ceil_div(saturating_sub(now_host_ns, budget), epoch_period_ns_);
    ++stats_.grid_resyncs;
  }
  behind_since_ns_.reset();
  const std::optional<std::int64_t> due_epoch_ns = epoch_time_ns(next_index_);
  if (!due_epoch_ns) return false;  // the grid has reached the end of int64 time
  epoch_ns = *due_epoch_ns;
  // Early only for an epoch already past: after a host clock step back the nodes' samples
  // still map onto the old timeline and would otherwise "complete" epochs far ahead of now.
  const bool complete = epoch_ns <= now_host_ns && all_nodes_in(epoch_ns);
  if (now_host_ns < saturating_add(epoch_ns, budget) && !complete) return false;

  epoch_.index = next_index_;
  epoch_.host_time_ns = epoch_ns;
  for (std::size_t k = 0; k < tracks_.size(); ++k) {
    NodeEpoch& out = epoch_.nodes[k];
    out = align_node(tracks_[k], epoch_ns);
    NodeAlignmentStats& s = tracks_[k].stats;
    switch (out.state) {
      case NodeEpochState::kFresh: ++s.fresh_epochs; break;
      case NodeEpochState::kMissing: ++s.missing_epochs; break;
      case NodeEpochState::kStale: ++s.stale_epochs; break;
      case NodeEpochState::kInvalid: ++s.invalid_epochs; break;
    }
    if ((out.flags & kEpochLate) != 0) ++s.late;
  }
  ++next_index_;
  ++stats_.epochs;
  return true;
}

NodeEpoch EpochAligner::align_node(NodeTrack& track, std::int64_t epoch_ns) {
  NodeEpoch out;
  const SampleHistory& h = track.history;
  if (h.empty()) return out;  // stale
  if (!track.clock.settled()) out.flags |= kEpochClockSettling;
  if (!track.clock.has_estimate()) return out;  // stale, but samples are in: settling

  const NodeClock& clock = track.clock;
  const auto instant = [&](std::uint64_t pos) { return clock.host_time_ns(h.at(pos).node_time_us); };
  std::uint64_t cursor = track.cursor;
  if (cursor < h.begin()) cursor = h.begin();
  if (cursor > h.end()) cursor = h.end();
  while (cursor < h.end() && instant(cursor) <= epoch_ns) ++cursor;
  while (cursor > h.begin() && instant(cursor - 1) > epoch_ns) --cursor;
  track.cursor = cursor;
  // Keep what the interpolation looks back at, and one entry more: a refit can move instants
  // a little back.
  if (cursor >= h.begin() + kLocalSamples) track.history.drop_before(cursor - kLocalSamples);

  if (cursor == h.begin()) return out;  // nothing at or before the epoch: stale
  const HistorySample& left = h.at(cursor - 1);
  const std::int64_t left_ns = instant(cursor - 1);
  const bool has_right = cursor < h.end() && !h.at(cursor).after_gap;
  if (left_ns == epoch_ns && !has_right) {
    out.flags |= left.status;
    if (!left.has_value) out.flags |= kEpochNoValue;
    out.has_value = left.has_value;
    out.specific_force_mps2 = left.specific_force_mps2;
  } else if (cursor == h.end()) {
    // Nothing after the epoch yet, and the deadline has passed.
    if (saturating_sub(epoch_ns, left_ns) > stale_window_ns_) {
      out.flags = 0;  // stale: the node fell silent, whether or not its clock had settled
      return out;
    }
    out.state = NodeEpochState::kMissing;
    out.flags |= kEpochLate;
    return out;
  } else if (!has_right) {
    // The node is alive (a later sample is in) but the samples around the epoch were lost.
    out.state = NodeEpochState::kMissing;
    out.flags |= kEpochLostSamples;
    return out;
  } else {
    const HistorySample& right = h.at(cursor);
    out.flags |= static_cast<std::uint8_t>(left.status | right.status);
    if (!left.has_value || !right.has_value) out.flags |= kEpochNoValue;
    out.has_value = left.has_value && right.has_value;
    if (out.has_value) interpolate_node(track, cursor, epoch_ns, out);
  }
  out.state = (out.flags & (kEpochStatusFlags | kEpochNoValue)) != 0 ? NodeEpochState::kInvalid
                                                                     : NodeEpochState::kFresh;
  return out;
}

void EpochAligner::interpolate_node(const NodeTrack& track, std::uint64_t right, std::int64_t epoch_ns,
                                    NodeEpoch& out) const {
  const SampleHistory& h = track.history;
  // The right bracket and the consecutive valid samples before it, no loss in between.
  std::uint64_t first = right - 1;
  while (first > h.begin() && right - first < static_cast<std::uint64_t>(kLocalSamples) - 1 && !h.at(first).after_gap &&
         h.at(first - 1).has_value && h.at(first - 1).status == 0) {
    --first;
  }
  LocalSamples local;
  for (std::uint64_t p = first; p <= right; ++p) {
    const auto i = static_cast<std::size_t>(local.count++);
    // Only the samples an interpolant goes through need their instants.
    if (right - p < static_cast<std::uint64_t>(kInterpolationSamples)) {
      // Saturating: after a host clock step a bracket can span most of the int64 range.
      local.time_s[i] =
          static_cast<double>(saturating_sub(track.clock.host_time_ns(h.at(p).node_time_us), epoch_ns)) * 1e-9;
    }
    local.value_mps2[i] = h.at(p).specific_force_mps2;
  }
  const double sigma = config_.node_sigma_mps2[static_cast<std::size_t>(&track - tracks_.data())];
  const Interpolation result = interpolate(local, config_.interpolant, sample_period_s_, sigma);
  out.specific_force_mps2 = result.value_mps2;
  out.noise_gain = result.noise_gain;
  // Every sample of the node shares its clock model's error, so a timing error shifts the
  // whole window: it costs the slope times that error.
  const double timing_s = track.clock.timing_sigma_ns(h.at(right - 1).node_time_us) * 1e-9;
  const double timing_term = result.slope_mps3 * timing_s;
  out.alignment_sigma_mps2 = std::sqrt(timing_term * timing_term + result.error_sigma_mps2 * result.error_sigma_mps2);
}

NodeAlignmentStats EpochAligner::node_stats(int node) const {
  const NodeTrack& track = tracks_[index_of(node)];
  NodeAlignmentStats s = track.stats;
  s.clock_valid = track.clock.has_estimate() && !track.history.empty();
  s.clock_settled = track.clock.settled();
  if (s.clock_valid) {
    s.clock_offset_ns = track.clock.offset_ns(track.history.newest().node_time_us);
    s.clock_drift_ppm = track.clock.drift_ppm();
  }
  return s;
}

}  // namespace rimu::drivers::alignment
