#pragma once
// NodeClock: the online map from one node's free-running clock to the host clock.
//
// Each sample gives a point (x = node time, y = host receive time - node time - the minimum
// receive latency). A receive latency is never negative, so every y lies on or above the true
// offset line and the informative part is the lower envelope; averaging would be biased by
// the mean latency. The points are min-filtered into fixed node-time bins (a bin's lowest
// point is the only one that can be a hull vertex there, give or take), and a sliding window
// of bins is fitted by the posterior mean over the lines under their lower hull
// (lower_envelope_fit.hpp), the latency scale being learnt from the bins.
// docs/alignment.md argues the choice and the bounds.
//
// Pure: time is always an argument, no clock is read; fixed capacity (kMaxClockBins bins),
// no allocation after construction.

#include <array>
#include <cstddef>
#include <cstdint>
#include <utility>

#include "drivers/alignment/lower_envelope_fit.hpp"

namespace rimu::drivers::alignment {

inline constexpr std::size_t kMaxClockBins = 128;

// protocol.md, Timing: frames reach the host 0.1 ms or more after sampling. That floor is the
// wire time of an 8-byte classic frame at 1 Mbit/s (~111 bits); it cannot be told apart
// from the clock offset, so it is a stated constant, not estimated.
inline constexpr std::int64_t kDefaultMinReceiveLatency_ns = 100'000;
inline constexpr std::int64_t kDefaultClockBin_us = 250'000;
inline constexpr int kDefaultClockWindow_bins = 128;  // 32 s window
// The receive-latency spread assumed until the bins themselves tell it: protocol.md's
// 0.1-5 ms, whose flat density has this scale.
inline constexpr double kDefaultLatencyScale_ns = 4.9e6;
inline constexpr double kDefaultMaxDrift_ppm = 200.0;  // protocol: +/-100 ppm, with margin
inline constexpr std::int64_t kDefaultClockSettle_us = 2'000'000;
// A point further below the fitted line than any error the fit can have means the host clock
// (CLOCK_REALTIME) or the node clock stepped; a whole bin further above than any plausible
// latency means the same in the other direction. Either way the history no longer applies.
inline constexpr std::int64_t kDefaultClockStepBack_ns = 10'000'000;
inline constexpr std::int64_t kDefaultClockStepForward_ns = 1'000'000'000;
// A slower path (an adapter reconnected through a buffer) keeps every bin late; a stall of the
// host or of the sender delays one or two and then delivers the backlog in a burst whose last
// frames are on time. Restarting the model for a stall takes the node out of FDI for the
// settle time (2 s after a 0.35 s hiccup, seen in the systemd guest on a loaded host), so a
// forward step is this many consecutive late bins; the late ones stay out of the fit.
inline constexpr int kClockStepForwardBins = 3;

struct NodeClockConfig {
  std::int64_t min_receive_latency_ns = kDefaultMinReceiveLatency_ns;
  std::int64_t bin_us = kDefaultClockBin_us;
  double prior_latency_scale_ns = kDefaultLatencyScale_ns;
  int window_bins = kDefaultClockWindow_bins;
  double max_drift_ppm = kDefaultMaxDrift_ppm;
  std::int64_t settle_us = kDefaultClockSettle_us;
  std::int64_t step_back_ns = kDefaultClockStepBack_ns;
  std::int64_t step_forward_ns = kDefaultClockStepForward_ns;
};

class NodeClock {
 public:
  enum class Observation : std::uint8_t {
    kUsed,       // the point joined the estimate
    kStepReset,  // a clock step was detected: the history was dropped, the point starts anew
  };

  explicit NodeClock(const NodeClockConfig& config = {});

  // One in-order sample: node time (64-bit, unwrapped) and the host's receive timestamp.
  Observation observe(std::int64_t node_time_us, std::int64_t host_receive_ns);

  // Forget everything (the node rebooted: its clock is a new one).
  void reset();

  bool has_estimate() const { return has_fit_; }
  // The node has been observed long enough (settle_us of node time) for the stated bounds.
  bool settled() const { return has_fit_ && span_us() >= config_.settle_us; }
  // Node time covered by the points in the current window.
  std::int64_t span_us() const;

  // Estimated host time (CLOCK_REALTIME ns) of the instant the node's clock read node_time_us.
  // Only meaningful when has_estimate().
  std::int64_t host_time_ns(std::int64_t node_time_us) const;
  // host_time_ns(t) - 1000 t: the offset of the host clock over the node clock at node time t.
  std::int64_t offset_ns(std::int64_t node_time_us) const;
  // Rate error of the node clock against the host clock; positive: the node clock runs fast.
  double drift_ppm() const;
  // Standard uncertainty (ns) of host_time_ns(node_time_us): the posterior spread of the
  // envelope line at that node time (lower_envelope_fit.hpp), so it grows with the distance
  // from the window's centre of mass and shrinks as the window fills with low latencies.
  // Only meaningful when has_estimate().
  double timing_sigma_ns(std::int64_t node_time_us) const;

  // Counts fits; changes whenever host_time_ns() may give a different answer.
  std::uint64_t fit_version() const { return fit_version_; }
  std::uint64_t step_resets() const { return step_resets_; }

 private:
  struct Bin {
    std::int64_t index = 0;      // floor(node time / bin_us)
    std::int64_t x_us = 0;       // node time of the bin's lowest point
    std::int64_t y_ns = 0;       // host - 1000 * node - min latency at that point
    std::int64_t count = 0;      // samples in the bin
    std::int64_t sum_dx_us = 0;  // sum of (node time - index * bin_us): their mean node time
  };

  static Bin open_bin(std::int64_t x_us, std::int64_t y_ns, std::int64_t bin_us);
  std::int64_t envelope_y_ns(std::int64_t x_us, std::int64_t host_ns) const;
  double fitted_y_ns(std::int64_t x_us) const;
  void start(std::int64_t x_us, std::int64_t y_ns);
  void close_open_bin(std::int64_t new_index);
  bool warming_up() const;
  void refit();
  double latency_scale_ns();

  NodeClockConfig config_;
  double max_slope_ = 0.0;  // ns of y per us of x

  std::array<Bin, kMaxClockBins> bins_{};  // closed bins, ring, oldest at first_
  std::size_t first_ = 0;
  std::size_t count_ = 0;
  Bin open_{};
  bool has_open_ = false;
  std::int64_t start_x_us_ = 0;  // first node time since the last (re)start
  std::int64_t last_x_us_ = 0;

  bool has_fit_ = false;
  std::int64_t anchor_x_us_ = 0;  // the fit is y = anchor_y + height + slope * (x - anchor_x)
  std::int64_t anchor_y_ns_ = 0;
  double height_ns_ = 0.0;
  double slope_ = 0.0;
  double fit_mean_x_us_ = 0.0;  // relative to anchor_x_us_: where the posterior was taken
  double slope_variance_ = 0.0;
  double height_variance_ = 0.0;
  double height_slope_covariance_ = 0.0;
  std::uint64_t fit_version_ = 0;
  std::uint64_t step_resets_ = 0;
  int late_bins_ = 0;  // consecutive closed bins later than step_forward_ns (kept out of the fit)

  std::array<EnvelopePoint, kMaxClockBins + 1> points_{};
  std::array<EnvelopePoint, kMaxClockBins + 1> hull_{};
  // latency_scale_ns's scratch: each closed bin's minimum above the fit and its weight n + 1
  std::array<std::pair<double, double>, kMaxClockBins> excess_{};
};

}  // namespace rimu::drivers::alignment
