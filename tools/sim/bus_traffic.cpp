#include "tools/sim/bus_traffic.hpp"

#include <algorithm>
#include <array>

#include "drivers/transport/bus_state.hpp"

namespace rimu::sim {
namespace {

namespace err = drivers::can_error;
constexpr std::uint8_t kErrorFrameLength = 8;       // linux/can/error.h CAN_ERR_DLC
constexpr std::uint8_t kProtocolStuffError = 0x04;  // CAN_ERR_PROT_STUFF
constexpr std::uint8_t kWarningCount = 96;          // the error counter levels of ISO 11898-1
constexpr std::uint8_t kPassiveCount = 128;
constexpr std::array<std::uint8_t, 16> kFdLengths = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
constexpr std::uint8_t kCanFdBrs = 0x01;  // CANFD_BRS

}  // namespace

drivers::CanFrame bus_event_frame(BusEventKind kind) {
  drivers::CanFrame f;
  f.error = true;
  f.length = kErrorFrameLength;
  switch (kind) {
    case BusEventKind::error_warning:
      f.id = err::kController | err::kCounters;
      f.data[1] = err::kCtrlTxWarning;
      f.data[6] = kWarningCount;
      break;
    case BusEventKind::error_passive:
      f.id = err::kController | err::kCounters;
      f.data[1] = err::kCtrlTxPassive;
      f.data[6] = kPassiveCount;
      break;
    case BusEventKind::error_active:
      f.id = err::kController | err::kCounters;
      f.data[1] = err::kCtrlActive;
      break;
    case BusEventKind::bus_off: f.id = err::kBusOff; break;
    case BusEventKind::restarted: f.id = err::kRestarted; break;
    case BusEventKind::rx_overflow:
      f.id = err::kController;
      f.data[1] = err::kCtrlRxOverflow;
      break;
    case BusEventKind::bus_error:
      f.id = err::kProtocol | err::kBusError;
      f.data[2] = kProtocolStuffError;
      break;
  }
  return f;
}

std::vector<TimedBusEvent> bus_event_timeline(const BusSpec& bus, double duration_s) {
  std::vector<TimedBusEvent> events;
  for (const BusEventSpec& e : bus.events) {
    events.push_back({to_ns(e.at_s), e.kind});
    if (e.kind == BusEventKind::bus_off && e.off_for_s && e.at_s + *e.off_for_s < duration_s) {
      events.push_back({to_ns(e.at_s + *e.off_for_s), BusEventKind::restarted});
    }
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const TimedBusEvent& a, const TimedBusEvent& b) { return a.time_ns < b.time_ns; });
  return events;
}

std::string_view to_string(BackgroundKind kind) {
  switch (kind) {
    case BackgroundKind::standard: return "standard";
    case BackgroundKind::extended: return "extended";
    case BackgroundKind::remote: return "remote";
    case BackgroundKind::fd: return "fd";
    case BackgroundKind::wrong_length: return "wrong_length";
  }
  return "unknown";
}

double rate_hz(const BackgroundTrafficSpec& spec, BackgroundKind kind) {
  switch (kind) {
    case BackgroundKind::standard: return spec.standard_hz;
    case BackgroundKind::extended: return spec.extended_hz;
    case BackgroundKind::remote: return spec.remote_hz;
    case BackgroundKind::fd: return spec.fd_hz;
    case BackgroundKind::wrong_length: return spec.wrong_length_hz;
  }
  return 0.0;
}

BackgroundStream::BackgroundStream(BackgroundKind kind, double rate, double duration_s, const drivers::NodeIdMap& map,
                                   std::uint64_t seed, const std::vector<BusOffWindow>* windows)
    : kind_(kind),
      mean_gap_s_(1.0 / rate),
      duration_s_(duration_s),
      map_(&map),
      rng_(seed, RandomPurpose::background, static_cast<std::uint64_t>(kind)),
      windows_(windows) {}

bool BackgroundStream::next(std::int64_t& time_ns, drivers::CanFrame& frame, bool& lost) {
  time_s_ += rng_.exponential(mean_gap_s_);
  if (time_s_ >= duration_s_) return false;
  time_ns = to_ns(time_s_);
  frame = make_frame();
  lost = !windows_->empty() && in_bus_off(*windows_, time_ns);
  return true;
}

drivers::CanFrame BackgroundStream::make_frame() {
  drivers::CanFrame f;
  auto fill = [&](std::uint8_t length) {
    f.length = length;
    for (std::size_t i = 0; i < length; ++i) f.data[i] = static_cast<std::uint8_t>(rng_.below(256));
  };
  switch (kind_) {
    case BackgroundKind::standard: {
      // Identifiers that are some node's would be samples (or wrong-length ones): not here.
      do {
        f.id = rng_.below(0x800);
      } while (map_->node_of(f.id));
      fill(static_cast<std::uint8_t>(rng_.below(9)));
      break;
    }
    case BackgroundKind::extended:
      f.extended = true;
      f.id = rng_.below(0x20000000);
      fill(static_cast<std::uint8_t>(rng_.below(9)));
      break;
    case BackgroundKind::remote:
      // Any identifier, a node's included: a request for a node's frame is still no sample.
      f.remote = true;
      f.extended = rng_.below(2) != 0;
      f.id = f.extended ? rng_.below(0x20000000) : rng_.below(0x800);
      f.length = static_cast<std::uint8_t>(rng_.below(9));
      break;
    case BackgroundKind::fd:
      f.fd = true;
      f.fd_flags = rng_.below(2) != 0 ? kCanFdBrs : 0;
      f.id = rng_.below(0x800);
      fill(kFdLengths[rng_.below(static_cast<std::uint32_t>(kFdLengths.size()))]);
      break;
    case BackgroundKind::wrong_length:
      f.id = map_->id_of(1 + static_cast<int>(rng_.below(static_cast<std::uint32_t>(map_->node_count()))));
      fill(static_cast<std::uint8_t>(rng_.below(8)));  // 0..7: never the 8 of a sample
      break;
  }
  return f;
}

}  // namespace rimu::sim
