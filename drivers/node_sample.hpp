#pragma once
// One decoded sensor-node sample (protocol.md, "CAN transport"): the meeting point of the
// transport layer, which produces it, and the timestamp alignment, which consumes it.

#include <cstdint>

namespace rimu::drivers {

inline constexpr int kMaxNodes = 16;

// Byte 7, bits 4-6 of a sample frame.
enum NodeStatusFlag : std::uint8_t {
  kNodeSaturated = 1U << 0,
  kNodeSelfTestFailed = 1U << 1,
  kNodeOverTemperature = 1U << 2,
};

struct NodeSample {
  int node = 0;                      // 1-based node number k
  std::int64_t host_time_ns = 0;     // receive timestamp, CLOCK_REALTIME
  std::uint32_t node_time_us = 0;    // raw 24-bit node timestamp (wraps every 16.777216 s)
  std::uint8_t counter = 0;          // 4-bit rolling counter
  std::uint8_t status = 0;           // NodeStatusFlag bits
  bool has_value = false;            // false when the node sent INT32_MIN ("no valid measurement")
  double specific_force_mps2 = 0.0;  // along the node's axis; meaningful only when has_value

  friend bool operator==(const NodeSample&, const NodeSample&) = default;
};

}  // namespace rimu::drivers
