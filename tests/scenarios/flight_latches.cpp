// rimu-flight-latches SCENARIO.toml SEED DURATION_S RATE_HZ: what latches on a flight.
// rimu-sim's flight, in process, through rimud's own pipeline (router, aligner, health
// engine: what `rimud --replay` runs), and for every sensor entering `faulty` one JSON line:
// the time, the reason, how many epochs the isolating window had, the detector's estimate,
// and the fault magnitude per epoch over that window (the weighted least-squares fit of the
// specific force and the isolated sensors' biases, each epoch on its own, with its sigma),
// with the chi-square of their spread about one constant (dof |F| (L - 1)) and of four
// segments' estimates (dof |F| x 3), the largest alignment sigma and the largest change per
// second of the sensors' values over the window (the vehicle's jerk on those axes).
// Beside what rimud could know, what only the simulator knows: each node-epoch's true
// alignment error (the handed-on value less the noise-free specific force on that axis at the
// epoch instant, rimu-sim's own motion model) over the window, as the latched sensors' mean in
// sigmas and as z = error / the epoch's stated sigma (rms and largest over the sensors in use);
// and at the end, on stderr, one JSON line for the whole run: the node clocks' true timing
// error against their stated tau and the same z over every fresh node-epoch. A latch whose
// true z is far above 1 was the alignment's unreported error, not the detector's noise.
// scripts/flight_figures.py --only latches makes docs/fdi.md section 8's table from them.

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "daemon/config/config_loader.hpp"
#include "daemon/pipeline/pipeline.hpp"
#include "drivers/alignment/node_sequencer.hpp"
#include "tools/sim/motion_model.hpp"
#include "tools/sim/scenario_file.hpp"
#include "tools/sim/simulation.hpp"

namespace {

using rimu::fdi::kMaxSensors;
using rimu::fdi::SensorSet;

constexpr int kRing = 64;
constexpr int kSegments = 4;

struct EpochRecord {
  std::int64_t time_ns = 0;
  std::array<double, kMaxSensors> value{};
  std::array<double, kMaxSensors> variance{};
  std::array<double, kMaxSensors> true_error{};  // value less the noise-free specific force (fresh only)
};

// Running sums of z = true error / stated sigma, and of the raw error.
struct TruthTally {
  double error_squares = 0.0;
  double z_squares = 0.0;
  double largest_error = 0.0;
  double largest_z = 0.0;
  long count = 0;
  long beyond_4 = 0;
  void add(double error, double stated) {
    const double z = error / stated;
    error_squares += error * error;
    z_squares += z * z;
    largest_error = std::max(largest_error, std::abs(error));
    largest_z = std::max(largest_z, std::abs(z));
    ++count;
    if (std::abs(z) > 4.0) ++beyond_4;
  }
  double rms() const { return count > 0 ? std::sqrt(error_squares / static_cast<double>(count)) : 0.0; }
  double z_rms() const { return count > 0 ? std::sqrt(z_squares / static_cast<double>(count)) : 0.0; }
  double beyond_4_share() const { return count > 0 ? static_cast<double>(beyond_4) / static_cast<double>(count) : 0.0; }
};

struct EpochFit {
  bool valid = false;
  std::vector<double> magnitude;
  Eigen::MatrixXd covariance;
};

// The specific force and a bias per sensor of `chosen`, from the sensors of `use` this epoch.
struct Normal {
  Eigen::MatrixXd information;
  Eigen::VectorXd projected;
};

Normal normal_of(const EpochRecord& e, SensorSet use, SensorSet chosen, const std::vector<Eigen::Vector3d>& axes) {
  const int p = 3 + chosen.size();
  Normal n{Eigen::MatrixXd::Zero(p, p), Eigen::VectorXd::Zero(p)};
  for (int k : use) {
    const auto i = static_cast<std::size_t>(k);
    Eigen::VectorXd row = Eigen::VectorXd::Zero(p);
    row.head<3>() = axes[i];
    int c = 3;
    for (int j : chosen) {
      if (j == k) row(c) = 1.0;
      ++c;
    }
    const double w = 1.0 / e.variance[i];
    n.information += w * row * row.transpose();
    n.projected += w * e.value[i] * row;
  }
  return n;
}

EpochFit solve(const Normal& n, int faults) {
  EpochFit f;
  Eigen::LDLT<Eigen::MatrixXd> ldlt(n.information);
  if (ldlt.info() != Eigen::Success || ldlt.rcond() < 1e-12) return f;
  const Eigen::VectorXd x = ldlt.solve(n.projected);
  const Eigen::MatrixXd cov = ldlt.solve(Eigen::MatrixXd::Identity(n.information.rows(), n.information.cols()));
  f.magnitude.assign(x.data() + 3, x.data() + 3 + faults);
  f.covariance = cov.bottomRightCorner(faults, faults);
  f.valid = true;
  return f;
}

// Spread of fits about their weighted mean: chi-square with faults x (count - 1) dof.
double spread(const std::vector<EpochFit>& fits, int faults) {
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(faults, faults);
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(faults);
  for (const EpochFit& f : fits) {
    const Eigen::MatrixXd w = f.covariance.inverse();
    info += w;
    sum += w * Eigen::Map<const Eigen::VectorXd>(f.magnitude.data(), faults);
  }
  const Eigen::VectorXd mean = info.ldlt().solve(sum);
  double chi2 = 0.0;
  for (const EpochFit& f : fits) {
    const Eigen::VectorXd d = Eigen::Map<const Eigen::VectorXd>(f.magnitude.data(), faults) - mean;
    chi2 += d.dot(f.covariance.ldlt().solve(d));
  }
  return chi2;
}

std::string config_text(double rate_hz) {
  return "[imu]\nnode_count = 7\nsample_rate_hz = " + std::to_string(rate_hz) +
         "\n[can]\nbase_id = 256\n[[source]]\nname = \"can0\"\ninterface = \"can0\"\n";
}

}  // namespace

static int list_latches(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: rimu-flight-latches SCENARIO.toml SEED DURATION_S RATE_HZ\n");
    return 64;
  }
  rimu::sim::ScenarioOverrides overrides;
  if (const char* dir = std::getenv("RIMU_REAL_DATA_DIR")) overrides.real_data_dir = dir;
  overrides.duration_s = std::atof(argv[3]);
  const rimu::sim::Scenario scenario = rimu::sim::load_scenario(argv[1], overrides);
  rimu::sim::Simulation simulation(scenario, std::strtoull(argv[2], nullptr, 10));
  const rimu::daemon::DaemonConfig config = rimu::daemon::load_config_text(config_text(std::atof(argv[4])), "latches");
  rimu::daemon::Pipeline pipeline(config);
  const int n = static_cast<int>(simulation.nodes().size());
  std::vector<Eigen::Vector3d> axes;
  for (const auto& node : simulation.nodes()) axes.emplace_back(node.axis[0], node.axis[1], node.axis[2]);
  const double sigma = simulation.nodes()[0].sensor.sigma_mps2;
  const std::int64_t start_ns = simulation.start_time_ns();

  std::vector<rimu::sim::AxisProjection> truth;
  for (const auto& node : simulation.nodes()) truth.emplace_back(simulation.scenario().motion, node.axis);
  TruthTally values_tally;

  std::array<EpochRecord, kRing> ring{};
  int head = 0;
  long recorded = 0;
  SensorSet previous_in_use;
  pipeline.set_epoch_listener([&](const rimu::daemon::EpochReport& report) {
    EpochRecord& e = ring[static_cast<std::size_t>(head)];
    e.time_ns = report.epoch.host_time_ns;
    for (int k = 0; k < n; ++k) {
      const auto& node = report.epoch.nodes[static_cast<std::size_t>(k)];
      e.value[static_cast<std::size_t>(k)] = node.specific_force_mps2;
      const bool fresh = node.state == rimu::drivers::alignment::NodeEpochState::kFresh && node.has_value;
      // A node with no value this epoch weighs nothing in the fits.
      e.variance[static_cast<std::size_t>(k)] =
          fresh ? sigma * sigma + node.alignment_sigma_mps2 * node.alignment_sigma_mps2 : 1e12;
      const double noise_free =
          truth[static_cast<std::size_t>(k)].specific_force_mps2(static_cast<double>(e.time_ns - start_ns) * 1e-9);
      e.true_error[static_cast<std::size_t>(k)] = fresh ? node.specific_force_mps2 - noise_free : 0.0;
      if (fresh)
        values_tally.add(e.true_error[static_cast<std::size_t>(k)], std::sqrt(e.variance[static_cast<std::size_t>(k)]));
    }
    head = (head + 1) % kRing;
    ++recorded;
    const rimu::fdi::HealthStatus& h = report.health;
    const SensorSet use = previous_in_use;
    previous_in_use = h.in_use;
    if (h.isolated_this_epoch.empty()) return;
    const SensorSet chosen = h.isolated_this_epoch;
    const int faults = chosen.size();
    const int window = h.sensors[static_cast<std::size_t>(chosen.lowest())].reason == rimu::fdi::HealthReason::flat_line
                           ? 0
                           : pipeline.engine().last_sequential_decision().window_epochs;
    std::vector<EpochFit> fits;
    double largest_alignment = 0.0, largest_rate = 0.0;
    TruthTally window_tally;
    double latched_error_sum = 0.0;
    int latched_errors = 0;
    for (int t = 0; t < window && t < recorded && t + 1 < kRing; ++t) {
      const EpochRecord& r = ring[static_cast<std::size_t>((head - 1 - t + 2 * kRing) % kRing)];
      const EpochRecord& before = ring[static_cast<std::size_t>((head - 2 - t + 2 * kRing) % kRing)];
      fits.push_back(solve(normal_of(r, use, chosen, axes), faults));
      for (int k : use) {
        const auto i = static_cast<std::size_t>(k);
        if (r.variance[i] > 1e6) continue;
        window_tally.add(r.true_error[i], std::sqrt(r.variance[i]));
        if (chosen.contains(k)) {
          latched_error_sum += r.true_error[i];
          ++latched_errors;
        }
      }
      for (int k : use) {
        const auto i = static_cast<std::size_t>(k);
        if (r.variance[i] > 1e6 || before.variance[i] > 1e6) continue;
        largest_alignment = std::max(largest_alignment, std::sqrt(r.variance[i] - sigma * sigma) / sigma);
        largest_rate = std::max(largest_rate, std::abs(r.value[i] - before.value[i]) /
                                                  (static_cast<double>(r.time_ns - before.time_ns) * 1e-9));
      }
    }
    std::reverse(fits.begin(), fits.end());  // oldest first
    // A segment's magnitude: its epochs' fits combined (each epoch keeps its own specific force).
    std::vector<EpochFit> segments;
    if (window >= kSegments && static_cast<int>(fits.size()) == window) {
      for (int s = 0; s < kSegments; ++s) {
        Eigen::MatrixXd info = Eigen::MatrixXd::Zero(faults, faults);
        Eigen::VectorXd sum = Eigen::VectorXd::Zero(faults);
        bool valid = true;
        for (int t = s * window / kSegments; t < (s + 1) * window / kSegments; ++t) {
          const EpochFit& f = fits[static_cast<std::size_t>(t)];
          valid = valid && f.valid;
          if (!f.valid) continue;
          const Eigen::MatrixXd w = f.covariance.inverse();
          info += w;
          sum += w * Eigen::Map<const Eigen::VectorXd>(f.magnitude.data(), faults);
        }
        EpochFit combined;
        combined.valid = valid;
        if (valid) {
          combined.covariance = info.inverse();
          const Eigen::VectorXd mean = combined.covariance * sum;
          combined.magnitude.assign(mean.data(), mean.data() + faults);
        }
        segments.push_back(combined);
      }
    }
    std::printf("{\"t_s\": %.4f, \"sensors\": [", static_cast<double>(e.time_ns - start_ns) * 1e-9);
    bool first = true;
    for (int k : chosen) {
      std::printf("%s%d", first ? "" : ", ", k + 1);
      first = false;
    }
    const auto& latched = h.sensors[static_cast<std::size_t>(chosen.lowest())];
    std::printf("], \"reason\": \"%s\", \"window_epochs\": %d, \"estimate_mps2\": %.5f, \"estimate_sigma_mps2\": %.5f",
                std::string(rimu::fdi::to_string(latched.reason)).c_str(), window, latched.fault_estimate_mps2,
                latched.fault_sigma_mps2);
    std::printf(", \"epoch_magnitudes_sigma\": [");
    for (std::size_t t = 0; t < fits.size(); ++t) {
      const EpochFit& f = fits[t];
      std::printf("%s%.2f", t ? ", " : "", f.valid ? f.magnitude[0] / std::sqrt(f.covariance(0, 0)) : 0.0);
    }
    bool all_valid = !fits.empty();
    for (const EpochFit& f : fits) all_valid = all_valid && f.valid;
    bool segments_valid = !segments.empty();
    for (const EpochFit& f : segments) segments_valid = segments_valid && f.valid;
    std::printf("], \"epoch_spread_chi2\": %.1f, \"epoch_spread_dof\": %d", all_valid ? spread(fits, faults) : -1.0,
                faults * (static_cast<int>(fits.size()) - 1));
    std::printf(", \"segment_magnitudes_mps2\": [");
    for (std::size_t s = 0; s < segments.size(); ++s)
      std::printf("%s%.4f", s ? ", " : "", segments[s].valid ? segments[s].magnitude[0] : 0.0);
    std::printf("], \"segment_spread_chi2\": %.1f, \"segment_spread_dof\": %d",
                segments_valid ? spread(segments, faults) : -1.0, faults * (kSegments - 1));
    std::printf(", \"largest_alignment_sigma_over_sigma\": %.1f, \"largest_rate_mps3\": %.1f", largest_alignment,
                largest_rate);
    std::printf(", \"true_error_of_latched_sigma\": %.2f, \"true_z_rms\": %.2f, \"true_z_largest\": %.1f}\n",
                latched_errors > 0 ? latched_error_sum / latched_errors / sigma : 0.0, window_tally.z_rms(),
                window_tally.largest_z);
    std::fflush(stdout);
  });
  rimu::sim::SimulatedFrame frame;
  std::int64_t last_ns = 0;
  // Each node's 64-bit node time as the aligner's own sequencer makes it (the clock model's
  // timeline), so the model can be asked what host time it gives that sample.
  std::vector<rimu::drivers::alignment::NodeSequencer> sequencers(
      static_cast<std::size_t>(n), rimu::drivers::alignment::NodeSequencer(1e6 / std::atof(argv[4])));
  TruthTally timing_tally;
  while (simulation.next(frame)) {
    pipeline.receive(frame.received);
    last_ns = frame.received.host_time_ns;
    if (frame.origin != rimu::sim::FrameOrigin::sample || frame.sample.node < 1 || frame.sample.node > n) continue;
    const rimu::drivers::alignment::Arrival arrival =
        sequencers[static_cast<std::size_t>(frame.sample.node - 1)].classify(
            frame.sample.node_time_us, frame.sample.counter, frame.received.host_time_ns);
    if (arrival.kind == rimu::drivers::alignment::ArrivalKind::kDuplicate ||
        arrival.kind == rimu::drivers::alignment::ArrivalKind::kOutOfOrder)
      continue;
    const std::int64_t node_time_us = arrival.node_time_us;
    const auto& clock = pipeline.aligner().clock(frame.sample.node);
    if (!clock.settled()) continue;
    const double error_ns =
        static_cast<double>(clock.host_time_ns(node_time_us) - start_ns) - frame.sample_time_s * 1e9;
    // Far off is a restart of the model (a reboot, a step), not the fit's error.
    if (std::abs(error_ns) < 1e7)
      timing_tally.add(error_ns * 1e-3, std::max(1e-3, clock.timing_sigma_ns(node_time_us) * 1e-3));
  }
  pipeline.advance(last_ns);
  std::fprintf(stderr,
               "{\"timing_error_rms_us\": %.2f, \"timing_error_largest_us\": %.1f, \"timing_z_rms\": %.3f,"
               " \"value_error_rms_mps2\": %.5f, \"value_z_rms\": %.3f, \"value_z_beyond_4\": %.5f}\n",
               timing_tally.rms(), timing_tally.largest_error, timing_tally.z_rms(), values_tally.rms(),
               values_tally.z_rms(), values_tally.beyond_4_share());
  return 0;
}

int main(int argc, char** argv) {
  // A scenario or configuration it cannot load is named, not an abort.
  try {
    return list_latches(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rimu-flight-latches: %s\n", e.what());
    return 65;
  }
}
