// "No allocation per sample or epoch after construction": counted, with the global operator
// new replaced in this test binary only.

#include <gtest/gtest.h>

#include <vector>

#include "drivers/alignment/epoch_aligner.hpp"
#include "tests/alignment/simulated_nodes.hpp"
#include "tests/allocation_counter.hpp"

namespace rimu::drivers::alignment {
namespace {

TEST(AlignmentAllocations, TheCounterCounts) {
  const std::size_t before = test::allocation_count();
  std::vector<int> v(10);
  EXPECT_EQ(test::allocation_count(), before + 1);
}

TEST(AlignmentAllocations, NoneAfterConstruction) {
  constexpr std::int64_t kStart_ns = 1'700'000'000'000'000'000;
  for (const double rate : {100.0, 1000.0}) {
    test::SimulatedBus bus(test::SimulatedBus::random_nodes(7, 5), rate, {}, 17, kStart_ns);
    bus.lose(2, kStart_ns + 3'000'000'000, kStart_ns + 3'100'000'000);
    bus.reboot(5, kStart_ns + 4'000'000'000, 100'000'000, 1'000);
    std::vector<NodeSample> samples;
    for (;;) {
      const auto s = bus.next();
      if (s.sample.host_time_ns > kStart_ns + 8'000'000'000) break;
      samples.push_back(s.sample);
    }
    AlignerConfig config;
    config.sample_rate_hz = config.epoch_rate_hz = rate;
    EpochAligner aligner(config);
    std::size_t epochs = 0;
    const std::size_t before = test::allocation_count();
    for (const NodeSample& s : samples) {
      aligner.push(s);
      aligner.push(s);  // a duplicate too
      epochs += aligner.poll(s.host_time_ns, [](const AlignedEpoch&) {});
    }
    epochs += aligner.poll(kStart_ns + 3600'000'000'000, [](const AlignedEpoch&) {});  // backlog skip
    const std::size_t during = test::allocation_count() - before;
    EXPECT_EQ(during, 0U) << rate << " Hz";
    EXPECT_GT(epochs, static_cast<std::size_t>(7.5 * rate));
    EXPECT_EQ(aligner.node_stats(5).reboots, 1U);
  }
}

}  // namespace
}  // namespace rimu::drivers::alignment
