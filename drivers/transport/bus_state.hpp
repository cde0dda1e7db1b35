#pragma once
// What the CAN error frames of one bus have said (linux/can/error.h), kept for the health
// output. Levels (warning, passive, bus-off) are the controller's state now; overflows,
// restarts and the rest are events, so they are counted rather than held.

#include <cstdint>

#include "drivers/can_frame.hpp"

namespace rimu::drivers {

struct BusState {
  // Levels, as the most recent error frame left them.
  bool error_warning = false;  // a TX or RX error counter reached the warning level (96)
  bool error_passive = false;  // a TX or RX error counter reached the passive level (128)
  bool bus_off = false;        // the controller left the bus; it sends and receives nothing

  // Events, counted since start.
  std::uint64_t error_frames = 0;
  std::uint64_t warning_entries = 0;  // false -> true transitions of error_warning
  std::uint64_t passive_entries = 0;  // false -> true transitions of error_passive
  std::uint64_t bus_off_entries = 0;  // false -> true transitions of bus_off
  std::uint64_t restarts = 0;         // CAN_ERR_RESTARTED
  std::uint64_t rx_overflows = 0;     // controller RX buffer overflow: frames were lost
  std::uint64_t tx_overflows = 0;
  std::uint64_t tx_timeouts = 0;
  std::uint64_t lost_arbitrations = 0;
  std::uint64_t protocol_violations = 0;
  std::uint64_t transceiver_faults = 0;
  std::uint64_t missing_acks = 0;
  std::uint64_t bus_errors = 0;

  // The controller's error counters, when the last error frame carried them (CAN_ERR_CNT or
  // non-zero data[6..7]).
  std::uint8_t tx_error_count = 0;
  std::uint8_t rx_error_count = 0;

  std::int64_t last_error_frame_ns = 0;  // host time of the last error frame, 0 = none yet
  std::int64_t last_change_ns = 0;       // host time a level last changed, 0 = never

  // Folds one error frame (frame.error set) in. Frames that are not error frames are ignored.
  void apply(const CanFrame& frame, std::int64_t host_time_ns);

  friend bool operator==(const BusState&, const BusState&) = default;
};

// The error-class bits of an error frame's identifier, as linux/can/error.h numbers them;
// repeated here so that tests and simulators can build error frames without kernel headers
// (bus_state.cpp checks them against the kernel's header).
namespace can_error {
inline constexpr std::uint32_t kTxTimeout = 0x001;
inline constexpr std::uint32_t kLostArbitration = 0x002;
inline constexpr std::uint32_t kController = 0x004;  // details in data[1]
inline constexpr std::uint32_t kProtocol = 0x008;    // details in data[2], data[3]
inline constexpr std::uint32_t kTransceiver = 0x010;
inline constexpr std::uint32_t kNoAck = 0x020;
inline constexpr std::uint32_t kBusOff = 0x040;
inline constexpr std::uint32_t kBusError = 0x080;
inline constexpr std::uint32_t kRestarted = 0x100;
inline constexpr std::uint32_t kCounters = 0x200;  // data[6] TX, data[7] RX error counter

// data[1] of a controller problem.
inline constexpr std::uint8_t kCtrlRxOverflow = 0x01;
inline constexpr std::uint8_t kCtrlTxOverflow = 0x02;
inline constexpr std::uint8_t kCtrlRxWarning = 0x04;
inline constexpr std::uint8_t kCtrlTxWarning = 0x08;
inline constexpr std::uint8_t kCtrlRxPassive = 0x10;
inline constexpr std::uint8_t kCtrlTxPassive = 0x20;
inline constexpr std::uint8_t kCtrlActive = 0x40;  // back to error-active

// data[2] of a protocol violation.
inline constexpr std::uint8_t kProtActive = 0x40;  // active error announcement
}  // namespace can_error

}  // namespace rimu::drivers
