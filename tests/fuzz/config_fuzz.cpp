// Fuzz target: the TOML configuration (daemon/config). Arbitrary text must give either a
// configuration or a ConfigError whose every problem names the file and says what is wrong,
// never another exception or a crash, also from the Pipeline built from it (as `rimud
// --check-config` does). A configuration that passes both must run: a short steady flight
// through it keeps pipeline_invariants.hpp and publishes only finite numbers; and its
// printed form must load back to the same configuration.

#include <cstddef>
#include <cstdint>
#include <algorithm>
#include <cmath>
#include <exception>
#include <memory>
#include <string>
#include <string_view>

#include "daemon/config/config_error.hpp"
#include "daemon/config/config_loader.hpp"
#include "daemon/config/config_render.hpp"
#include "daemon/pipeline/pipeline.hpp"
#include "drivers/transport/sample_codec.hpp"
#include "tests/fuzz/fuzz_check.hpp"
#include "tests/fuzz/pipeline_invariants.hpp"
#include "tests/fuzz/published_objects.hpp"

namespace {

using rimu::daemon::ConfigError;
using rimu::daemon::DaemonConfig;

constexpr const char* kOrigin = "fuzz.toml";

void check_error(const ConfigError& e) {
  RIMU_FUZZ_CHECK(!e.problems().empty(), "ConfigError without problems");
  RIMU_FUZZ_CHECK(e.what()[0] != '\0', "ConfigError without a message");
  for (const auto& p : e.problems()) {
    RIMU_FUZZ_CHECK(p.file == kOrigin, "problem names file '%s'", p.file.c_str());
    RIMU_FUZZ_CHECK(!p.message.empty(), "problem without a message (key '%s')", p.key.c_str());
  }
}

// Past the node clocks' settle time (2 s; FDI sees a node's values only after it) at the
// usual rates; capped so that a 1 kHz configuration does not slow the fuzzer down tenfold
// (it then exercises the loader and the aligner, not FDI).
constexpr double kFlight_s = 2.6;
constexpr int kMaxFlightSamples = 300;

// Every node sends `samples` samples of a steady specific force (slightly tilted, with
// a deterministic ripple so no sensor looks stuck), on its configured CAN ID and source.
void fly(const DaemonConfig& c) {
  std::unique_ptr<rimu::daemon::Pipeline> made;
  try {
    made = std::make_unique<rimu::daemon::Pipeline>(c);
  } catch (const ConfigError& e) {
    // A layer's own check refused what the loader let through (rimud --check-config builds
    // the Pipeline for this reason): still a ConfigError with a message, exit 78. Known
    // cases, docs/robustness.md: flat_line_epochs = 1, axes degenerate in an EPSA group.
    check_error(e);
    return;
  }
  rimu::daemon::Pipeline& pipeline = *made;
  rimu::fuzz::PipelineInvariants invariants(c.node_count, pipeline.aligner().epoch_period_ns());
  pipeline.set_epoch_listener([&](const rimu::daemon::EpochReport& report) {
    invariants.on_epoch(report.epoch, pipeline.aligner().stats(), report.health);
    for (int k = 1; k <= c.node_count; ++k) invariants.on_node_stats(k, pipeline.aligner().node_stats(k));
  });
  const rimu::drivers::NodeIdMap map = c.node_id_map();
  const double period_s = 1.0 / c.sample_rate_hz;
  const std::int64_t start_ns = 1'700'000'000'000'000'000;
  const int samples = std::min(kMaxFlightSamples, static_cast<int>(std::ceil(kFlight_s * c.sample_rate_hz)));
  for (int r = 0; r < samples; ++r) {
    const double f[3] = {0.3 + 0.01 * std::sin(r * 0.7), -0.2 + 0.01 * std::cos(r * 1.3), -9.80665};
    for (const auto& node : c.nodes) {
      rimu::drivers::NodeSample s;
      s.node = node.id;
      s.node_time_us = static_cast<std::uint32_t>(std::llround((r * period_s + 1e-3 * node.id) * 1e6));
      s.counter = static_cast<std::uint8_t>(r & 0xF);
      s.has_value = true;
      s.specific_force_mps2 =
          node.axis[0] * f[0] + node.axis[1] * f[1] + node.axis[2] * f[2] + 1e-3 * std::sin(r * 2.1 + node.id);
      rimu::drivers::ReceivedFrame frame;
      frame.frame = rimu::drivers::encode_sample(s, map);
      frame.host_time_ns = start_ns + std::llround((r * period_s + 1e-3 * node.id + 2e-4) * 1e9);
      frame.source = *pipeline.router().source_index(node.source);
      (void)pipeline.receive(frame);
    }
  }
  (void)pipeline.advance(start_ns + std::llround((samples + 10) * period_s * 1e9));
  RIMU_FUZZ_CHECK(pipeline.epochs() > 0, "no epoch in %d samples per node", samples);
  rimu::fuzz::check_published_objects(pipeline);
  (void)rimu::daemon::config_object(c).dump();  // ?CONFIG; must serialise
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  DaemonConfig config;
  try {
    config = rimu::daemon::load_config_text(text, kOrigin);
  } catch (const ConfigError& e) {
    check_error(e);
    return 0;
  }
  // Anything else thrown escapes, and libFuzzer reports it as a crash.

  RIMU_FUZZ_CHECK(static_cast<int>(config.nodes.size()) == config.node_count, "%zu nodes for node_count %d",
                  config.nodes.size(), config.node_count);
  RIMU_FUZZ_CHECK(!config.sources.empty(), "no source");
  fly(config);

  const std::string printed = rimu::daemon::effective_config_toml(config);
  DaemonConfig again;
  try {
    again = rimu::daemon::load_config_text(printed, kOrigin);
  } catch (const ConfigError& e) {
    RIMU_FUZZ_CHECK(false, "the printed configuration does not load: %s\n%s", e.what(), printed.c_str());
  }
  const std::string reprinted = rimu::daemon::effective_config_toml(again);
  RIMU_FUZZ_CHECK(printed == reprinted, "printing is not a fixed point:\n%s\n---\n%s", printed.c_str(),
                  reprinted.c_str());
  return 0;
}
