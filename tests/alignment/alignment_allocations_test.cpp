// "No allocation per sample or epoch after construction": counted, with the global operator
// new replaced in this test binary only.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "drivers/alignment/epoch_aligner.hpp"
#include "tests/alignment/simulated_nodes.hpp"

namespace {
std::atomic<std::size_t> g_allocations{0};
}  // namespace

// GCC 12 sees free() of memory from a (replaced) operator new once both are inlined here and
// calls it a mismatch; it is the pairing the standard prescribes for a replacement.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace rimu::drivers::alignment {
namespace {

TEST(AlignmentAllocations, TheCounterCounts) {
  const std::size_t before = g_allocations.load();
  std::vector<int> v(10);
  EXPECT_EQ(g_allocations.load(), before + 1);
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
    const std::size_t before = g_allocations.load();
    for (const NodeSample& s : samples) {
      aligner.push(s);
      aligner.push(s);  // a duplicate too
      epochs += aligner.poll(s.host_time_ns, [](const AlignedEpoch&) {});
    }
    epochs += aligner.poll(kStart_ns + 3600'000'000'000, [](const AlignedEpoch&) {});  // backlog skip
    const std::size_t during = g_allocations.load() - before;
    EXPECT_EQ(during, 0U) << rate << " Hz";
    EXPECT_GT(epochs, static_cast<std::size_t>(7.5 * rate));
    EXPECT_EQ(aligner.node_stats(5).reboots, 1U);
  }
}

}  // namespace
}  // namespace rimu::drivers::alignment
