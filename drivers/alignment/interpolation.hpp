#pragma once
// One node's value at an epoch instant from its samples around it, and what the interpolation
// costs in accuracy: the weights' gain on the node's white noise and a standard uncertainty of
// the interpolation error from the signal's local curvature (docs/alignment.md, "Alignment
// uncertainty"). Pure arithmetic on a fixed-size window: no allocation, O(kLocalSamples).

#include <array>
#include <cstdint>

namespace rimu::drivers::alignment {

enum class Interpolant : std::uint8_t {
  kLinear,  // through the two samples that bracket the epoch
  kCubic,   // through three samples at or before the epoch and the one after: the same wait
};

// Differences over this many consecutive samples (ending at the right bracket) estimate the
// local curvature: enough that the node's noise averages down, few enough to follow a shock.
inline constexpr int kCurvatureDifferences = 8;
// The samples an interpolation may look at: the right bracket and up to this many before it.
inline constexpr int kLocalSamples = kCurvatureDifferences + 4;
// The most samples an interpolant goes through (the cubic's four).
inline constexpr int kInterpolationSamples = 4;

// Consecutive samples of one node (no loss between them), oldest first; the last is the right
// bracket (after the epoch), the one before it the left (at or before it).
struct LocalSamples {
  // Relative to the epoch instant; read for the last kInterpolationSamples only (the
  // curvature estimates take the samples as evenly spaced by the nominal period).
  std::array<double, kLocalSamples> time_s{};
  std::array<double, kLocalSamples> value_mps2{};
  int count = 0;  // 2..kLocalSamples
};

struct Interpolation {
  double value_mps2 = 0.0;
  // sqrt(sum of squared weights): white node noise of sigma comes out as sigma * noise_gain.
  double noise_gain = 1.0;
  // Standard uncertainty of the interpolation error (the signal's curvature between samples).
  double error_sigma_mps2 = 0.0;
  // The signal's local slope (m/s^2 per s), less the part the node's noise explains: what a
  // timing error multiplies.
  double slope_mps3 = 0.0;
};

// `period_s` is the nominal sample spacing and `node_sigma_mps2` the node's white noise, whose
// expected share is taken out of the slope and curvature estimates (so that a node at rest
// reports ~0, not noise). A cubic needs five samples (four for the fit, a fifth for its error
// term); with fewer it falls back to linear.
Interpolation interpolate(const LocalSamples& samples, Interpolant interpolant, double period_s,
                          double node_sigma_mps2);

}  // namespace rimu::drivers::alignment
