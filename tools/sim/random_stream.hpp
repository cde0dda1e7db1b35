#pragma once
// The simulator's random numbers. Every draw comes from --seed through a stream named by what
// it is for (a node's noise, a node's bus delays, one kind of background traffic), so that
// adding background traffic or a fault to one node leaves every other node's draws unchanged,
// and a scenario's output depends on the seed alone.
//
// Hand-written rather than <random>: std::normal_distribution's algorithm is up to the
// standard library, and logs must be byte-identical under libstdc++ and libc++.

#include <cmath>
#include <cstdint>

namespace rimu::sim {

// Steele, Lea & Flood's SplitMix64 step: turns nearby integers into unrelated 64-bit words.
constexpr std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30U)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27U)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31U);
}

// What a stream is for; the values are part of the output's definition (changing one changes
// every log generated from a seed), so they are fixed here and never reused.
enum class RandomPurpose : std::uint64_t {
  node_clock = 1,      // offset, drift, phase, counter start, reboot clock of one node
  node_sensor = 2,     // white noise and bias walk of one node
  node_bus = 3,        // latency, tail and drops of one node's frames
  background = 4,      // one kind of unrelated traffic
};

// xoshiro256** (Blackman & Vigna): four words of state, a few ns per draw, passes BigCrush.
class RandomStream {
 public:
  RandomStream(std::uint64_t seed, RandomPurpose purpose, std::uint64_t index) {
    std::uint64_t sm = seed;
    std::uint64_t state = splitmix64(sm) ^ (static_cast<std::uint64_t>(purpose) * 0xd1b54a32d192ed03ULL) ^
                          (index * 0x8cb92ba72f3d8dd7ULL);
    for (auto& word : s_) word = splitmix64(state);
  }

  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5U, 7) * 9U;
    const std::uint64_t t = s_[1] << 17U;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11U) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [0, n); n > 0. Lemire's multiply-shift: the bias is below 2^-32 for
  // the small n used here.
  std::uint32_t below(std::uint32_t n) {
    return static_cast<std::uint32_t>(((next() >> 32U) * static_cast<std::uint64_t>(n)) >> 32U);
  }
  // Exponential with the given mean (inter-arrival times of a Poisson process).
  double exponential(double mean) { return -mean * std::log1p(-uniform()); }

  // Standard normal, Marsaglia's polar method; the second value of each pair is kept.
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u = 0.0;
    double v = 0.0;
    double s = 0.0;
    do {
      u = 2.0 * uniform() - 1.0;
      v = 2.0 * uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double scale = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * scale;
    has_spare_ = true;
    return u * scale;
  }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) {
    return (x << static_cast<unsigned>(k)) | (x >> static_cast<unsigned>(64 - k));
  }

  std::uint64_t s_[4]{};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace rimu::sim
