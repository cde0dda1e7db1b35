// rimu-paced-can-send: plays a candump log onto a CAN interface at the log's own rate, in
// bursts, paced by CLOCK_MONOTONIC. canplayer and cangen sleep once per frame (a timer, a
// context switch and a wake-up each), which the guest's emulated CPU managed ~150 times a
// second; 4,000 frames a second (system_power_cut's 30-slow-disk) need the frames of a whole
// slot (1 ms) sent in one wake-up. Wake-ups are absolute times on CLOCK_MONOTONIC, so a late
// slot is caught up at the next, the log's rate holds over its length, and a step of the wall
// clock (system_daemon's 70-clock-step: canplayer paces by gettimeofday(2), and even answered
// from CLOCK_MONOTONIC by an LD_PRELOAD it played unevenly across a step) changes nothing.
//
//   rimu-paced-can-send [--drop-late-ms MS] IFACE LOG [SLOT_US]
//
// By default a late slot is caught up (every frame is sent: 30-slow-disk counts them). With
// --drop-late-ms the frames of a slot woken MS or more late are dropped instead, and counted,
// as a real bus loses what it could not carry: a guest stalled for seconds then sends no
// seconds-old backlog in one burst, which moves every node's arrival-against-node-time by
// that much (rimud rightly counts that as node clock steps: 70-clock-step counts none).
//
// LOG lines are candump -l's "(SECONDS.MICROS) IFNAME ID#HEX"; the IFNAME is ignored. Prints
// what it sent on stdout, so a step can check rimud received all of it; on stderr each stall
// (slots woken 20 ms late or more: a stalled guest, to tell a bus that really went quiet from
// a daemon that called it stale) and the last frame's wall-clock time (to measure how soon
// the nodes are stale after it).
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sched.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace {

constexpr std::int64_t kDefaultSlot_us = 1000;
constexpr std::int64_t kNsPerUs = 1000;
constexpr std::int64_t kNsPerSecond = 1'000'000'000;
// Above rimud (SCHED_OTHER): on the guest's one emulated CPU the sender is the bus, which does
// not slow down when the receiver is busy; rimud catches up from its socket's queue.
constexpr int kSenderPriority = 10;

struct TimedFrame {
  std::int64_t offset_ns = 0;  // from the log's first frame
  can_frame frame{};
};

std::optional<std::int64_t> parse_timestamp_ns(std::string_view text) {
  const std::size_t dot = text.find('.');
  if (dot == std::string_view::npos || text.size() - dot - 1 != 6) return std::nullopt;
  std::int64_t seconds = 0;
  std::int64_t micros = 0;
  const auto [s_end, s_err] = std::from_chars(text.data(), text.data() + dot, seconds);
  const auto [u_end, u_err] = std::from_chars(text.data() + dot + 1, text.data() + text.size(), micros);
  if (s_err != std::errc{} || u_err != std::errc{} || s_end != text.data() + dot ||
      u_end != text.data() + text.size()) {
    return std::nullopt;
  }
  return seconds * kNsPerSecond + micros * kNsPerUs;
}

std::optional<can_frame> parse_frame(std::string_view text) {
  const std::size_t hash = text.find('#');
  if (hash == std::string_view::npos || hash == 0 || hash > 3) return std::nullopt;  // standard ids only
  can_frame frame{};
  unsigned id = 0;
  const auto [id_end, id_err] = std::from_chars(text.data(), text.data() + hash, id, 16);
  if (id_err != std::errc{} || id_end != text.data() + hash || id > CAN_SFF_MASK) return std::nullopt;
  frame.can_id = id;
  const std::string_view hex = text.substr(hash + 1);
  if (hex.size() % 2 != 0 || hex.size() / 2 > CAN_MAX_DLEN) return std::nullopt;
  for (std::size_t i = 0; i < hex.size() / 2; ++i) {
    unsigned byte = 0;
    const auto [b_end, b_err] = std::from_chars(hex.data() + 2 * i, hex.data() + 2 * i + 2, byte, 16);
    if (b_err != std::errc{} || b_end != hex.data() + 2 * i + 2) return std::nullopt;
    frame.data[i] = static_cast<std::uint8_t>(byte);
  }
  frame.len = static_cast<std::uint8_t>(hex.size() / 2);
  return frame;
}

// Every line of the log, or an error naming the first bad line.
bool read_log(const char* path, std::vector<TimedFrame>& frames) {
  std::ifstream in(path);
  if (!in) {
    std::cerr << "rimu-paced-can-send: cannot open " << path << ": " << std::strerror(errno) << "\n";
    return false;
  }
  std::string line;
  std::optional<std::int64_t> first_ns;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    const std::size_t close = line.find(") ");
    const std::size_t space = close == std::string::npos ? close : line.find(' ', close + 2);
    std::optional<std::int64_t> at_ns;
    std::optional<can_frame> frame;
    if (line.front() == '(' && space != std::string::npos) {
      at_ns = parse_timestamp_ns(std::string_view(line).substr(1, close - 1));
      frame = parse_frame(std::string_view(line).substr(space + 1));
    }
    if (!at_ns || !frame) {
      std::cerr << "rimu-paced-can-send: " << path << ":" << number
                << ": not a candump line \"(SECONDS.MICROS) IFNAME ID#HEX\": " << line << "\n";
      return false;
    }
    if (!first_ns) first_ns = *at_ns;
    if (*at_ns < *first_ns || (!frames.empty() && *at_ns - *first_ns < frames.back().offset_ns)) {
      std::cerr << "rimu-paced-can-send: " << path << ":" << number << ": timestamp goes back\n";
      return false;
    }
    frames.push_back({*at_ns - *first_ns, *frame});
  }
  if (frames.empty()) {
    std::cerr << "rimu-paced-can-send: " << path << ": no frames\n";
    return false;
  }
  return true;
}

int open_can(const char* interface) {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    std::cerr << "rimu-paced-can-send: socket(PF_CAN): " << std::strerror(errno) << "\n";
    return -1;
  }
  // A sender only: no receive filter, so the kernel queues nothing for this socket.
  ::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, nullptr, 0);
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = static_cast<int>(::if_nametoindex(interface));
  if (address.can_ifindex == 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    std::cerr << "rimu-paced-can-send: " << interface << ": " << std::strerror(errno) << "\n";
    ::close(fd);
    return -1;
  }
  return fd;
}

// One frame, waiting for room when the interface's queue is full (ENOBUFS) rather than losing it.
bool send_frame(int fd, const can_frame& frame, std::uint64_t& full_queue_waits) {
  for (;;) {
    const ssize_t n = ::write(fd, &frame, sizeof frame);
    if (n == static_cast<ssize_t>(sizeof frame)) return true;
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == ENOBUFS || errno == EAGAIN)) {
      ++full_queue_waits;
      pollfd p{fd, POLLOUT, 0};
      ::poll(&p, 1, 10);
      continue;
    }
    std::cerr << "rimu-paced-can-send: write: " << (n < 0 ? std::strerror(errno) : "short write") << "\n";
    return false;
  }
}

std::int64_t monotonic_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec * kNsPerSecond + ts.tv_nsec;
}

timespec to_timespec(std::int64_t ns) {
  return {static_cast<time_t>(ns / kNsPerSecond), static_cast<long>(ns % kNsPerSecond)};
}

// A run of slots woken kStall_ns late or more: where it began and how late it got.
class StallReport {
 public:
  static constexpr std::int64_t kStall_ns = 20'000'000;

  void woke(std::int64_t due_ns, std::int64_t behind_ns) {
    if (behind_ns >= kStall_ns) {
      if (from_ns_ == 0) from_ns_ = due_ns;
      worst_ns_ = std::max(worst_ns_, behind_ns);
    } else {
      flush();
    }
  }
  void flush() {
    if (from_ns_ == 0) return;
    std::fprintf(stderr, "rimu-paced-can-send: stall at %.3f s (monotonic): up to %lld ms late\n",
                 static_cast<double>(from_ns_) / 1e9, static_cast<long long>(worst_ns_ / 1'000'000));
    from_ns_ = worst_ns_ = 0;
  }

 private:
  std::int64_t from_ns_ = 0;
  std::int64_t worst_ns_ = 0;
};

void report_last_frame_wall_clock() {
  timespec wall{};
  ::clock_gettime(CLOCK_REALTIME, &wall);
  std::fprintf(stderr, "rimu-paced-can-send: last frame at %lld.%09ld (wall clock)\n",
               static_cast<long long>(wall.tv_sec), wall.tv_nsec);
}

}  // namespace

int main(int argc, char** argv) {
  std::optional<std::int64_t> drop_late_ns;
  if (argc >= 3 && std::string_view(argv[1]) == "--drop-late-ms") {
    const std::string_view text = argv[2];
    std::int64_t ms = 0;
    const auto [end, err] = std::from_chars(text.data(), text.data() + text.size(), ms);
    if (err != std::errc{} || end != text.data() + text.size() || ms < 1 || ms > 60'000) {
      std::cerr << "rimu-paced-can-send: --drop-late-ms must be an integer in [1, 60000], not " << text << "\n";
      return 2;
    }
    drop_late_ns = ms * 1'000'000;
    argv += 2;
    argc -= 2;
  }
  if (argc != 3 && argc != 4) {
    std::cerr << "usage: rimu-paced-can-send [--drop-late-ms MS] IFACE LOG [SLOT_US]\n";
    return 2;
  }
  std::int64_t slot_us = kDefaultSlot_us;
  if (argc == 4) {
    const std::string_view text = argv[3];
    const auto [end, err] = std::from_chars(text.data(), text.data() + text.size(), slot_us);
    if (err != std::errc{} || end != text.data() + text.size() || slot_us < 100 || slot_us > 100'000) {
      std::cerr << "rimu-paced-can-send: SLOT_US must be an integer in [100, 100000], not " << text << "\n";
      return 2;
    }
  }
  std::vector<TimedFrame> frames;
  if (!read_log(argv[2], frames)) return 1;
  const int fd = open_can(argv[1]);
  if (fd < 0) return 1;

  sched_param priority{};
  priority.sched_priority = kSenderPriority;
  const bool real_time = ::sched_setscheduler(0, SCHED_FIFO, &priority) == 0;

  const std::int64_t slot_ns = slot_us * kNsPerUs;
  const std::int64_t start_ns = monotonic_ns();
  std::int64_t latest_wake_ns = 0;  // how far behind its slot the sender woke, at worst
  std::uint64_t late_slots = 0;     // woke after the next slot had begun
  std::uint64_t full_queue_waits = 0;
  StallReport stalls;
  std::size_t dropped_late = 0;
  std::size_t next = 0;
  for (std::int64_t slot_end_ns = slot_ns; next < frames.size(); slot_end_ns += slot_ns) {
    if (frames[next].offset_ns >= slot_end_ns) {
      // Nothing due in this slot: sleep to the slot of the next frame.
      slot_end_ns = (frames[next].offset_ns / slot_ns + 1) * slot_ns;
    }
    const timespec wake = to_timespec(start_ns + slot_end_ns - slot_ns);
    while (::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, nullptr) == EINTR) {
    }
    const std::int64_t behind_ns = monotonic_ns() - (start_ns + slot_end_ns - slot_ns);
    stalls.woke(start_ns + slot_end_ns - slot_ns, behind_ns);
    if (behind_ns > latest_wake_ns) latest_wake_ns = behind_ns;
    if (behind_ns > slot_ns) ++late_slots;
    for (; next < frames.size() && frames[next].offset_ns < slot_end_ns; ++next) {
      if (drop_late_ns && behind_ns >= *drop_late_ns) {
        ++dropped_late;
        continue;
      }
      if (!send_frame(fd, frames[next].frame, full_queue_waits)) {
        std::printf("sent %zu of %zu frames before the error\n", next, frames.size());
        return 1;
      }
    }
  }
  report_last_frame_wall_clock();
  stalls.flush();
  const double elapsed_s = static_cast<double>(monotonic_ns() - start_ns) / 1e9;
  const double log_s = static_cast<double>(frames.back().offset_ns) / 1e9;
  std::printf(
      "sent %zu frames in %.3f s (the log spans %.3f s): %.0f frames/s; %llu slots of %lld us woken late, "
      "at worst %.1f ms; %llu waits for a full queue; %s; %zu dropped late\n",
      frames.size() - dropped_late, elapsed_s, log_s, static_cast<double>(frames.size() - dropped_late) / elapsed_s,
      static_cast<unsigned long long>(late_slots), static_cast<long long>(slot_us),
      static_cast<double>(latest_wake_ns) / 1e6, static_cast<unsigned long long>(full_queue_waits),
      real_time ? "SCHED_FIFO" : "SCHED_OTHER (SCHED_FIFO refused)", dropped_late);
  ::close(fd);
  return 0;
}
