#pragma once
// Which 11-bit CAN identifier carries which sensor node (protocol.md, "CAN transport").

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>

#include "drivers/node_sample.hpp"

namespace rimu::drivers {

// Thrown for a map that cannot be used; the message names the node and the identifier.
class NodeIdMapError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// A configured exception to "node k is at base + k".
struct NodeIdOverride {
  int node = 0;              // 1-based
  std::uint32_t can_id = 0;  // 11-bit standard identifier
};

class NodeIdMap {
 public:
  static constexpr std::uint32_t kDefaultBase = 0x100;
  static constexpr int kDefaultNodeCount = 7;
  static constexpr int kMinNodes = 4;
  static constexpr std::uint32_t kMaxStandardId = 0x7FF;

  // The protocol's default: seven nodes at 0x101..0x107.
  NodeIdMap();
  // Node k at base + k, except where an override says otherwise. Throws NodeIdMapError.
  NodeIdMap(std::uint32_t base, int node_count, std::span<const NodeIdOverride> overrides = {});

  int node_count() const { return node_count_; }
  std::uint32_t id_of(int node) const;  // throws NodeIdMapError for a node outside 1..node_count

  // The node an identifier belongs to; nullopt for identifiers outside the map. A table
  // lookup, because it runs once per received frame.
  std::optional<int> node_of(std::uint32_t can_id) const {
    if (can_id > kMaxStandardId) return std::nullopt;
    const int node = node_by_id_[can_id];
    if (node == 0) return std::nullopt;
    return node;
  }

 private:
  int node_count_ = 0;
  std::array<std::uint32_t, kMaxNodes> id_by_node_{};
  std::array<std::uint8_t, kMaxStandardId + 1> node_by_id_{};  // 0 = no node
};

}  // namespace rimu::drivers
