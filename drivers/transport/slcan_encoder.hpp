#pragma once
// The other direction of the Lawicel (slcan) protocol: frames as an adapter would send them
// (for the simulator and tests) and the commands that set an adapter up.

#include <cstdint>
#include <optional>
#include <string>

#include "drivers/can_frame.hpp"

namespace rimu::drivers {

// Lawicel's S0..S8 bit rates.
enum class SlcanBitrate : std::uint8_t {
  k10kbit = 0,
  k20kbit,
  k50kbit,
  k100kbit,
  k125kbit,
  k250kbit,
  k500kbit,
  k800kbit,
  k1Mbit,
};
inline constexpr SlcanBitrate kDefaultSlcanBitrate = SlcanBitrate::k1Mbit;  // protocol.md: S8

// The Sn code for a bit rate in bit/s; nullopt for rates Lawicel has no code for.
std::optional<SlcanBitrate> slcan_bitrate_from_bps(std::uint32_t bitrate_bps);

// "C\rSn\rO\r": close the channel (it may be open from an earlier run), set the bit rate,
// open it.
std::string slcan_setup_sequence(SlcanBitrate bitrate = kDefaultSlcanBitrate);
inline constexpr const char* kSlcanCloseCommand = "C\r";

// The line an adapter sends for a received frame, \r included, uppercase hex; with the
// adapter's millisecond timestamp when given (taken modulo 60000, as the adapter's wraps).
// Throws std::invalid_argument for what slcan cannot carry: error frames, CAN FD frames,
// classic frames longer than 8 bytes, identifiers wider than their format.
std::string encode_slcan(const CanFrame& frame, std::optional<std::uint16_t> timestamp_ms = {});

}  // namespace rimu::drivers
