#pragma once
// The simulator's random numbers. Every draw comes from --seed through a stream named by what
// it is for (a node's noise, a node's bus delays, one kind of background traffic), so that
// adding background traffic or a fault to one node leaves every other node's draws unchanged,
// and a scenario's output depends on the seed alone. The generator and its transforms are the
// tools' one (tools/random).

#include <cmath>
#include <cstdint>

#include "tools/random/xoshiro256.hpp"

namespace rimu::sim {

// What a stream is for; the values are part of the output's definition (changing one changes
// every log generated from a seed), so they are fixed here and never reused.
enum class RandomPurpose : std::uint64_t {
  node_clock = 1,   // offset, drift, phase, counter start, reboot clock of one node
  node_sensor = 2,  // white noise and bias walk of one node
  node_bus = 3,     // latency, tail and drops of one node's frames
  background = 4,   // one kind of unrelated traffic
};

class RandomStream {
 public:
  RandomStream(std::uint64_t seed, RandomPurpose purpose, std::uint64_t index)
      : bits_(seed, random::stream_key(static_cast<std::uint64_t>(purpose), index)) {}

  std::uint64_t next() { return bits_.next(); }

  // Uniform in [0, 1).
  double uniform() { return bits_.uniform_from_zero(); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [0, n); n > 0.
  std::uint32_t below(std::uint32_t n) { return bits_.below(n); }
  // Exponential with the given mean (inter-arrival times of a Poisson process).
  double exponential(double mean) { return -mean * std::log1p(-uniform()); }

  // Standard normal (Marsaglia's polar method).
  double normal() { return normal_(bits_); }

 private:
  random::Xoshiro256StarStar bits_;
  random::PolarNormal normal_;
};

}  // namespace rimu::sim
