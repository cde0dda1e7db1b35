// LD_PRELOAD for canplayer in step 70-clock-step: canplayer paces a log by gettimeofday(2), so
// a `date -s` under it would pause it for the size of a step back, or send the rest of the log
// at once after a step forward. Answered from CLOCK_MONOTONIC its pace is the bus's real time
// whatever the wall clock does (canplayer uses only differences of it).
#include <sys/time.h>

#include <ctime>

extern "C" int gettimeofday(struct timeval* tv, void* /*tz*/) noexcept {
  timespec ts{};
  if (::clock_gettime(CLOCK_MONOTONIC, &ts) != 0) return -1;
  if (tv != nullptr) {
    tv->tv_sec = ts.tv_sec;
    tv->tv_usec = static_cast<suseconds_t>(ts.tv_nsec / 1000);
  }
  return 0;
}
