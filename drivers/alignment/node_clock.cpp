#include "drivers/alignment/node_clock.hpp"

#include <algorithm>
#include <cmath>
#include <span>

#include "drivers/alignment/saturating_time.hpp"

namespace rimu::drivers::alignment {
namespace {

std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  const std::int64_t q = a / b;
  return (a % b != 0 && (a < 0) != (b < 0)) ? q - 1 : q;
}

// Where latency_scale_ns censors the bin minima: a sixteenth of a frame spacing keeps the
// queueing's growth of the density within about 10 % (1 kHz, flat 0.1-5 ms) and leaves 100 Hz
// and 200 Hz uncensored; at least kMinBelowCap minima at or below the cap.
constexpr double kCensorSpacings = 0.0625;
constexpr std::size_t kMinBelowCap = 4;

}  // namespace

NodeClock::Bin NodeClock::open_bin(std::int64_t x_us, std::int64_t y_ns, std::int64_t bin_us) {
  Bin b;
  b.index = floor_div(x_us, bin_us);
  b.x_us = x_us;
  b.y_ns = y_ns;
  b.count = 1;
  b.sum_dx_us = x_us - b.index * bin_us;
  return b;
}

NodeClock::NodeClock(const NodeClockConfig& config) : config_(config), max_slope_(config.max_drift_ppm * 1e-3) {}

void NodeClock::reset() {
  first_ = 0;
  count_ = 0;
  late_bins_ = 0;
  has_open_ = false;
  has_fit_ = false;
  ++fit_version_;
}

std::int64_t NodeClock::span_us() const { return has_open_ ? last_x_us_ - start_x_us_ : 0; }

std::int64_t NodeClock::envelope_y_ns(std::int64_t x_us, std::int64_t host_ns) const {
  return saturating_sub(saturating_sub(host_ns, 1000 * x_us), config_.min_receive_latency_ns);
}

double NodeClock::fitted_y_ns(std::int64_t x_us) const {
  return static_cast<double>(anchor_y_ns_) + height_ns_ + slope_ * static_cast<double>(x_us - anchor_x_us_);
}

std::int64_t NodeClock::offset_ns(std::int64_t node_time_us) const {
  return anchor_y_ns_ + std::llround(height_ns_ + slope_ * static_cast<double>(node_time_us - anchor_x_us_));
}

std::int64_t NodeClock::host_time_ns(std::int64_t node_time_us) const {
  return 1000 * node_time_us + offset_ns(node_time_us);
}

double NodeClock::drift_ppm() const {
  // host advances (1000 + slope) ns per node microsecond
  return -slope_ / (1000.0 + slope_) * 1e6;
}

double NodeClock::timing_sigma_ns(std::int64_t node_time_us) const {
  const double dx = static_cast<double>(node_time_us - anchor_x_us_) - fit_mean_x_us_;
  const double variance = height_variance_ + 2.0 * height_slope_covariance_ * dx + slope_variance_ * dx * dx;
  return std::sqrt(std::max(0.0, variance));
}

bool NodeClock::warming_up() const { return span_us() < 2 * config_.settle_us; }

void NodeClock::start(std::int64_t x_us, std::int64_t y_ns) {
  first_ = 0;
  count_ = 0;
  late_bins_ = 0;
  open_ = open_bin(x_us, y_ns, config_.bin_us);
  has_open_ = true;
  start_x_us_ = x_us;
  last_x_us_ = x_us;
  refit();
}

NodeClock::Observation NodeClock::observe(std::int64_t node_time_us, std::int64_t host_receive_ns) {
  const std::int64_t y = envelope_y_ns(node_time_us, host_receive_ns);
  if (!has_open_) {
    start(node_time_us, y);
    return Observation::kUsed;
  }
  if (settled() && static_cast<double>(y) - fitted_y_ns(node_time_us) < -static_cast<double>(config_.step_back_ns)) {
    ++step_resets_;
    start(node_time_us, y);
    return Observation::kStepReset;
  }
  const std::int64_t index = floor_div(node_time_us, config_.bin_us);
  if (index < open_.index) {
    // Node time went back: the sequencer calls that a reboot and resets us first, so this
    // is a caller's misuse; starting anew is the only answer that keeps the estimate honest.
    ++step_resets_;
    start(node_time_us, y);
    return Observation::kStepReset;
  }
  last_x_us_ = node_time_us;
  if (index == open_.index) {
    ++open_.count;
    open_.sum_dx_us += node_time_us - index * config_.bin_us;
    if (y < open_.y_ns) {
      open_.x_us = node_time_us;
      open_.y_ns = y;
      // Once warm, a bin's new minimum waits for the bin to close: the slope is known well
      // enough that a quarter-second-old fit extrapolates within a microsecond.
      if (warming_up()) refit();
    }
    return Observation::kUsed;
  }
  if (settled() &&
      static_cast<double>(open_.y_ns) - fitted_y_ns(open_.x_us) > static_cast<double>(config_.step_forward_ns)) {
    if (++late_bins_ >= kClockStepForwardBins) {
      ++step_resets_;
      start(node_time_us, y);
      return Observation::kStepReset;
    }
    open_ = open_bin(node_time_us, y, config_.bin_us);
    return Observation::kUsed;
  }
  late_bins_ = 0;
  close_open_bin(index);
  open_ = open_bin(node_time_us, y, config_.bin_us);
  refit();
  return Observation::kUsed;
}

void NodeClock::close_open_bin(std::int64_t new_index) {
  if (count_ == bins_.size()) {
    first_ = (first_ + 1) % bins_.size();
    --count_;
  }
  bins_[(first_ + count_) % bins_.size()] = open_;
  ++count_;
  const std::int64_t oldest_kept = new_index - config_.window_bins + 1;
  while (count_ > 0 && bins_[first_].index < oldest_kept) {
    first_ = (first_ + 1) % bins_.size();
    --count_;
  }
}

double NodeClock::latency_scale_ns() {
  // A bin's lowest of n excesses of density 1/s near zero exceeds e with probability about
  // exp(-(n + 1) e / s), an exponential of mean s / (n + 1). Only the density near zero matters
  // (the hull's points are the window's lowest), but a node's frames queue behind its own late
  // ones, so within a frame spacing of the floor the density grows: at 1 kHz with flat
  // 0.1-5 ms latencies it doubles by half a spacing, and the plain mean of the minima learnt
  // about half the scale there (the clock's tau came out 1.7x short, docs/alignment.md). So
  // the minima are censored at a cap of kCensorSpacings frame spacings (raised to the
  // kMinBelowCap-th lowest minimum while fewer are below it: the first seconds), and the scale
  // is the censored exponential's maximum likelihood: the sum of (n + 1) min(e, cap) over the
  // number of minima at or below the cap. Bin minima, not all points, so that occasional long
  // delays do not inflate it.
  constexpr std::size_t kMinBins = 4;
  if (!has_fit_ || count_ < kMinBins) return config_.prior_latency_scale_ns;
  std::int64_t samples = 0;
  for (std::size_t i = 0; i < count_; ++i) {
    const Bin& b = bins_[(first_ + i) % bins_.size()];
    samples += b.count;
    excess_[i] = {std::max(0.0, static_cast<double>(b.y_ns) - fitted_y_ns(b.x_us)), static_cast<double>(b.count + 1)};
  }
  const double spacing_ns =
      1e3 * static_cast<double>(config_.bin_us) * static_cast<double>(count_) / static_cast<double>(samples);
  const auto end = excess_.begin() + static_cast<std::ptrdiff_t>(count_);
  double cap_ns = kCensorSpacings * spacing_ns;
  const std::size_t wanted = std::min(kMinBelowCap, count_);
  if (static_cast<std::size_t>(std::count_if(excess_.begin(), end, [&](const auto& e) { return e.first <= cap_ns; })) <
      wanted) {
    const auto kth = excess_.begin() + static_cast<std::ptrdiff_t>(wanted - 1);
    std::nth_element(excess_.begin(), kth, end, [](const auto& a, const auto& b) { return a.first < b.first; });
    cap_ns = kth->first;
  }
  double exposure = 0.0;
  std::size_t below_cap = 0;
  for (auto it = excess_.begin(); it != end; ++it) {
    exposure += it->second * std::min(it->first, cap_ns);
    if (it->first <= cap_ns) ++below_cap;
  }
  return std::clamp(exposure / static_cast<double>(below_cap), 1e3, 1e9);
}

void NodeClock::refit() {
  // Coordinates relative to the newest point keep the doubles exact (a CLOCK_REALTIME
  // nanosecond count does not fit a double's mantissa).
  const std::int64_t ref_x = open_.x_us;
  const std::int64_t ref_y = open_.y_ns;
  std::size_t n = 0;
  std::int64_t samples = 0;
  double sum_x = 0.0;
  const auto add = [&](const Bin& b) {
    points_[n++] = {static_cast<double>(b.x_us - ref_x), static_cast<double>(b.y_ns - ref_y)};
    samples += b.count;
    sum_x += static_cast<double>(b.count * (b.index * config_.bin_us - ref_x) + b.sum_dx_us);
  };
  for (std::size_t i = 0; i < count_; ++i) add(bins_[(first_ + i) % bins_.size()]);
  add(open_);
  const double mean_x = sum_x / static_cast<double>(samples);
  const double scale = latency_scale_ns();
  const std::span<const EnvelopePoint> hull =
      lower_hull(std::span(points_.data(), n), std::span(hull_.data(), hull_.size()));
  const EnvelopeLine line = posterior_mean_line(hull, mean_x, static_cast<double>(samples), scale, max_slope_);
  anchor_x_us_ = ref_x;
  anchor_y_ns_ = ref_y;
  height_ns_ = line.height - line.slope * mean_x;
  slope_ = line.slope;
  fit_mean_x_us_ = mean_x;
  slope_variance_ = line.slope_variance;
  height_variance_ = line.height_variance;
  height_slope_covariance_ = line.height_slope_covariance;
  has_fit_ = true;
  ++fit_version_;
}

}  // namespace rimu::drivers::alignment
