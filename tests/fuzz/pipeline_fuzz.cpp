// Fuzz target: rimud's Pipeline (daemon/pipeline: SampleRouter -> EpochAligner ->
// HealthEngine, the chain the daemon runs), on a configuration drawn from the input (4 to 7
// nodes, sample and epoch rates, latency budget, detector, one or two sources, the cone or
// configured axes), fed the frame sequences of frame_script.hpp: arbitrary timestamps,
// backwards and huge host clock jumps, drift far past 100 ppm, reboots, lost, late and
// duplicated frames, INT32_MIN and saturated samples, error frames, ?RESET. After every
// epoch pipeline_invariants.hpp checks the aligner's and the engine's output, and every
// HEALTH object the daemon would publish must hold only finite numbers.

#include <array>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "daemon/config/config_error.hpp"
#include "daemon/config/config_loader.hpp"
#include "daemon/pipeline/pipeline.hpp"
#include "tests/fuzz/frame_script.hpp"
#include "tests/fuzz/fuzz_check.hpp"
#include "tests/fuzz/fuzz_input.hpp"
#include "tests/fuzz/pipeline_invariants.hpp"
#include "tests/fuzz/published_objects.hpp"

namespace {

using namespace rimu;

// Axes a configuration may give a node: the cone's (none given), the frame's own, diagonals,
// near-duplicates of each other, and one from the input.
std::string axis_of(fuzz::FuzzInput& in) {
  const std::uint8_t pick = in.take<std::uint8_t>();
  switch (pick % 12) {
    case 0:
    case 1:
    case 2: return "";
    case 3: return "[1, 0, 0]";
    case 4: return "[0, 1, 0]";
    case 5: return "[0, 0, 1]";
    case 6: return "[1, 1, 0]";
    case 7: return "[0.57735, 0.57735, 0.57735]";
    case 8: return "[1, 1e-4, 0]";
    case 9: return "[-1, 0, 1]";
    case 10: return "[0, 1, 1e-9]";
    default: {
      // Appended piece by piece: GCC 12 warns falsely (-Wrestrict) on "[" + std::string.
      std::string axis = "[";
      for (int i = 0; i < 3; ++i) {
        if (i > 0) axis += ", ";
        axis += std::to_string(in.take<std::int8_t>());
      }
      axis += ']';
      return axis;
    }
  }
}

// The configuration, as the TOML a user would write; the loader fills in the rest.
std::string config_text(fuzz::FuzzInput& in) {
  // a: bits 0-1 node count, 2-4 sample rate, 5-6 epoch rate, 7 two sources.
  // b: bit 0 default latency budget, 1-2 detector, 3-4 flat-line setting, 5 online noise
  //    estimate, 6 persistence window, 7 configured axes.
  const std::uint8_t a = in.take<std::uint8_t>();
  const std::uint8_t b = in.take<std::uint8_t>();
  const int nodes = 4 + static_cast<int>(a & 3U);
  static constexpr std::array<double, 6> kRates{100.0, 100.0, 50.0, 200.0, 1000.0, 10.0};
  const double rate = kRates[((a >> 2U) & 7U) % kRates.size()];
  double epoch_rate = rate;
  if (((a >> 5U) & 3U) == 2) epoch_rate = rate / 2.0 < 1.0 ? 1.0 : rate / 2.0;
  if (((a >> 5U) & 3U) == 3) epoch_rate = rate * 2.0 > 1000.0 ? 1000.0 : rate * 2.0;
  std::string t = "[imu]\nnode_count = " + std::to_string(nodes) + "\nsample_rate_hz = " + std::to_string(rate) +
                  "\n[alignment]\nepoch_rate_hz = " + std::to_string(epoch_rate) + "\n";
  if (!(b & 1U)) {
    // Up to the loader's bound: 1 s, and half the aligner's history in samples.
    const auto max_us = std::min<std::int64_t>(1'000'000, static_cast<std::int64_t>(1e6 * 128.0 / rate));
    t += "latency_budget_us = " + std::to_string(in.in_range<std::int64_t>(0, max_us)) + "\n";
  }
  t += "stale_after_periods = " + std::to_string(1 + in.take<std::uint8_t>() % 10) + "\n";
  static constexpr std::array<const char*, 3> kDetectors{"epsa", "modified-epsa", "sequential"};
  static constexpr std::array<int, 4> kFlat{50, 0, 2, 10};
  t += std::string("[fdi]\ndetector = \"") + kDetectors[((b >> 1U) & 3U) % 3] +
       "\"\nflat_line_epochs = " + std::to_string(kFlat[(b >> 3U) & 3U]) +
       "\nestimate_noise_online = " + (((b >> 5U) & 1U) ? "true" : "false") + "\n";
  if ((b >> 6U) & 1U) {
    const int n = 1 + in.take<std::uint8_t>() % 64;
    const int k = 1 + in.take<std::uint8_t>() % n;
    t += "persistence_n = " + std::to_string(n) + "\npersistence_k = " + std::to_string(k) + "\n";
  }
  if ((a >> 7U) & 1U) {
    std::string odd, even;
    for (int k = 1; k <= nodes; ++k) (k % 2 ? odd : even) += (k > 2 ? ", " : "") + std::to_string(k);
    t += "[[source]]\nname = \"upper\"\ninterface = \"can0\"\nnodes = [" + odd + "]\n";
    t += "[[source]]\nkind = \"slcan\"\nport = \"/dev/ttyUSB0\"\nnodes = [" + even + "]\n";
  }
  if ((b >> 7U) & 1U) {
    for (int k = 1; k <= nodes; ++k) {
      const std::string axis = axis_of(in);
      if (!axis.empty()) t += "[[node]]\nid = " + std::to_string(k) + "\naxis = " + axis + "\n";
    }
  }
  return t;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::FuzzInput in(data, size);
  const std::string text = config_text(in);
  daemon::DaemonConfig config;
  try {
    config = daemon::load_config_text(text, "fuzz.toml");
  } catch (const daemon::ConfigError&) {
    return 0;  // configured axes that do not span three dimensions: refused, as they must be
  }
  std::unique_ptr<daemon::Pipeline> made;
  try {
    made = std::make_unique<daemon::Pipeline>(config);
  } catch (const daemon::ConfigError&) {
    // The loader should have refused it: fuzz_config asserts that; here it is not the
    // pipeline's behaviour under traffic, which is what this target is for.
    return 0;
  }
  daemon::Pipeline& pipeline = *made;
  const int n = config.node_count;
  std::vector<std::uint16_t> source_of_node;
  for (const daemon::NodeConfig& node : config.nodes) {
    const auto index = pipeline.router().source_index(node.source);
    RIMU_FUZZ_CHECK(index.has_value(), "node %d on unknown source '%s'", node.id, node.source.c_str());
    source_of_node.push_back(*index);
  }
  const auto sources = static_cast<int>(config.sources.size());
  const fdi::Geometry geometry = config.geometry();
  const drivers::NodeIdMap map = config.node_id_map();
  fuzz::PipelineInvariants invariants(n, pipeline.aligner().epoch_period_ns());
  fuzz::FrameScript script(in, geometry, map, config.sample_rate_hz, source_of_node, sources);

  pipeline.set_epoch_listener([&](const daemon::EpochReport& report) {
    invariants.on_epoch(report.epoch, pipeline.aligner().stats(), report.health);
    RIMU_FUZZ_CHECK(&report.health == &pipeline.health(), "the report is not the pipeline's health");
    RIMU_FUZZ_CHECK(pipeline.epochs() == invariants.epochs(), "pipeline counts %llu epochs",
                    static_cast<unsigned long long>(pipeline.epochs()));
    for (int k = 1; k <= n; ++k) invariants.on_node_stats(k, pipeline.aligner().node_stats(k));
    if (report.changed) fuzz::check_published_objects(pipeline);  // what a watcher would be sent
  });

  std::vector<std::uint64_t> offered(static_cast<std::size_t>(sources), 0);
  std::uint64_t offered_unknown = 0;
  std::vector<fuzz::ScriptEvent> events;
  while (script.next(events)) {
    for (const fuzz::ScriptEvent& e : events) {
      switch (e.kind) {
        case fuzz::ScriptEvent::Kind::frame:
          if (e.frame.source < sources) {
            ++offered[e.frame.source];
          } else {
            ++offered_unknown;
          }
          (void)pipeline.receive(e.frame);
          break;
        case fuzz::ScriptEvent::Kind::poll: (void)pipeline.advance(e.time_ns); break;
        case fuzz::ScriptEvent::Kind::reset: {
          const bool was_faulty = e.sensor >= 0 && e.sensor < n &&
                                  pipeline.health().sensors[static_cast<std::size_t>(e.sensor)].state ==
                                      fdi::SensorState::faulty;
          std::string message;
          const bool done = pipeline.reset_sensor(e.sensor + 1, message);
          RIMU_FUZZ_CHECK(done == was_faulty, "reset of sensor %d: %s", e.sensor + 1, message.c_str());
          RIMU_FUZZ_CHECK(!message.empty(), "reset without a message");
          if (done) {
            RIMU_FUZZ_CHECK(
                pipeline.health().sensors[static_cast<std::size_t>(e.sensor)].state != fdi::SensorState::faulty,
                "sensor %d still faulty after a reset", e.sensor + 1);
          }
          invariants.note_reset(e.sensor);
          break;
        }
      }
    }
    events.clear();
    const auto& traffic = pipeline.router().traffic();
    for (std::size_t i = 0; i < traffic.size(); ++i) {
      invariants.on_frame_counts(i, traffic[i].frames, offered[i]);
      invariants.on_bus_state(i, traffic[i].bus);
    }
    RIMU_FUZZ_CHECK(pipeline.router().frames_from_unknown_source() == offered_unknown, "frames from unknown sources");
  }
  fuzz::check_published_objects(pipeline);
  return 0;
}
