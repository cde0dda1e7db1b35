// fdi/'s and the aligner's configuration errors name the setting they are about (fdi::Setting,
// drivers::alignment::Setting); the loader's layer checks turn it into the TOML key with a
// switch, not by reading the message. Each setting has its key, and a refusal of the engine or
// the aligner is reported at that key whatever its text.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "daemon/config/config_loader.hpp"
#include "daemon/config/layer_checks.hpp"
#include "drivers/alignment/configuration_error.hpp"
#include "fdi/configuration_error.hpp"

namespace rimu::daemon {
namespace {

using fdi::Setting;

TEST(SettingKeys, EverySettingHasItsOwnKey) {
  std::set<std::string_view> fdi_keys;
  for (const Setting s : fdi::kAllSettings) {
    const std::string_view key = toml_key_of(s);
    EXPECT_FALSE(key.empty()) << static_cast<int>(s);
    EXPECT_NE(key, "fdi") << static_cast<int>(s) << " falls back to the table, not a key";
    if (key.starts_with("fdi.")) {
      EXPECT_TRUE(fdi_keys.insert(key).second) << key << " serves two settings";
    }
  }
  EXPECT_EQ(toml_key_of(Setting::sensor_axes), "geometry");
  EXPECT_EQ(toml_key_of(Setting::parity_groups), "geometry");
  EXPECT_EQ(toml_key_of(Setting::sensor_sigmas), "noise.sigma_mps2");
  EXPECT_EQ(toml_key_of(Setting::flat_line_epochs), "fdi.flat_line_epochs");
  EXPECT_EQ(toml_key_of(Setting::sequential_pair_penalty), "fdi.sequential.pair_penalty");
}

// Values the loader's own bounds would stop are set on a loaded configuration directly, so
// that what answers is the engine's refusal and the key the layer checks give it.
struct Refusal {
  Setting setting;
  std::function<void(fdi::HealthEngineSettings&)> spoil;
  std::string_view message_start;
};

TEST(SettingKeys, EachEngineRefusalIsReportedAtItsSettingsKey) {
  const std::vector<Refusal> refusals = {
      {Setting::false_alarm_probability, [](auto& s) { s.epsa.false_alarm_probability = 1.5; },
       "threshold: false-alarm"},
      {Setting::dsd_threshold_sigma, [](auto& s) { s.epsa.dsd_threshold_sigma = -1.0; }, "EPSA: DSD threshold"},
      {Setting::persistence_n, [](auto& s) { s.persistence_n = 0; }, "health engine: persistence n"},
      {Setting::persistence_k, [](auto& s) { s.persistence_k = 9; }, "health engine: persistence k"},
      {Setting::flat_line_epochs, [](auto& s) { s.flat_line_epochs = 1; }, "health engine: flat-line"},
      {Setting::bias_time_constant_epochs, [](auto& s) { s.bias_time_constant_epochs = -1; },
       "health engine: bias time constant"},
      {Setting::bias_limit_mps2, [](auto& s) { s.bias_limit_mps2 = 0.0; }, "health engine: bias limit"},
      {Setting::sequential_false_detection_per_epoch, [](auto& s) { s.sequential.false_detection_per_epoch = 0.0; },
       "sequential detector: false-isolation"},
      {Setting::sequential_consistency_probability, [](auto& s) { s.sequential.consistency_probability = 1.0; },
       "sequential detector: consistency"},
      {Setting::sequential_decision_margin, [](auto& s) { s.sequential.decision_margin = -1.0; },
       "sequential detector: decision margin"},
      {Setting::sequential_pair_penalty, [](auto& s) { s.sequential.pair_penalty = -1.0; },
       "sequential detector: decision margin and pair penalty"},
  };
  for (const Refusal& r : refusals) {
    DaemonConfig config = load_config_text("", "defaults.toml");
    ASSERT_TRUE(check_layers(config).empty());
    r.spoil(config.fdi);
    const std::vector<LayerProblem> problems = check_layers(config);
    ASSERT_EQ(problems.size(), 1U) << toml_key_of(r.setting);
    EXPECT_EQ(problems[0].key, toml_key_of(r.setting));
    EXPECT_TRUE(problems[0].nodes.empty());
    EXPECT_EQ(problems[0].message.rfind(r.message_start, 0), 0U) << problems[0].message;
  }
}

TEST(SettingKeys, AThinParityGroupNamesTheNodesLeftOut) {
  // Nodes 1 to 5 in the x-y plane, 6 and 7 out of it: each node is in some parity relation,
  // but without 6 and 7 the others are flat, so EPSA's leave-two-out group of them is singular.
  std::string toml = "[imu]\nnode_count = 7\n";
  for (int k = 1; k <= 5; ++k) {
    const double t = 2.0 * std::numbers::pi * (k - 1) / 5.0;
    toml += "[[node]]\nid = " + std::to_string(k) + "\naxis = [" + std::to_string(std::cos(t)) + ", " +
            std::to_string(std::sin(t)) + ", 0.0]\n";
  }
  toml += "[[node]]\nid = 6\naxis = [1.0, 0.0, 1.0]\n[[node]]\nid = 7\naxis = [0.0, 1.0, 1.0]\n";
  try {
    (void)load_config_text(toml, "flat.toml");
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    ASSERT_EQ(e.problems().size(), 1U);
    const ConfigProblem& p = e.problems()[0];
    EXPECT_EQ(p.key, "node[5].axis") << p.to_string();
    EXPECT_GT(p.line, 0U) << p.to_string();
    EXPECT_EQ(
        p.message,
        "without nodes 6 and 7 the other axes are too close to a plane for EPSA's leave-two-out group (EPSA: some "
        "group of the configured axes does not span three dimensions)")
        << p.to_string();
  }
}

namespace alignment = drivers::alignment;

TEST(SettingKeys, EveryAlignerSettingHasItsOwnKey) {
  using S = alignment::Setting;
  // The clock model's settings have no TOML key (the daemon runs its defaults), and the daemon
  // keeps the default backlog, so only a latency budget above it trips max_backlog_ns.
  const std::map<S, std::string_view> expected = {
      {S::node_count, "imu.node_count"},
      {S::sample_rate_hz, "imu.sample_rate_hz"},
      {S::epoch_rate_hz, "alignment.epoch_rate_hz"},
      {S::latency_budget_ns, "alignment.latency_budget_us"},
      {S::stale_after_periods, "alignment.stale_after_periods"},
      {S::max_backlog_ns, "alignment.latency_budget_us"},
      {S::clock_min_receive_latency_ns, "alignment"},
      {S::clock_bin_us, "alignment"},
      {S::clock_prior_latency_scale_ns, "alignment"},
      {S::clock_window_bins, "alignment"},
      {S::clock_max_drift_ppm, "alignment"},
      {S::clock_settle_us, "alignment"},
      {S::clock_step_back_ns, "alignment"},
      {S::clock_step_forward_ns, "alignment"},
  };
  std::set<std::string_view> keys;
  for (const S s : alignment::kAllSettings) {
    const auto it = expected.find(s);
    ASSERT_NE(it, expected.end()) << static_cast<int>(s) << " is not in this test's table";
    EXPECT_EQ(toml_key_of(s), it->second) << static_cast<int>(s);
    if (it->second != "alignment" && s != S::max_backlog_ns) {
      EXPECT_TRUE(keys.insert(it->second).second) << it->second << " serves two settings";
    }
  }
}

// The daemon's configuration carries the aligner's settings the TOML can set; values the
// loader's own bounds would stop are set on a loaded configuration directly, so that what
// answers is the aligner's refusal and the key the layer checks give it.
struct AlignerRefusal {
  std::string_view key;
  std::function<void(DaemonConfig&)> spoil;
  std::string_view message;
};

TEST(SettingKeys, EachAlignerRefusalIsReportedAtItsSettingsKey) {
  const std::vector<AlignerRefusal> refusals = {
      {"imu.node_count", [](auto& c) { c.node_count = 17; }, "alignment: node_count 17 is outside 1..16"},
      {"imu.sample_rate_hz", [](auto& c) { c.sample_rate_hz = 5000.0; },
       "alignment: sample_rate_hz 5000 is outside 1..1000"},
      {"alignment.epoch_rate_hz", [](auto& c) { c.epoch_rate_hz = 0.5; },
       "alignment: epoch_rate_hz 0.5 is outside 1..1000"},
      {"alignment.latency_budget_us", [](auto& c) { c.latency_budget_us = -1; },
       "alignment: latency_budget_ns -1000 is negative"},
      {"alignment.latency_budget_us", [](auto& c) { c.latency_budget_us = 5'000'000; },
       "alignment: latency_budget_ns 5000000000 spans more than 128 samples at 100 Hz (the per-node history "
       "holds 256)"},
      {"alignment.stale_after_periods", [](auto& c) { c.stale_after_periods = 0; },
       "alignment: stale_after_periods 0 must be at least 1"},
  };
  for (const AlignerRefusal& r : refusals) {
    DaemonConfig config = load_config_text("", "defaults.toml");
    ASSERT_TRUE(check_layers(config).empty());
    r.spoil(config);
    const std::vector<LayerProblem> problems = check_layers(config);
    ASSERT_EQ(problems.size(), 1U) << r.key;
    EXPECT_EQ(problems[0].key, r.key);
    EXPECT_TRUE(problems[0].nodes.empty());
    EXPECT_EQ(problems[0].message, r.message);
  }
}

}  // namespace
}  // namespace rimu::daemon
