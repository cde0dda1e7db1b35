// Issue 14.7: HEALTH times went backwards while a serial node lagged seconds behind. A node
// whose frames reach the daemon seconds after they were stamped (a serial adapter that
// buffers, a reader that stalled: the schedule clock keeps a frame's true age) hands the
// pipeline receive times seconds in the past among current ones. The aligner took such a time
// for the host clock stepping back and moved its grid there: epochs, and HEALTH with them,
// went back by seconds and then skipped forward again. Here the Pipeline is driven as the
// live loop drives it (deadline timer, then each frame) with node 7's frames 3 s late.

#include <gtest/gtest.h>

#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "daemon/config/config_loader.hpp"
#include "daemon/pipeline/pipeline.hpp"
#include "tests/robustness/node_traffic.hpp"

namespace rimu::robustness {
namespace {

constexpr int kNodesOnBus = 7;
constexpr std::int64_t kLag_ns = 3'000'000'000;

TEST(LaggingNode, EpochAndHealthTimesNeverGoBackWhileANodeLagsSecondsBehind) {
  daemon::Pipeline pipeline{daemon::embedded_default_config()};
  NodeTraffic traffic{kNodesOnBus, 100.0};
  std::optional<std::int64_t> last_epoch_ns;
  std::optional<std::int64_t> last_health_ns;
  std::size_t epochs = 0;
  pipeline.set_epoch_listener([&](const daemon::EpochReport& r) {
    if (last_epoch_ns) {
      ASSERT_GT(r.epoch.host_time_ns, *last_epoch_ns) << "epoch " << epochs;
      ASSERT_GE(r.health.time_ns, *last_health_ns) << "epoch " << epochs;
    }
    last_epoch_ns = r.epoch.host_time_ns;
    last_health_ns = r.health.time_ns;
    ++epochs;
  });
  const auto run_timers_until = [&](std::int64_t now_ns) {
    while (const std::optional<std::int64_t> d = pipeline.next_deadline_ns()) {
      if (*d > now_ns) break;
      pipeline.advance(*d);
    }
  };
  std::deque<drivers::ReceivedFrame> lagging;
  for (std::int64_t r = 0; r < 2000; ++r) {
    const std::vector<drivers::ReceivedFrame> frames = traffic.round(r);
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const drivers::ReceivedFrame& f = frames[i];
      run_timers_until(f.host_time_ns);
      // Node 7 (each round's last frame) lags from 5 s on; its frames keep their stamps.
      if (i + 1 == frames.size() && r >= 500) {
        lagging.push_back(f);
      } else {
        pipeline.receive(f);
      }
      while (!lagging.empty() && lagging.front().host_time_ns + kLag_ns <= f.host_time_ns) {
        pipeline.receive(lagging.front());
        lagging.pop_front();
      }
    }
  }
  EXPECT_GT(epochs, 1990U);
  EXPECT_EQ(pipeline.aligner().stats().grid_resyncs, 0U);
  // The six prompt nodes stay ok; the lagging one is not blamed for being late.
  for (int k = 0; k < kNodesOnBus - 1; ++k) {
    EXPECT_EQ(pipeline.health().sensors[static_cast<std::size_t>(k)].state, fdi::SensorState::ok) << "sensor " << k + 1;
  }
  EXPECT_NE(pipeline.health().sensors[kNodesOnBus - 1].state, fdi::SensorState::faulty);
}

}  // namespace
}  // namespace rimu::robustness
