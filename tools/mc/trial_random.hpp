#pragma once
// The random numbers of one Monte Carlo trial. Each trial owns a generator seeded from
// (run seed, trial index) alone, so a trial draws the same numbers whichever thread runs it
// and however many threads there are: results depend on --seed, never on --threads.
//
// Hand-written rather than <random> because std::normal_distribution's algorithm is left to
// the standard library, and the CSVs must be identical under libstdc++ and libc++.

#include <cmath>
#include <cstdint>
#include <numbers>

namespace rimu::mc {

// Steele, Lea & Flood's SplitMix64 finaliser: turns nearby integers into unrelated seeds.
constexpr std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30U)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27U)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31U);
}

// xoshiro256** (Blackman & Vigna): small state, fast, and passes BigCrush.
class TrialRandom {
 public:
  TrialRandom(std::uint64_t seed, std::uint64_t trial_index) {
    std::uint64_t sm = seed;
    const std::uint64_t seed_mix = splitmix64(sm);
    std::uint64_t state = seed_mix ^ (trial_index * 0xd1b54a32d192ed03ULL);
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

  // Uniform in (0, 1]: never 0, so log() below is finite.
  double uniform() { return (static_cast<double>(next() >> 11U) + 1.0) * 0x1.0p-53; }

  bool coin() { return (next() >> 63U) != 0; }

  // Standard normal by Box-Muller; the second value of each pair is kept for the next call.
  double gaussian() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double radius = std::sqrt(-2.0 * std::log(uniform()));
    const double angle = 2.0 * std::numbers::pi * uniform();
    spare_ = radius * std::sin(angle);
    has_spare_ = true;
    return radius * std::cos(angle);
  }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) {
    return (x << static_cast<unsigned>(k)) | (x >> static_cast<unsigned>(64 - k));
  }

  std::uint64_t s_[4]{};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace rimu::mc
