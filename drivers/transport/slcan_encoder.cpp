#include "drivers/transport/slcan_encoder.hpp"

#include <stdexcept>

namespace rimu::drivers {
namespace {

constexpr char kHex[] = "0123456789ABCDEF";
constexpr std::uint16_t kTimestampModulus_ms = 60000;

void append_hex(std::string& out, std::uint32_t value, int digits) {
  for (int i = digits - 1; i >= 0; --i) {
    out += kHex[(value >> (4U * static_cast<unsigned>(i))) & 0xFU];
  }
}

}  // namespace

std::optional<SlcanBitrate> slcan_bitrate_from_bps(std::uint32_t bitrate_bps) {
  switch (bitrate_bps) {
    case 10'000: return SlcanBitrate::k10kbit;
    case 20'000: return SlcanBitrate::k20kbit;
    case 50'000: return SlcanBitrate::k50kbit;
    case 100'000: return SlcanBitrate::k100kbit;
    case 125'000: return SlcanBitrate::k125kbit;
    case 250'000: return SlcanBitrate::k250kbit;
    case 500'000: return SlcanBitrate::k500kbit;
    case 800'000: return SlcanBitrate::k800kbit;
    case 1'000'000: return SlcanBitrate::k1Mbit;
    default: return std::nullopt;
  }
}

std::string slcan_setup_sequence(SlcanBitrate bitrate) {
  std::string out = kSlcanCloseCommand;
  out += 'S';
  out += static_cast<char>('0' + static_cast<int>(bitrate));
  out += "\rO\r";
  return out;
}

std::string encode_slcan(const CanFrame& frame, std::optional<std::uint16_t> timestamp_ms) {
  if (frame.error) throw std::invalid_argument("slcan cannot carry an error frame");
  if (frame.fd) throw std::invalid_argument("slcan (Lawicel) cannot carry a CAN FD frame");
  if (frame.length > CanFrame::kMaxClassicData) {
    throw std::invalid_argument("slcan frame length " + std::to_string(frame.length) + " is above 8");
  }
  const std::uint32_t id_limit = frame.extended ? 0x1FFFFFFFU : 0x7FFU;
  if (frame.id > id_limit) {
    throw std::invalid_argument("CAN ID " + std::to_string(frame.id) + " does not fit a " +
                                (frame.extended ? "29" : "11") + "-bit identifier");
  }
  std::string out;
  out.reserve(32);
  out += frame.remote ? (frame.extended ? 'R' : 'r') : (frame.extended ? 'T' : 't');
  append_hex(out, frame.id, frame.extended ? 8 : 3);
  out += kHex[frame.length];
  if (!frame.remote) {
    for (std::size_t i = 0; i < frame.length; ++i) append_hex(out, frame.data[i], 2);
  }
  if (timestamp_ms) append_hex(out, *timestamp_ms % kTimestampModulus_ms, 4);
  out += '\r';
  return out;
}

}  // namespace rimu::drivers
