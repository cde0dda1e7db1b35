#pragma once
// The overlapping Allan deviation of an evenly sampled series (IEEE Std 952-1997, annex C;
// IEEE Std 1293 for accelerometers), and the three noise terms read from its standard
// slopes. Pure: no I/O; the series and its sample period come in.

#include <optional>
#include <span>
#include <vector>

namespace rimu::cal {

struct AllanPoint {
  double tau_s = 0.0;
  double deviation = 0.0;  // in the series' unit (m/s^2)
  // One-sigma relative uncertainty of `deviation`: 1/sqrt(2 (n/m - 1)), the non-overlapping
  // estimator's, which bounds the overlapping one's from above.
  double relative_error = 0.0;
  std::size_t cluster = 0;  // m: tau = m * sample period
};

// Cluster sizes from 1 to a tenth of the record (above that, a handful of independent
// clusters are left and the estimate's error passes ~25 %), about kPointsPerDecade per
// decade, each once. Empty when the series has fewer than kMinSamples samples.
inline constexpr int kPointsPerDecade = 12;
inline constexpr std::size_t kMinSamples = 100;
std::vector<AllanPoint> overlapping_allan_deviation(std::span<const double> series, double sample_period_s);

// A term read off the curve; `resolved` false when the record is too short to show it. The
// value is then what the curve's end allows in this record (for the walk, its last point read
// as a +1/2 line; for the bias instability, a minimum that may lie further on): a bound on
// this realisation, not an estimate of the sensor's.
struct NoiseTerm {
  double value = 0.0;
  bool resolved = false;
};

struct NoiseParameters {
  // White noise: the -1/2 line, N = deviation at tau = 1 s (m/s/sqrt(s)), and the sigma of
  // one sample at the series' rate it is equivalent to (N / sqrt(period)).
  double white_density = 0.0;
  double white_sigma = 0.0;
  std::size_t white_points = 0;  // curve points the -1/2 line was fitted to
  // Bias instability: the curve's minimum / 0.664 (sqrt(2 ln 2 / pi), flicker's flat floor).
  NoiseTerm bias_instability;
  double bias_instability_tau_s = 0.0;
  // Rate random walk: the +1/2 line, K = deviation at tau = 3 s (m/s^2/sqrt(s)).
  NoiseTerm random_walk;
  std::size_t random_walk_points = 0;
  // The steepest local slope before the minimum. No noise term falls faster than -1/2 (white
  // phase noise, -1, is not an accelerometer's); steeper is a periodic signal: vibration, a
  // rotor, motion. Below kNotAtRestSlope the record is not static and sigma is not its noise.
  double steepest_slope = 0.0;
};
inline constexpr double kNotAtRestSlope = -0.75;

inline constexpr double kFlickerFloorFactor = 0.664;
// The curve's local log-log slope is taken over +/- kSlopeWindow points (half a decade each
// way): a point-to-point slope at the long end is mostly the estimator's noise.
inline constexpr int kSlopeWindow = 6;
// White-noise points: local slope at most -0.4 (the next term then adds under ~5 % to the
// deviation). Random-walk points: beyond the minimum, rising (slope at least +0.15, which a
// flat bias-instability floor is not) and with the walk at least half their variance once
// the white term is subtracted; K is read from that remainder, so white noise does not bias it.
inline constexpr double kWhiteSlopeLimit = -0.4;
inline constexpr double kRandomWalkSlopeLimit = 0.15;

// Throws std::invalid_argument for a curve with fewer than three points.
NoiseParameters fit_noise_parameters(std::span<const AllanPoint> curve, double sample_period_s);

}  // namespace rimu::cal
