#include "daemon/config/layer_checks.hpp"

#include <cstdio>
#include <optional>

#include "drivers/alignment/aligner_config.hpp"
#include "fdi/health/health_engine.hpp"
#include "fdi/parity_coverage.hpp"

namespace rimu::daemon {
namespace {

std::string axis_text(const Eigen::Vector3d& a) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%.6g, %.6g, %.6g]", a.x(), a.y(), a.z());
  return buf;
}

std::string node_text(int sensor) { return std::to_string(sensor + 1); }

LayerProblem coverage_problem(const fdi::Geometry& geometry, const fdi::CoverageFinding& f) {
  using fdi::CoverageProblem;
  switch (f.problem) {
    case CoverageProblem::same_axis:
    case CoverageProblem::opposite_axis:
      return LayerProblem{"",
                          {f.sensor + 1, f.other + 1},
                          "node " + node_text(f.sensor) +
                              (f.problem == CoverageProblem::opposite_axis ? " has the opposite axis of node "
                                                                           : " has the same axis as node ") +
                              node_text(f.other) + " (" + axis_text(geometry.axis(f.sensor)) +
                              "): a fault of one cannot be told from a fault of the other, and with other nodes out "
                              "FDI could check neither"};
    case CoverageProblem::in_no_parity_relation:
      return LayerProblem{"",
                          {f.sensor + 1},
                          "node " + node_text(f.sensor) + " (axis " + axis_text(geometry.axis(f.sensor)) +
                              ") is in no parity relation: without it the other axes do not span three dimensions, so "
                              "no fault of it could ever be detected"};
    case CoverageProblem::thin_group_of_all:
    case CoverageProblem::thin_group_without_one:
    case CoverageProblem::thin_group_without_two: break;  // epsa_group_problem tells these, with the engine's refusal
  }
  return LayerProblem{"geometry", {}, "unexpected parity coverage finding"};
}

// Which of EPSA's groups (all, all but one, all but two) the engine refused the geometry for:
// the nodes left out name where the geometry is too thin.
LayerProblem epsa_group_problem(const DaemonConfig& config, const std::string& engine_message) {
  const fdi::Geometry geometry = config.geometry();
  const int n = geometry.sensor_count();
  const std::optional<fdi::CoverageFinding> thin = fdi::find_thin_epsa_group(geometry, config.noise_model());
  LayerProblem p;
  const std::string tail = " (" + engine_message + ")";
  const auto all_nodes = [&] {
    for (int k = 1; k <= n; ++k) p.nodes.push_back(k);
  };
  if (!thin) {
    all_nodes();
    p.message = engine_message;
    return p;
  }
  switch (thin->problem) {
    case fdi::CoverageProblem::thin_group_without_one:
      p.nodes = {thin->sensor + 1};
      p.message = "without node " + node_text(thin->sensor) +
                  " the other axes are too close to a plane for EPSA's leave-one-out group" + tail;
      return p;
    case fdi::CoverageProblem::thin_group_without_two:
      p.nodes = {thin->sensor + 1, thin->other + 1};
      p.message = "without nodes " + node_text(thin->sensor) + " and " + node_text(thin->other) +
                  " the other axes are too close to a plane for EPSA's leave-two-out group" + tail;
      return p;
    case fdi::CoverageProblem::thin_group_of_all:
    case fdi::CoverageProblem::same_axis:
    case fdi::CoverageProblem::opposite_axis:
    case fdi::CoverageProblem::in_no_parity_relation: break;
  }
  all_nodes();
  p.message = "the axes of all " + std::to_string(n) +
              " nodes together are too close to a plane for EPSA's group of all sensors" + tail;
  return p;
}

}  // namespace

std::string_view toml_key_of(fdi::Setting setting) {
  using fdi::Setting;
  // No default: -Wswitch names a Setting added to fdi/ without a key here.
  switch (setting) {
    case Setting::sensor_axes: return "geometry";
    case Setting::sensor_sigmas: return "noise.sigma_mps2";
    case Setting::parity_groups: return "geometry";
    case Setting::false_alarm_probability: return "fdi.false_alarm_probability";
    case Setting::dsd_threshold_sigma: return "fdi.dsd_threshold_sigma";
    case Setting::persistence_n: return "fdi.persistence_n";
    case Setting::persistence_k: return "fdi.persistence_k";
    case Setting::flat_line_epochs: return "fdi.flat_line_epochs";
    case Setting::bias_time_constant_epochs: return "fdi.bias_time_constant_epochs";
    case Setting::bias_limit_mps2: return "fdi.bias_limit_mps2";
    case Setting::sequential_false_detection_per_epoch: return "fdi.sequential.false_detection_per_epoch";
    case Setting::sequential_consistency_probability: return "fdi.sequential.consistency_probability";
    case Setting::sequential_decision_margin: return "fdi.sequential.decision_margin";
    case Setting::sequential_pair_penalty: return "fdi.sequential.pair_penalty";
  }
  return "fdi";  // not a Setting fdi/ throws
}

std::string_view toml_key_of(drivers::alignment::Setting setting) {
  using drivers::alignment::Setting;
  // No default: -Wswitch names a Setting added to drivers/alignment without a key here.
  switch (setting) {
    case Setting::node_count: return "imu.node_count";
    case Setting::sample_rate_hz: return "imu.sample_rate_hz";
    case Setting::epoch_rate_hz: return "alignment.epoch_rate_hz";
    case Setting::latency_budget_ns: return "alignment.latency_budget_us";
    case Setting::stale_after_periods: return "alignment.stale_after_periods";
    // The daemon keeps the default backlog (1 s), so only a latency budget above it is refused.
    case Setting::max_backlog_ns: return "alignment.latency_budget_us";
    // The clock model's settings have no TOML key (the daemon runs the defaults): the table.
    case Setting::clock_min_receive_latency_ns:
    case Setting::clock_bin_us:
    case Setting::clock_prior_latency_scale_ns:
    case Setting::clock_window_bins:
    case Setting::clock_max_drift_ppm:
    case Setting::clock_settle_us:
    case Setting::clock_step_back_ns:
    case Setting::clock_step_forward_ns: return "alignment";
  }
  return "alignment";  // not a Setting drivers/alignment throws
}

std::vector<LayerProblem> check_parity_coverage(const fdi::Geometry& geometry) {
  std::vector<LayerProblem> problems;
  for (const fdi::CoverageFinding& f : fdi::check_parity_coverage(geometry))
    problems.push_back(coverage_problem(geometry, f));
  return problems;
}

std::vector<LayerProblem> check_layers(const DaemonConfig& config) {
  std::vector<LayerProblem> problems = daemon::check_parity_coverage(config.geometry());
  if (!problems.empty()) return problems;  // the engine would only restate them, less clearly
  try {
    (void)fdi::HealthEngine(config.geometry(), config.noise_model(), config.fdi);
  } catch (const fdi::ConfigurationError& e) {
    if (e.setting() == fdi::Setting::parity_groups) {
      problems.push_back(epsa_group_problem(config, e.what()));
    } else {
      problems.push_back(LayerProblem{std::string(toml_key_of(e.setting())), {}, e.what()});
    }
  }
  if (const auto error = drivers::alignment::find_config_error(config.aligner_config())) {
    problems.push_back(LayerProblem{std::string(toml_key_of(error->setting())), {}, error->what()});
  }
  return problems;
}

}  // namespace rimu::daemon
