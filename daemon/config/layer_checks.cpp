#include "daemon/config/layer_checks.hpp"

#include <cmath>
#include <cstdio>
#include <string_view>

#include <Eigen/Dense>

#include "drivers/alignment/aligner_config.hpp"
#include "fdi/configuration_error.hpp"
#include "fdi/health/health_engine.hpp"
#include "fdi/parity_group_table.hpp"

namespace rimu::daemon {
namespace {

// W_kk below this (of at most 1) is a sensor no relation involves, up to rounding.
constexpr double kUnmonitoredTolerance = 1e-9;
// |h_i x h_j| below this (0.2 arc-seconds) is one axis as far as any accelerometer can tell.
constexpr double kSharedAxisTolerance = 1e-6;

std::string axis_text(const Eigen::Vector3d& a) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%.6g, %.6g, %.6g]", a.x(), a.y(), a.z());
  return buf;
}

// The engine's messages start with the setting they are about; the key of each.
std::string key_of_engine_message(std::string_view m) {
  struct Prefix {
    std::string_view text;
    const char* key;
  };
  static constexpr Prefix kPrefixes[] = {
      {"health engine: flat-line", "fdi.flat_line_epochs"},
      {"health engine: persistence n", "fdi.persistence_n"},
      {"health engine: persistence k", "fdi.persistence_k"},
      {"health engine: bias limit", "fdi.bias_limit_mps2"},
      {"sequential detector: false-isolation", "fdi.sequential.false_detection_per_epoch"},
      {"sequential detector: consistency", "fdi.sequential.consistency_probability"},
      {"sequential detector: decision margin", "fdi.sequential.decision_margin"},
      {"threshold: false-alarm", "fdi.false_alarm_probability"},
      {"EPSA: DSD", "fdi.dsd_threshold_sigma"},
      {"noise model", "noise.sigma_mps2"},
  };
  for (const Prefix& p : kPrefixes) {
    if (m.substr(0, p.text.size()) == p.text) return p.key;
  }
  return "fdi";
}

std::string key_of_aligner_message(std::string_view m) {
  if (m.find("latency_budget") != std::string_view::npos) return "alignment.latency_budget_us";
  if (m.find("epoch_rate_hz") != std::string_view::npos) return "alignment.epoch_rate_hz";
  if (m.find("sample_rate_hz") != std::string_view::npos) return "imu.sample_rate_hz";
  if (m.find("stale_after_periods") != std::string_view::npos) return "alignment.stale_after_periods";
  if (m.find("node_count") != std::string_view::npos) return "imu.node_count";
  return "alignment";
}

// Which of EPSA's groups (all, all but one, all but two) has a singular Gram matrix, on the
// whitened axes the engine uses: the nodes left out name where the geometry is too thin.
LayerProblem degenerate_epsa_group(const DaemonConfig& config, const std::string& engine_message) {
  const fdi::Geometry geometry = config.geometry();
  const fdi::NoiseModel noise = config.noise_model();
  const int n = geometry.sensor_count();
  std::array<Eigen::Vector3d, fdi::kMaxSensors> weighted{};
  for (int k = 0; k < n; ++k) weighted[static_cast<std::size_t>(k)] = noise.whitening(k) * geometry.axis(k);
  fdi::ParityGroupCache cache(weighted);
  const fdi::ParityGroupTable& t = cache.table(fdi::SensorSet::first(n));
  LayerProblem p;
  const std::string tail = " (" + engine_message + ")";
  if (!t.all_usable) {
    for (int k = 1; k <= n; ++k) p.nodes.push_back(k);
    p.message = "the axes of all " + std::to_string(n) +
                " nodes together are too close to a plane for EPSA's group of all sensors" + tail;
    return p;
  }
  for (int k = 0; k < n; ++k) {
    if (!t.without_invertible[static_cast<std::size_t>(k)]) {
      p.nodes = {k + 1};
      p.message = "without node " + std::to_string(k + 1) +
                  " the other axes are too close to a plane for EPSA's leave-one-out group" + tail;
      return p;
    }
  }
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < j; ++i) {
      if (!t.without_pair_invertible[static_cast<std::size_t>(fdi::pair_index(i, j))]) {
        p.nodes = {i + 1, j + 1};
        p.message = "without nodes " + std::to_string(i + 1) + " and " + std::to_string(j + 1) +
                    " the other axes are too close to a plane for EPSA's leave-two-out group" + tail;
        return p;
      }
    }
  }
  for (int k = 1; k <= n; ++k) p.nodes.push_back(k);
  p.message = engine_message;
  return p;
}

}  // namespace

std::vector<LayerProblem> check_parity_coverage(const fdi::Geometry& geometry) {
  std::vector<LayerProblem> problems;
  const int n = geometry.sensor_count();
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < j; ++i) {
      if (geometry.axis(i).cross(geometry.axis(j)).norm() < kSharedAxisTolerance) {
        const bool opposite = geometry.axis(i).dot(geometry.axis(j)) < 0.0;
        problems.push_back(LayerProblem{
            "",
            {j + 1, i + 1},
            "node " + std::to_string(j + 1) + (opposite ? " has the opposite axis of node " : " has the same axis as node ") +
                std::to_string(i + 1) + " (" + axis_text(geometry.axis(j)) +
                "): a fault of one cannot be told from a fault of the other, and with other nodes out "
                "FDI could check neither"});
      }
    }
  }
  const Eigen::MatrixXd h = geometry.axes();
  const Eigen::Matrix3d gram_inverse = (h.transpose() * h).inverse();
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d a = geometry.axis(k);
    const double w_kk = 1.0 - a.dot(gram_inverse * a);
    if (!(w_kk > kUnmonitoredTolerance)) {
      problems.push_back(LayerProblem{
          "",
          {k + 1},
          "node " + std::to_string(k + 1) + " (axis " + axis_text(a) +
              ") is in no parity relation: without it the other axes do not span three dimensions, so "
              "no fault of it could ever be detected"});
    }
  }
  return problems;
}

std::vector<LayerProblem> check_layers(const DaemonConfig& config) {
  std::vector<LayerProblem> problems = check_parity_coverage(config.geometry());
  if (!problems.empty()) return problems;  // the engine would only restate them, less clearly
  try {
    (void)fdi::HealthEngine(config.geometry(), config.noise_model(), config.fdi);
  } catch (const fdi::ConfigurationError& e) {
    const std::string_view m = e.what();
    if (m.substr(0, 16) == "EPSA: some group") {
      problems.push_back(degenerate_epsa_group(config, e.what()));
    } else {
      problems.push_back(LayerProblem{key_of_engine_message(m), {}, e.what()});
    }
  }
  if (std::string error = drivers::alignment::describe_config_error(config.aligner_config()); !error.empty()) {
    problems.push_back(LayerProblem{key_of_aligner_message(error), {}, error});
  }
  return problems;
}

}  // namespace rimu::daemon
