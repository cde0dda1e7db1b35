#pragma once
// The random numbers of the stand-alone tools (rimu-sim, rimu-mc): one generator, xoshiro256**
// (Blackman & Vigna: four words of state, a few ns per draw, passes BigCrush), seeded through
// SplitMix64 from a run seed and a stream key, so every stream is a function of the seed and
// what the stream is for alone.
//
// Hand-written rather than <random> because std::normal_distribution's algorithm is left to
// the standard library, and the tools' logs and CSVs must be byte-identical under libstdc++
// and libc++. Every transform here is part of those outputs' definition: changing one changes
// every log and figure generated from a seed (tests/mc and tests/sim pin the first draws).

#include <cmath>
#include <cstdint>
#include <numbers>

namespace rimu::random {

// Steele, Lea & Flood's SplitMix64 step: turns nearby integers into unrelated 64-bit words.
constexpr std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30U)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27U)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31U);
}

// The key of a stream named by one or two integers (a trial index; a purpose and an index).
// Odd multipliers keep neighbouring names apart before SplitMix64 spreads them.
constexpr std::uint64_t stream_key(std::uint64_t first) { return first * 0xd1b54a32d192ed03ULL; }
constexpr std::uint64_t stream_key(std::uint64_t first, std::uint64_t second) {
  return stream_key(first) ^ (second * 0x8cb92ba72f3d8dd7ULL);
}

class Xoshiro256StarStar {
 public:
  Xoshiro256StarStar(std::uint64_t seed, std::uint64_t key) {
    std::uint64_t sm = seed;
    std::uint64_t state = splitmix64(sm) ^ key;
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

  // Uniform in [0, 1): the top 53 bits.
  double uniform_from_zero() { return static_cast<double>(next() >> 11U) * 0x1.0p-53; }
  // Uniform in (0, 1]: never 0, so its log() is finite.
  double uniform_above_zero() { return (static_cast<double>(next() >> 11U) + 1.0) * 0x1.0p-53; }
  // The top bit.
  bool coin() { return (next() >> 63U) != 0; }
  // Uniform integer in [0, n); n > 0. Lemire's multiply-shift on the top 32 bits: the bias is
  // below 2^-32 for the small n the tools use.
  std::uint32_t below(std::uint32_t n) {
    return static_cast<std::uint32_t>(((next() >> 32U) * static_cast<std::uint64_t>(n)) >> 32U);
  }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) {
    return (x << static_cast<unsigned>(k)) | (x >> static_cast<unsigned>(64 - k));
  }

  std::uint64_t s_[4]{};
};

// Standard normal by Box-Muller from two (0, 1] draws: the cosine is returned, the sine kept
// for the next call. rimu-mc's trials draw these.
class BoxMullerNormal {
 public:
  double operator()(Xoshiro256StarStar& bits) {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double radius = std::sqrt(-2.0 * std::log(bits.uniform_above_zero()));
    const double angle = 2.0 * std::numbers::pi * bits.uniform_above_zero();
    spare_ = radius * std::sin(angle);
    has_spare_ = true;
    return radius * std::cos(angle);
  }

 private:
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// Standard normal by Marsaglia's polar method from [0, 1) draws: the first value of each pair
// is returned, the second kept for the next call. rimu-sim's streams draw these.
class PolarNormal {
 public:
  double operator()(Xoshiro256StarStar& bits) {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u = 0.0;
    double v = 0.0;
    double s = 0.0;
    do {
      u = 2.0 * bits.uniform_from_zero() - 1.0;
      v = 2.0 * bits.uniform_from_zero() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double scale = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * scale;
    has_spare_ = true;
    return u * scale;
  }

 private:
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace rimu::random
