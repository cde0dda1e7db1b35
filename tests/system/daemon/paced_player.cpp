// rimu-paced-play LOG IFACE: plays a candump -l log (`(sec.usec) dev ID#DATA`) onto a CAN
// interface at the log's pace, with each frame due at its offset from the log's first frame on
// CLOCK_MONOTONIC (clock_nanosleep, absolute). Step 70-clock-step steps the wall clock under it:
// canplayer paces itself by gettimeofday(2), and even answered from CLOCK_MONOTONIC
// (monotonic_pacing.so) it played the busy bus unevenly across a step in the guest, so the
// step uses this instead. It reports on stderr how late it ever was, to tell a stalled guest
// from a bad pace.
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

namespace {

struct LoggedFrame {
  std::int64_t offset_ns = 0;  // from the log's first frame
  can_frame frame{};
};

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// `(1700000000.004465) can0 102#F69A6B00117AFE09`: the stamp in ns and the frame.
std::optional<std::pair<std::int64_t, can_frame>> parse_line(const std::string& line) {
  long long sec = 0;
  long usec = 0;
  char id_and_data[64] = {};
  if (std::sscanf(line.c_str(), "(%lld.%ld) %*s %63s", &sec, &usec, id_and_data) != 3) return std::nullopt;
  const char* hash = std::strchr(id_and_data, '#');
  if (hash == nullptr) return std::nullopt;
  const std::size_t id_digits = static_cast<std::size_t>(hash - id_and_data);
  if (id_digits != 3 && id_digits != 8) return std::nullopt;
  can_frame f{};
  for (std::size_t i = 0; i < id_digits; ++i) {
    const int d = hex_digit(id_and_data[i]);
    if (d < 0) return std::nullopt;
    f.can_id = (f.can_id << 4) | static_cast<canid_t>(d);
  }
  if (id_digits == 8) f.can_id |= CAN_EFF_FLAG;
  const char* data = hash + 1;
  const std::size_t data_digits = std::strlen(data);
  if (data_digits % 2 != 0 || data_digits > 16) return std::nullopt;
  for (std::size_t i = 0; i < data_digits / 2; ++i) {
    const int hi = hex_digit(data[2 * i]);
    const int lo = hex_digit(data[2 * i + 1]);
    if (hi < 0 || lo < 0) return std::nullopt;
    f.data[i] = static_cast<__u8>(hi * 16 + lo);
  }
  f.len = static_cast<__u8>(data_digits / 2);
  return std::pair{static_cast<std::int64_t>(sec) * 1'000'000'000 + static_cast<std::int64_t>(usec) * 1'000, f};
}

std::int64_t monotonic_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void sleep_until(std::int64_t t_ns) {
  const timespec ts{static_cast<time_t>(t_ns / 1'000'000'000), static_cast<long>(t_ns % 1'000'000'000)};
  while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

void report_stall(std::int64_t from_ns, std::int64_t worst_ns) {
  std::fprintf(stderr, "rimu-paced-play: stall at %.3f s (monotonic): up to %lld ms late\n",
               static_cast<double>(from_ns) / 1e9, static_cast<long long>(worst_ns / 1'000'000));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: rimu-paced-play LOG IFACE\n";
    return 2;
  }
  std::ifstream in(argv[1]);
  if (!in) {
    std::cerr << "rimu-paced-play: cannot open " << argv[1] << ": " << std::strerror(errno) << "\n";
    return 1;
  }
  std::vector<LoggedFrame> frames;
  std::optional<std::int64_t> first_ns;
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    const auto parsed = parse_line(line);
    if (!parsed) {
      std::cerr << "rimu-paced-play: " << argv[1] << ":" << n << ": not a candump -l line: " << line << "\n";
      return 1;
    }
    if (!first_ns) first_ns = parsed->first;
    frames.push_back({parsed->first - *first_ns, parsed->second});
  }
  const unsigned ifindex = ::if_nametoindex(argv[2]);
  if (ifindex == 0) {
    std::cerr << "rimu-paced-play: no interface " << argv[2] << ": " << std::strerror(errno) << "\n";
    return 1;
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) {
    std::cerr << "rimu-paced-play: CAN socket: " << std::strerror(errno) << "\n";
    return 1;
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(ifindex);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    std::cerr << "rimu-paced-play: bind to " << argv[2] << ": " << std::strerror(errno) << "\n";
    return 1;
  }
  const std::int64_t start_ns = monotonic_ns();
  std::int64_t latest_ns = 0;
  constexpr std::int64_t kStall_ns = 20'000'000;
  std::int64_t stall_from_ns = 0;
  std::int64_t stall_worst_ns = 0;
  for (const LoggedFrame& f : frames) {
    const std::int64_t due_ns = start_ns + f.offset_ns;
    sleep_until(due_ns);
    const std::int64_t late_ns = monotonic_ns() - due_ns;
    // A run of frames 20 ms late or more is a stall (of the guest): its start and how late
    // it got, to tell a bus that really went quiet from a daemon that called it stale.
    if (late_ns >= kStall_ns) {
      if (stall_from_ns == 0) stall_from_ns = due_ns;
      stall_worst_ns = std::max(stall_worst_ns, late_ns);
    } else if (stall_from_ns != 0) {
      report_stall(stall_from_ns, stall_worst_ns);
      stall_from_ns = stall_worst_ns = 0;
    }
    latest_ns = std::max(latest_ns, late_ns);
    while (::write(fd, &f.frame, sizeof f.frame) != static_cast<ssize_t>(sizeof f.frame)) {
      if (errno == EINTR) continue;
      if (errno == ENOBUFS) {  // the interface's queue full: again in a millisecond
        sleep_until(monotonic_ns() + 1'000'000);
        continue;
      }
      std::cerr << "rimu-paced-play: write to " << argv[2] << ": " << std::strerror(errno) << "\n";
      return 1;
    }
  }
  if (stall_from_ns != 0) report_stall(stall_from_ns, stall_worst_ns);
  timespec last_wall{};  // the last frame's wall-clock time, to measure how soon it is stale
  ::clock_gettime(CLOCK_REALTIME, &last_wall);
  std::fprintf(stderr, "rimu-paced-play: last frame at %lld.%09ld (wall clock)\n",
               static_cast<long long>(last_wall.tv_sec), last_wall.tv_nsec);
  std::cerr << "rimu-paced-play: " << frames.size() << " frames in " << (monotonic_ns() - start_ns) / 1'000'000
            << " ms, at most " << latest_ns / 1'000 << " us late\n";
  ::close(fd);
  return 0;
}
