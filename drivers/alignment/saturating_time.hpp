#pragma once
// Host times are int64 nanoseconds since 1970, which end in April 2262. A time plus a
// duration (a latency budget, a backlog) near either end overflows: undefined behaviour,
// and in a release build the aligner's grid arithmetic wrapped and `rimud --replay` of a
// log dated 2262 spun forever. Times reach those ends from candump logs (up to
// 9223372035 s) and from the fuzzers, so every sum of a time and a duration saturates.

#include <cstdint>
#include <limits>

namespace rimu::drivers::alignment {

inline constexpr std::int64_t kLatestTime_ns = std::numeric_limits<std::int64_t>::max();
inline constexpr std::int64_t kEarliestTime_ns = std::numeric_limits<std::int64_t>::min();

constexpr std::int64_t saturating_add(std::int64_t a, std::int64_t b) {
  std::int64_t sum = 0;
  if (__builtin_add_overflow(a, b, &sum)) return b > 0 ? kLatestTime_ns : kEarliestTime_ns;
  return sum;
}

constexpr std::int64_t saturating_sub(std::int64_t a, std::int64_t b) {
  std::int64_t difference = 0;
  if (__builtin_sub_overflow(a, b, &difference)) return b < 0 ? kLatestTime_ns : kEarliestTime_ns;
  return difference;
}

}  // namespace rimu::drivers::alignment
