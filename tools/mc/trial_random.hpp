#pragma once
// The random numbers of one Monte Carlo trial. Each trial owns a generator seeded from
// (run seed, trial index) alone, so a trial draws the same numbers whichever thread runs it
// and however many threads there are: results depend on --seed, never on --threads.
// The generator and its transforms are the tools' one (tools/random).

#include <cstdint>

#include "tools/random/xoshiro256.hpp"

namespace rimu::mc {

class TrialRandom {
 public:
  TrialRandom(std::uint64_t seed, std::uint64_t trial_index) : bits_(seed, random::stream_key(trial_index)) {}

  std::uint64_t next() { return bits_.next(); }
  // Uniform in (0, 1].
  double uniform() { return bits_.uniform_above_zero(); }
  bool coin() { return bits_.coin(); }
  // Standard normal (Box-Muller).
  double gaussian() { return normal_(bits_); }

 private:
  random::Xoshiro256StarStar bits_;
  random::BoxMullerNormal normal_;
};

}  // namespace rimu::mc
