#include "drivers/transport/node_id_map.hpp"

#include <string>

namespace rimu::drivers {
namespace {

std::string hex_id(std::uint32_t id) {
  static constexpr char kDigits[] = "0123456789ABCDEF";
  std::string out = "0x";
  bool started = false;
  for (int shift = 28; shift >= 0; shift -= 4) {
    const auto nibble = (id >> static_cast<unsigned>(shift)) & 0xFU;
    if (nibble != 0 || started || shift <= 8) {
      out += kDigits[nibble];
      started = true;
    }
  }
  return out;
}

}  // namespace

NodeIdMap::NodeIdMap() : NodeIdMap(kDefaultBase, kDefaultNodeCount) {}

NodeIdMap::NodeIdMap(std::uint32_t base, int node_count, std::span<const NodeIdOverride> overrides)
    : node_count_(node_count) {
  if (node_count < kMinNodes || node_count > kMaxNodes) {
    throw NodeIdMapError("node count " + std::to_string(node_count) + " is outside " + std::to_string(kMinNodes) +
                         ".." + std::to_string(kMaxNodes));
  }
  std::array<bool, kMaxNodes> overridden{};
  for (const NodeIdOverride& o : overrides) {
    if (o.node < 1 || o.node > node_count) {
      throw NodeIdMapError("CAN ID override for node " + std::to_string(o.node) + ": node is outside 1.." +
                           std::to_string(node_count));
    }
    const auto slot = static_cast<std::size_t>(o.node - 1);
    if (overridden[slot]) {
      throw NodeIdMapError("node " + std::to_string(o.node) + " has more than one CAN ID override");
    }
    overridden[slot] = true;
    id_by_node_[slot] = o.can_id;
  }
  for (int node = 1; node <= node_count; ++node) {
    const auto slot = static_cast<std::size_t>(node - 1);
    if (!overridden[slot]) id_by_node_[slot] = base > kMaxStandardId ? base : base + static_cast<std::uint32_t>(node);
  }
  for (int node = 1; node <= node_count; ++node) {
    const std::uint32_t id = id_by_node_[static_cast<std::size_t>(node - 1)];
    if (id > kMaxStandardId) {
      throw NodeIdMapError("node " + std::to_string(node) + ": CAN ID " + hex_id(id) +
                           " is outside the 11-bit range 0x000..0x7FF" +
                           (overridden[static_cast<std::size_t>(node - 1)]
                                ? std::string{}
                                : " (base " + hex_id(base) + " + " + std::to_string(node) + ")"));
    }
    std::uint8_t& owner = node_by_id_[id];
    if (owner != 0) {
      throw NodeIdMapError("node " + std::to_string(owner) + " and node " + std::to_string(node) + " both use CAN ID " +
                           hex_id(id));
    }
    owner = static_cast<std::uint8_t>(node);
  }
}

std::uint32_t NodeIdMap::id_of(int node) const {
  if (node < 1 || node > node_count_) {
    throw NodeIdMapError("node " + std::to_string(node) + " is outside 1.." + std::to_string(node_count_));
  }
  return id_by_node_[static_cast<std::size_t>(node - 1)];
}

}  // namespace rimu::drivers
