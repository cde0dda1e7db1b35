#pragma once
// The host's wall clock in nanoseconds since the Unix epoch: the time base protocol.md gives a
// frame's host receive time, and the one the kernel's SCM_TIMESTAMPNS uses, so a frame stamped
// here and one stamped by the kernel compare. Only the I/O edge (sources, the live daemon's
// loop) reads it; fdi/ and the pipeline are given times.

#include <cstdint>
#include <ctime>

namespace rimu::drivers {

inline std::int64_t realtime_now_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace rimu::drivers
