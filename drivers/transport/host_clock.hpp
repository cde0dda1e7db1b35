#pragma once
// The host's clocks in nanoseconds. CLOCK_REALTIME (since the Unix epoch) is the time base
// protocol.md gives a frame's host receive time, and the one the kernel's SCM_TIMESTAMPNS
// uses, so a frame stamped here and one stamped by the kernel compare; it can be stepped
// (NTP, GPS, `date -s`, a board without an RTC setting its clock after boot).
// CLOCK_MONOTONIC never steps: the live loop schedules from it. Only the I/O edge (sources,
// the live daemon's loop) reads them; fdi/ and the pipeline are given times.

#include <cstdint>
#include <ctime>

namespace rimu::drivers {

inline std::int64_t clock_now_ns(clockid_t clock) {
  timespec ts{};
  ::clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

inline std::int64_t realtime_now_ns() { return clock_now_ns(CLOCK_REALTIME); }
inline std::int64_t monotonic_now_ns() { return clock_now_ns(CLOCK_MONOTONIC); }

}  // namespace rimu::drivers
