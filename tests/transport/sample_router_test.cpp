// Black-box: one NodeSample stream from several sources, each node from its own.
#include "drivers/transport/sample_router.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "drivers/transport/sample_codec.hpp"

namespace rimu::drivers {
namespace {

NodeSample sample_of(int node, std::uint8_t counter) {
  NodeSample s;
  s.node = node;
  s.has_value = true;
  s.specific_force_mps2 = node * 0.5;
  s.node_time_us = 1000U * static_cast<unsigned>(node);
  s.counter = counter;
  return s;
}

struct MixedDeployment : ::testing::Test {
  NodeIdMap map;  // seven nodes, 0x101..0x107
  // Nodes 1-4 on can0, 5-6 on a serial adapter, 7 on vcan0.
  NodeSourceSelection selection{{"can0", "can0", "can0", "can0", "/dev/ttyUSB0", "/dev/ttyUSB0", "vcan0"}};
  std::vector<NodeSample> out;
  SampleRouter router{
      map, selection, {"can0", "/dev/ttyUSB0", "vcan0"}, [this](const NodeSample& s) { out.push_back(s); }};

  ReceivedFrame on(std::uint16_t source, const NodeSample& s, std::int64_t t) {
    return ReceivedFrame{encode_sample(s, map), t, source};
  }
};

TEST_F(MixedDeployment, EachNodeIsTakenFromItsOwnSource) {
  router.route(on(0, sample_of(1, 1), 10));
  router.route(on(1, sample_of(5, 2), 20));
  router.route(on(2, sample_of(7, 3), 30));
  router.route(on(0, sample_of(4, 4), 40));
  ASSERT_EQ(out.size(), 4U);
  EXPECT_EQ(out[0].node, 1);
  EXPECT_EQ(out[1].node, 5);
  EXPECT_EQ(out[1].host_time_ns, 20);
  EXPECT_EQ(out[2].node, 7);
  EXPECT_EQ(out[3].counter, 4);
  EXPECT_EQ(router.traffic()[0].frames.samples, 2U);
  EXPECT_EQ(router.traffic()[1].frames.samples, 1U);
}

TEST_F(MixedDeployment, ANodeOnAForeignSourceIsCountedNotUsed) {
  router.route(on(0, sample_of(5, 1), 10));  // node 5 belongs to the serial adapter
  router.route(on(2, sample_of(1, 1), 11));  // node 1 belongs to can0
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(router.traffic()[0].foreign_samples, 1U);
  EXPECT_EQ(router.traffic()[2].foreign_samples, 1U);
  EXPECT_EQ(router.foreign_samples_of_node(5), 1U);
  EXPECT_EQ(router.foreign_samples_of_node(1), 1U);
  EXPECT_EQ(router.foreign_samples_of_node(2), 0U);
}

TEST_F(MixedDeployment, BusStateAndCountsArePerSource) {
  CanFrame bus_off;
  bus_off.error = true;
  bus_off.id = can_error::kBusOff;
  bus_off.length = 8;
  router.route(ReceivedFrame{bus_off, 99, 2});
  CanFrame stray;
  stray.id = 0x555;
  stray.length = 8;
  router.route(ReceivedFrame{stray, 100, 0});
  EXPECT_TRUE(router.traffic()[2].bus.bus_off);
  EXPECT_FALSE(router.traffic()[0].bus.bus_off);
  EXPECT_EQ(router.traffic()[0].frames.unknown_id, 1U);
  EXPECT_EQ(router.traffic()[2].frames.error_frames, 1U);
  EXPECT_TRUE(out.empty());
}

TEST_F(MixedDeployment, FramesFromAnUnknownSourceIndexAreCounted) {
  router.route(on(3, sample_of(1, 1), 10));
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(router.frames_from_unknown_source(), 1U);
}

TEST_F(MixedDeployment, SourceIndexByName) {
  EXPECT_EQ(router.source_index("/dev/ttyUSB0"), 1);
  EXPECT_EQ(router.source_index("can1"), std::nullopt);
}

TEST(SampleRouter, ConfigurationErrorsNameTheNodeAndSource) {
  const NodeIdMap map;
  auto error_of = [&](const NodeSourceSelection& sel, std::vector<std::string> names) -> std::string {
    try {
      SampleRouter r(map, sel, std::move(names), nullptr);
    } catch (const SourceSelectionError& e) {
      return e.what();
    }
    return "<no error>";
  };
  NodeSourceSelection sel = NodeSourceSelection::all_on("can0", 7);
  sel.source_of_node[2] = "can9";
  EXPECT_EQ(error_of(sel, {"can0"}), "node 3 is on source 'can9', which is not configured");
  EXPECT_EQ(error_of(NodeSourceSelection::all_on("can0", 6), {"can0"}),
            "source selection names a source for 6 nodes, the CAN ID map has 7");
  EXPECT_EQ(error_of(NodeSourceSelection::all_on("can0", 7), {"can0", "can0"}), "source 'can0' is listed twice");
  EXPECT_EQ(error_of(NodeSourceSelection::all_on("can0", 7), {"can0"}), "<no error>");
}

}  // namespace
}  // namespace rimu::drivers
