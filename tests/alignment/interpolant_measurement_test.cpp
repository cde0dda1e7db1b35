// Linear against cubic interpolation on real flight dynamics: the specific force of the two
// EuRoC MAV flights (../shared/real-data/imu, its README), low-passed at a node's output
// bandwidth, sampled at the node's rate, interpolated to epoch instants at every sampling
// phase and compared with the filtered signal there. Sampling instants are exact: this is
// the interpolation error alone, without clock error or noise (those are the calibration
// test's). Prints the table of docs/alignment.md, "Interpolants"; asserts the choice it
// supports.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "drivers/alignment/interpolation.hpp"

namespace rimu::drivers::alignment {
namespace {

// The filtered signal is computed on this grid; node sampling instants and epochs lie on it.
constexpr double kFineRate_hz = 20'000.0;

struct Flight {
  std::string name;
  double rate_hz = 0.0;
  std::vector<std::array<double, 3>> rows;  // fx, fy, fz
};

Flight load(const std::string& file) {
  Flight f;
  f.name = file;
  std::ifstream in(std::string(RIMU_REAL_DATA_DIR) + "/imu/" + file);
  std::string line;
  std::getline(in, line);  // header
  double first_t = 0.0;
  double last_t = 0.0;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    char comma = 0;
    double t = 0.0;
    std::array<double, 3> v{};
    if (!(row >> t >> comma >> v[0] >> comma >> v[1] >> comma >> v[2])) continue;
    if (f.rows.empty()) first_t = t;
    last_t = t;
    f.rows.push_back(v);
  }
  if (f.rows.size() > 1) f.rate_hz = static_cast<double>(f.rows.size() - 1) / (last_t - first_t);
  return f;
}

// A node's output filter: a 4th-order Butterworth low-pass (two biquads, bilinear transform
// pre-warped to bandwidth_hz), the steep anti-alias filter a MEMS node runs before it
// decimates; a gentle filter would leave content near Nyquist that no interpolant follows.
// The raw 200 Hz rows enter linearly interpolated onto the fine grid.
std::vector<double> filtered_axis(const Flight& f, int axis, double bandwidth_hz) {
  struct Biquad {
    double b0, b1, b2, a1, a2, z1 = 0.0, z2 = 0.0;
    double operator()(double x) {
      const double y = b0 * x + z1;
      z1 = b1 * x - a1 * y + z2;
      z2 = b2 * x - a2 * y;
      return y;
    }
  };
  const double k = std::tan(std::numbers::pi * bandwidth_hz / kFineRate_hz);
  const auto section = [k](double q) {
    const double norm = 1.0 / (1.0 + k / q + k * k);
    const double b0 = k * k * norm;
    return Biquad{b0, 2.0 * b0, b0, 2.0 * (k * k - 1.0) * norm, (1.0 - k / q + k * k) * norm};
  };
  std::array<Biquad, 2> filter{section(0.54119610), section(1.3065630)};
  const auto apply = [&](double x) {
    for (Biquad& b : filter) x = b(x);
    return x;
  };
  // Start from rest at the first value rather than from zero.
  for (int i = 0; i < static_cast<int>(2 * kFineRate_hz); ++i) apply(f.rows[0][static_cast<std::size_t>(axis)]);
  const double step = f.rate_hz / kFineRate_hz;  // rows per fine step
  const auto n = static_cast<std::size_t>(static_cast<double>(f.rows.size() - 1) / step);
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double pos = static_cast<double>(i) * step;
    const auto r = static_cast<std::size_t>(pos);
    const double w = pos - static_cast<double>(r);
    out[i] = apply((1.0 - w) * f.rows[r][static_cast<std::size_t>(axis)] +
                   w * f.rows[r + 1][static_cast<std::size_t>(axis)]);
  }
  return out;
}

struct Errors {
  std::vector<double> abs_error;
  double gain_power_sum = 0.0;
  double sigma_power_sum = 0.0;
  std::size_t count = 0;
  void add(double error, double gain, double sigma = 0.0) {
    abs_error.push_back(std::abs(error));
    gain_power_sum += gain * gain;
    sigma_power_sum += sigma * sigma;
    ++count;
  }
  // What the reported interpolation sigma says the rms is, over the measured rms.
  double sigma_ratio() const { return std::sqrt(sigma_power_sum / static_cast<double>(count)) / rms(); }
  double rms() const {
    double s = 0.0;
    for (double e : abs_error) s += e * e;
    return std::sqrt(s / static_cast<double>(abs_error.size()));
  }
  double p99() {
    std::vector<double> v = abs_error;
    const auto k = static_cast<std::size_t>(0.99 * static_cast<double>(v.size()));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return v[k];
  }
  double gain() const { return std::sqrt(gain_power_sum / static_cast<double>(count)); }
};

// The cubic through two samples before the epoch and two after: one more period of latency.
double cubic_two_two(const LocalSamples& s, double& gain) {
  const int first = s.count - 4;
  double value = 0.0;
  double power = 0.0;
  for (int i = 0; i < 4; ++i) {
    double w = 1.0;
    for (int j = 0; j < 4; ++j) {
      if (j != i)
        w *= -s.time_s[static_cast<std::size_t>(first + j)] /
             (s.time_s[static_cast<std::size_t>(first + i)] - s.time_s[static_cast<std::size_t>(first + j)]);
    }
    value += w * s.value_mps2[static_cast<std::size_t>(first + i)];
    power += w * w;
  }
  gain = std::sqrt(power);
  return value;
}

struct Case {
  double rate_hz;
  double bandwidth_hz;
};

TEST(Interpolants, CubicBeatsLinearOnRealFlightsAtEveryRate) {
  std::vector<Flight> flights{load("euroc_MH_03_medium_fxyz.csv"), load("euroc_V1_03_difficult_fxyz.csv")};
  for (const Flight& f : flights) {
    ASSERT_GT(f.rows.size(), 10'000U) << RIMU_REAL_DATA_DIR << "/imu/" << f.name
                                      << " is missing or short (shared/real-data beside the clone)";
  }
  std::printf(
      "| rate / bandwidth | linear rms | linear p99 | cubic 3+1 rms | cubic 3+1 p99 | cubic 2+2 rms | "
      "cubic 2+2 p99 | noise gain linear / 3+1 / 2+2 | reported / measured rms, linear / 3+1 |\n"
      "|---|---|---|---|---|---|---|---|---|\n");
  for (const Case c : {Case{100.0, 10.0}, Case{100.0, 25.0}, Case{200.0, 40.0}, Case{1000.0, 80.0}}) {
    const auto period = static_cast<std::size_t>(kFineRate_hz / c.rate_hz);
    const double period_s = 1.0 / c.rate_hz;
    Errors linear, cubic, centred;
    for (const Flight& f : flights) {
      for (int axis = 0; axis < 3; ++axis) {
        const std::vector<double> x = filtered_axis(f, axis, c.bandwidth_hz);
        // Every sampling phase on the fine grid (capped at 10): the epoch lies `phase` fine
        // steps after a sample.
        const std::size_t phases = std::min<std::size_t>(period, 10);
        for (std::size_t p = 0; p < phases; ++p) {
          const std::size_t phase = 1 + (p * (period - 1)) / phases;
          // Skip the first second (the filter settling from its initial state).
          for (std::size_t s0 = static_cast<std::size_t>(kFineRate_hz); s0 + 3 * period < x.size(); s0 += period) {
            const std::size_t epoch = s0 + phase;
            LocalSamples local;
            // kLocalSamples samples ending one after the epoch; the last but one at s0.
            const std::size_t back = static_cast<std::size_t>(kLocalSamples - 2) * period;
            if (s0 < back) continue;
            for (int i = 0; i < kLocalSamples; ++i) {
              const std::size_t at = s0 - back + static_cast<std::size_t>(i) * period;
              local.time_s[static_cast<std::size_t>(i)] =
                  (static_cast<double>(at) - static_cast<double>(epoch)) / kFineRate_hz;
              local.value_mps2[static_cast<std::size_t>(i)] = x[at];
            }
            local.count = kLocalSamples;
            const double truth = x[epoch];
            const Interpolation lin = interpolate(local, Interpolant::kLinear, period_s, 0.0);
            const Interpolation cub = interpolate(local, Interpolant::kCubic, period_s, 0.0);
            linear.add(lin.value_mps2 - truth, lin.noise_gain, lin.error_sigma_mps2);
            cubic.add(cub.value_mps2 - truth, cub.noise_gain, cub.error_sigma_mps2);
            // 2+2: the same window moved on by one sample (the sample after the right bracket).
            LocalSamples ahead = local;
            for (int i = 0; i + 1 < kLocalSamples; ++i) {
              ahead.time_s[static_cast<std::size_t>(i)] = local.time_s[static_cast<std::size_t>(i + 1)];
              ahead.value_mps2[static_cast<std::size_t>(i)] = local.value_mps2[static_cast<std::size_t>(i + 1)];
            }
            const std::size_t next = s0 + 2 * period;
            ahead.time_s[kLocalSamples - 1] = (static_cast<double>(next) - static_cast<double>(epoch)) / kFineRate_hz;
            ahead.value_mps2[kLocalSamples - 1] = x[next];
            double gain = 1.0;
            centred.add(cubic_two_two(ahead, gain) - truth, gain);
          }
        }
      }
    }
    std::printf("| %.0f Hz / %.0f Hz | %.2e | %.2e | %.2e | %.2e | %.2e | %.2e | %.3f / %.3f / %.3f | %.2f / %.2f |\n",
                c.rate_hz, c.bandwidth_hz, linear.rms(), linear.p99(), cubic.rms(), cubic.p99(), centred.rms(),
                centred.p99(), linear.gain(), cubic.gain(), centred.gain(), linear.sigma_ratio(), cubic.sigma_ratio());
    // At a bandwidth of a quarter of the rate the cubic gains least (0.7 of linear's rms).
    EXPECT_LT(cubic.rms(), 0.8 * linear.rms()) << c.rate_hz << " Hz";
    EXPECT_LT(cubic.p99(), 0.9 * linear.p99()) << c.rate_hz << " Hz";
    // The reported interpolation sigma is of the right size: it underestimates near
    // Nyquist, where a fourth difference falls short of the fourth derivative
    // (docs/alignment.md says by how much).
    EXPECT_GT(cubic.sigma_ratio(), 0.5) << c.rate_hz << " Hz";
    EXPECT_LT(cubic.sigma_ratio(), 1.2) << c.rate_hz << " Hz";
    // The cubic's noise gain stays within 4 % of 1 (rms over phases), linear's below 1.
    EXPECT_LT(cubic.gain(), 1.04);
    EXPECT_LT(linear.gain(), 1.0);
  }
}

}  // namespace
}  // namespace rimu::drivers::alignment
