#pragma once
// Settings of the EpochAligner, with the defaults named and their units beside them.

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "drivers/alignment/configuration_error.hpp"
#include "drivers/alignment/interpolation.hpp"
#include "drivers/alignment/node_clock.hpp"
#include "drivers/node_sample.hpp"

namespace rimu::drivers::alignment {

inline constexpr double kDefaultSampleRate_hz = 100.0;  // protocol.md, Timing
inline constexpr double kMaxSampleRate_hz = 1000.0;
inline constexpr std::int64_t kDefaultLatencyBudget_ns = 20'000'000;
inline constexpr int kDefaultStaleAfter_periods = 3;
// Past this much undelivered output (a host clock step forward, a long stall of the caller),
// epochs are skipped rather than emitted in a flood, and counted.
inline constexpr std::int64_t kDefaultMaxBacklog_ns = 1'000'000'000;
// Samples kept per node for interpolation; bounds latency_budget_ns (see find_config_error).
inline constexpr std::size_t kSampleHistoryCapacity = 256;
// protocol.md's sensor noise (1 sigma, white): what the slope and curvature estimates of the
// alignment uncertainty take out as noise when the node's own figure is not given.
inline constexpr double kDefaultNodeSigma_mps2 = 0.01;

constexpr std::array<double, kMaxNodes> filled(double v) {
  std::array<double, kMaxNodes> a{};
  a.fill(v);
  return a;
}

struct AlignerConfig {
  int node_count = 7;                             // nodes 1..node_count, at most kMaxNodes
  double sample_rate_hz = kDefaultSampleRate_hz;  // the nodes' nominal rate
  double epoch_rate_hz = kDefaultSampleRate_hz;   // the output grid's rate
  std::int64_t latency_budget_ns = kDefaultLatencyBudget_ns;
  int stale_after_periods = kDefaultStaleAfter_periods;  // sample periods without a sample
  std::int64_t max_backlog_ns = kDefaultMaxBacklog_ns;
  // docs/alignment.md, "Interpolants", measures the two on real flight data.
  Interpolant interpolant = Interpolant::kCubic;
  // Per node (node k at [k - 1]), its white noise; only the alignment uncertainty reads it.
  std::array<double, kMaxNodes> node_sigma_mps2 = filled(kDefaultNodeSigma_mps2);
  NodeClockConfig clock{};
};

// The first setting the EpochAligner would refuse, with one sentence naming it and its value;
// nullopt when the configuration is usable. The EpochAligner throws exactly this.
std::optional<ConfigurationError> find_config_error(const AlignerConfig& config);

// find_config_error's sentence, empty when the configuration is usable.
std::string describe_config_error(const AlignerConfig& config);

}  // namespace rimu::drivers::alignment
