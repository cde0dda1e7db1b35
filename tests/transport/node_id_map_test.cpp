// Black-box: NodeIdMap through its public API.
#include "drivers/transport/node_id_map.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace rimu::drivers {
namespace {

std::string error_of(auto&& make) {
  try {
    make();
  } catch (const NodeIdMapError& e) {
    return e.what();
  }
  return "<no error>";
}

TEST(NodeIdMap, DefaultIsSevenNodesFrom0x101) {
  const NodeIdMap map;
  EXPECT_EQ(map.node_count(), 7);
  for (int k = 1; k <= 7; ++k) {
    EXPECT_EQ(map.id_of(k), 0x100U + static_cast<unsigned>(k));
    EXPECT_EQ(map.node_of(0x100U + static_cast<unsigned>(k)), k);
  }
  EXPECT_EQ(map.node_of(0x100), std::nullopt);
  EXPECT_EQ(map.node_of(0x108), std::nullopt);
  EXPECT_EQ(map.node_of(0x12345678), std::nullopt);
}

TEST(NodeIdMap, BaseAndCountFromConfiguration) {
  const NodeIdMap map(0x200, 16);
  EXPECT_EQ(map.id_of(1), 0x201U);
  EXPECT_EQ(map.id_of(16), 0x210U);
  EXPECT_EQ(map.node_of(0x210), 16);
  EXPECT_EQ(map.node_of(0x101), std::nullopt);
}

TEST(NodeIdMap, OverridesReplaceSingleNodes) {
  const std::vector<NodeIdOverride> overrides{{3, 0x7FF}, {5, 0x000}};
  const NodeIdMap map(0x100, 5, overrides);
  EXPECT_EQ(map.id_of(1), 0x101U);
  EXPECT_EQ(map.id_of(3), 0x7FFU);
  EXPECT_EQ(map.id_of(5), 0x000U);
  EXPECT_EQ(map.node_of(0x7FF), 3);
  EXPECT_EQ(map.node_of(0x000), 5);
  EXPECT_EQ(map.node_of(0x103), std::nullopt);
}

TEST(NodeIdMap, NodeCountOutsideFourToSixteenIsRefused) {
  EXPECT_EQ(error_of([] { NodeIdMap(0x100, 3); }), "node count 3 is outside 4..16");
  EXPECT_EQ(error_of([] { NodeIdMap(0x100, 17); }), "node count 17 is outside 4..16");
  EXPECT_NO_THROW(NodeIdMap(0x100, 4));
}

TEST(NodeIdMap, DuplicateIdsNameBothNodes) {
  const std::vector<NodeIdOverride> overrides{{6, 0x102}};
  EXPECT_EQ(error_of([&] { NodeIdMap(0x100, 7, overrides); }), "node 2 and node 6 both use CAN ID 0x102");
}

TEST(NodeIdMap, IdsOutsideElevenBitsAreRefused) {
  EXPECT_EQ(error_of([] { NodeIdMap(0x7FC, 4); }),
            "node 4: CAN ID 0x800 is outside the 11-bit range 0x000..0x7FF (base 0x7FC + 4)");
  const std::vector<NodeIdOverride> overrides{{2, 0x1000}};
  EXPECT_EQ(error_of([&] { NodeIdMap(0x100, 4, overrides); }),
            "node 2: CAN ID 0x1000 is outside the 11-bit range 0x000..0x7FF");
}

TEST(NodeIdMap, OverrideForMissingNodeIsRefused) {
  const std::vector<NodeIdOverride> overrides{{8, 0x300}};
  EXPECT_EQ(error_of([&] { NodeIdMap(0x100, 7, overrides); }), "CAN ID override for node 8: node is outside 1..7");
  const std::vector<NodeIdOverride> twice{{2, 0x300}, {2, 0x301}};
  EXPECT_EQ(error_of([&] { NodeIdMap(0x100, 7, twice); }), "node 2 has more than one CAN ID override");
}

TEST(NodeIdMap, IdOfUnknownNodeThrows) {
  const NodeIdMap map;
  EXPECT_EQ(error_of([&] { (void)map.id_of(0); }), "node 0 is outside 1..7");
  EXPECT_EQ(error_of([&] { (void)map.id_of(8); }), "node 8 is outside 1..7");
}

}  // namespace
}  // namespace rimu::drivers
