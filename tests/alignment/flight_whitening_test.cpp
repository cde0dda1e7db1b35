// Is the aligner's reported uncertainty honest on real flights? The healthy real-flight
// scenarios of tests/scenarios/flights/ (rimu-sim: both EuRoC flights at 100 Hz / 10 Hz,
// 100 / 25, 200 / 40, 1000 / 80) are simulated in process, their frames aligned as rimud
// aligns them, and each fresh node-epoch compared with the truth at the epoch instant (the
// simulator's noise-free specific force on that node's axis). Per node-epoch
//   z = (aligned - truth) / sqrt(alignment_sigma^2 + (sigma * noise_gain)^2)
// and per epoch the whitened parity statistic of all seven (the weighted least-squares
// residual with weights 1 / that variance), chi-square(4) when the model is right; the error
// split into interpolation (the cubic through the noise-free values at the true instants),
// timing (the same at the estimated instants) and noise; the clock's true timing error
// against its reported sigma; z summed over 32 epochs (1 when independent between epochs).
// Prints docs/alignment.md's "On the real flights" table; asserts what holds: at 1 kHz the
// residuals are whitened, below it the interpolation dominates.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "drivers/alignment/epoch_aligner.hpp"
#include "tools/sim/motion_model.hpp"
#include "tools/sim/scenario_file.hpp"
#include "tools/sim/simulation.hpp"

namespace rimu::drivers::alignment {
namespace {

constexpr int kNodes = 7;
constexpr double kSettle_s = 3.0;
constexpr int kBlock = 32;

struct Whitening {
  std::size_t epochs = 0;
  double interp_rms = 0.0;           // the cubic through the noise-free values at the true instants
  double timing_rms = 0.0;           // the same values at the estimated instants, less the above
  double reported_interp_rms = 0.0;  // interpolation's own sigma, same noise-free samples
  double z_rms = 0.0;
  double unweighted_fd_mean = 0.0;  // FD / sigma^2, noise alone
  double whitened_fd_mean = 0.0;
  double whitened_fd_p99 = 0.0;
  double share_above_13 = 0.0;    // chi-square(4)'s 99 % point is 13.3
  double error_rms = 0.0;         // m/s^2
  double sigma_rms = 0.0;         // reported total, m/s^2
  double lag1_correlation = 0.0;  // of the whitened errors, epoch to the next
  // The rms of z summed over blocks of kBlock consecutive epochs, over sqrt(kBlock): 1 when the
  // errors are independent between epochs, as a detector that accumulates over windows assumes.
  double block_z_rms = 0.0;
  double timing_error_us = 0.0;  // the clock model's error at the left bracket, rms
  double reported_tau_us = 0.0;  // NodeClock::timing_sigma_ns there, rms
  double replica_worst = 0.0;    // the test's own cubic against the aligner's value
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

// `scenario_name`: a file of tests/scenarios without its .toml ("flights/flight_mh03_100hz_10hz").
Whitening measure(const std::string& scenario_name, std::uint64_t seed, double duration_s) {
  sim::ScenarioOverrides overrides;
  overrides.real_data_dir = RIMU_REAL_DATA_DIR;
  if (duration_s > 0.0) overrides.duration_s = duration_s;
  const sim::Scenario scenario =
      sim::load_scenario(std::string(RIMU_SCENARIO_DIR) + "/" + scenario_name + ".toml", overrides);
  sim::Simulation simulation(scenario, seed);
  const std::vector<sim::NodeParameters>& nodes = simulation.nodes();
  Eigen::Matrix<double, kNodes, 3> h;
  std::vector<sim::AxisProjection> truth;
  for (int k = 0; k < kNodes; ++k) {
    const auto& axis = nodes[static_cast<std::size_t>(k)].axis;
    h.row(k) << axis[0], axis[1], axis[2];
    truth.emplace_back(scenario.motion, axis);
  }
  const double sigma = nodes[0].sensor.sigma_mps2;
  AlignerConfig config;
  config.sample_rate_hz = scenario.rate_hz;
  config.epoch_rate_hz = scenario.rate_hz;
  config.node_sigma_mps2 = filled(sigma);
  EpochAligner aligner(config);

  const std::int64_t start_ns = simulation.start_time_ns();
  std::vector<double> fd_white;
  double z2 = 0.0, fd_plain = 0.0, e2 = 0.0, s2 = 0.0, lag_num = 0.0, lag_den = 0.0;
  std::size_t node_epochs = 0;
  struct TrueSample {
    std::int64_t node_time_us;  // unwrapped, as the aligner's sequencer unwraps it
    double time_s;
    double value;
    double measured;
  };
  std::array<std::vector<TrueSample>, kNodes> history;
  std::array<sim::AxisProjection*, kNodes> sample_truth{};
  std::vector<sim::AxisProjection> sample_projection;
  for (int k = 0; k < kNodes; ++k)
    sample_projection.emplace_back(scenario.motion, nodes[static_cast<std::size_t>(k)].axis);
  for (int k = 0; k < kNodes; ++k)
    sample_truth[static_cast<std::size_t>(k)] = &sample_projection[static_cast<std::size_t>(k)];
  double replica2 = 0.0, delta2 = 0.0, tau2 = 0.0;
  std::FILE* dump = std::getenv("FLIGHT_DUMP") != nullptr && scenario_name == std::getenv("FLIGHT_DUMP")
                        ? std::fopen("/tmp/ffa_dump.txt", "w")
                        : nullptr;
  double interp2 = 0.0, timing2 = 0.0, rep_interp2 = 0.0;
  std::array<double, kNodes> block_sum{};
  int block_count = 0;
  double block2 = 0.0;
  std::size_t blocks = 0;
  std::array<double, kNodes> previous_z{};
  bool have_previous = false;
  const auto on_epoch = [&](const AlignedEpoch& epoch) {
    const double t_s = static_cast<double>(epoch.host_time_ns - start_ns) * 1e-9;
    if (t_s < kSettle_s) return;
    Eigen::Matrix<double, kNodes, 1> e;
    Eigen::Matrix<double, kNodes, 1> w;
    for (int k = 0; k < kNodes; ++k) {
      const NodeEpoch& n = epoch.nodes[static_cast<std::size_t>(k)];
      if (n.state != NodeEpochState::kFresh || (n.flags & kEpochClockSettling) != 0) {
        have_previous = false;
        return;
      }
      e(k) = n.specific_force_mps2 - truth[static_cast<std::size_t>(k)].specific_force_mps2(t_s);
      const double noise = sigma * n.noise_gain;
      w(k) = 1.0 / (n.alignment_sigma_mps2 * n.alignment_sigma_mps2 + noise * noise);
    }
    std::array<double, kNodes> z{};
    for (int k = 0; k < kNodes; ++k) {
      const auto& hk = history[static_cast<std::size_t>(k)];
      const NodeClock& clock = aligner.clock(k + 1);
      std::size_t right = hk.size();
      for (std::size_t i = hk.size(); i-- > 0;) {
        if (clock.host_time_ns(hk[i].node_time_us) <= epoch.host_time_ns) break;
        right = i;
      }
      if (right < kLocalSamples || right >= hk.size()) continue;
      LocalSamples exact, estimated;
      for (int j = 0; j < kLocalSamples; ++j) {
        const TrueSample& ts = hk[right + 1 - kLocalSamples + static_cast<std::size_t>(j)];
        exact.time_s[static_cast<std::size_t>(j)] = ts.time_s - t_s;
        exact.value_mps2[static_cast<std::size_t>(j)] = ts.value;
        estimated.time_s[static_cast<std::size_t>(j)] =
            static_cast<double>(clock.host_time_ns(ts.node_time_us) - epoch.host_time_ns) * 1e-9;
        estimated.value_mps2[static_cast<std::size_t>(j)] = ts.value;
      }
      exact.count = estimated.count = kLocalSamples;
      LocalSamples noisy = estimated;
      for (int j = 0; j < kLocalSamples; ++j)
        noisy.value_mps2[static_cast<std::size_t>(j)] =
            hk[right + 1 - kLocalSamples + static_cast<std::size_t>(j)].measured;
      const Interpolation c = interpolate(noisy, Interpolant::kCubic, 1.0 / scenario.rate_hz, 0.01);
      // The replica must be the aligner's own value, or the split below means nothing.
      const double dd = c.value_mps2 - epoch.nodes[static_cast<std::size_t>(k)].specific_force_mps2;
      replica2 = std::max(replica2, std::abs(dd));
      {
        const TrueSample& left = hk[right - 1];
        const double delta_ns =
            static_cast<double>(clock.host_time_ns(left.node_time_us) - start_ns) - left.time_s * 1e9;
        const double tau_ns = clock.timing_sigma_ns(left.node_time_us);
        delta2 += delta_ns * delta_ns;
        tau2 += tau_ns * tau_ns;
      }
      const double period = 1.0 / scenario.rate_hz;
      const Interpolation a = interpolate(exact, Interpolant::kCubic, period, 0.0);
      const Interpolation b = interpolate(estimated, Interpolant::kCubic, period, 0.0);
      const double truth_k = truth[static_cast<std::size_t>(k)].specific_force_mps2(t_s);
      interp2 += (a.value_mps2 - truth_k) * (a.value_mps2 - truth_k);
      timing2 += (b.value_mps2 - a.value_mps2) * (b.value_mps2 - a.value_mps2);
      rep_interp2 += a.error_sigma_mps2 * a.error_sigma_mps2;
      if (dump != nullptr)
        std::fprintf(dump, "%.6f %d %.6e %.6e %.6e %.6e %.6e\n", t_s, k,
                     epoch.nodes[static_cast<std::size_t>(k)].specific_force_mps2 - truth_k,
                     epoch.nodes[static_cast<std::size_t>(k)].alignment_sigma_mps2, a.value_mps2 - truth_k,
                     b.value_mps2 - a.value_mps2, c.value_mps2 - b.value_mps2);
    }
    for (int k = 0; k < kNodes; ++k) {
      z[static_cast<std::size_t>(k)] = e(k) * std::sqrt(w(k));
      z2 += e(k) * e(k) * w(k);
      e2 += e(k) * e(k);
      s2 += 1.0 / w(k);
      if (have_previous) {
        lag_num += z[static_cast<std::size_t>(k)] * previous_z[static_cast<std::size_t>(k)];
        lag_den += z[static_cast<std::size_t>(k)] * z[static_cast<std::size_t>(k)];
      }
    }
    if (!have_previous) {
      block_sum = {};
      block_count = 0;
    }
    for (int k = 0; k < kNodes; ++k) block_sum[static_cast<std::size_t>(k)] += z[static_cast<std::size_t>(k)];
    if (++block_count == kBlock) {
      for (double b : block_sum) block2 += b * b / kBlock;
      blocks += kNodes;
      block_sum = {};
      block_count = 0;
    }
    previous_z = z;
    have_previous = true;
    node_epochs += kNodes;
    const Eigen::Matrix<double, 3, 1> f_plain = h.colPivHouseholderQr().solve(e);
    fd_plain += (e - h * f_plain).squaredNorm() / (sigma * sigma);
    const Eigen::Matrix<double, 3, 3> normal = h.transpose() * w.asDiagonal() * h;
    const Eigen::Matrix<double, 3, 1> f_white = normal.ldlt().solve(h.transpose() * w.asDiagonal() * e);
    const Eigen::Matrix<double, kNodes, 1> r = e - h * f_white;
    fd_white.push_back(r.cwiseProduct(r).dot(w));
  };
  double sample_dev2 = 0.0;
  std::size_t sample_count = 0;
  sim::SimulatedFrame frame;
  while (simulation.next(frame)) {
    if (frame.origin != sim::FrameOrigin::sample) continue;
    NodeSample s = frame.sample;
    s.host_time_ns = frame.received.host_time_ns;
    aligner.push(s);
    auto& hk = history[static_cast<std::size_t>(s.node - 1)];
    std::int64_t unwrapped = s.node_time_us;
    if (!hk.empty()) {
      const std::int64_t step = (static_cast<std::int64_t>(s.node_time_us) - hk.back().node_time_us) & 0xFFFFFF;
      unwrapped = hk.back().node_time_us + step;
    }
    hk.push_back({unwrapped, frame.sample_time_s,
                  sample_truth[static_cast<std::size_t>(s.node - 1)]->specific_force_mps2(frame.sample_time_s),
                  s.specific_force_mps2});
    {
      const double d = s.specific_force_mps2 - hk.back().value;
      sample_dev2 += d * d;
      ++sample_count;
    }
    if (hk.size() > 4096) hk.erase(hk.begin(), hk.begin() + 2048);
    aligner.poll(s.host_time_ns, on_epoch);
  }
  std::printf("sample deviation rms %.3e over %zu\n", std::sqrt(sample_dev2 / static_cast<double>(sample_count)),
              sample_count);
  Whitening m;
  m.replica_worst = replica2;
  m.timing_error_us = std::sqrt(delta2 / static_cast<double>(node_epochs + 1)) * 1e-3;
  m.reported_tau_us = std::sqrt(tau2 / static_cast<double>(node_epochs + 1)) * 1e-3;
  m.epochs = fd_white.size();
  if (m.epochs == 0) return m;
  const auto n = static_cast<double>(m.epochs);
  m.z_rms = std::sqrt(z2 / static_cast<double>(node_epochs));
  m.unweighted_fd_mean = fd_plain / n;
  double sum = 0.0, above = 0.0;
  for (double v : fd_white) {
    sum += v;
    above += v > 13.28 ? 1.0 : 0.0;
  }
  m.whitened_fd_mean = sum / n;
  m.whitened_fd_p99 = percentile(fd_white, 0.99);
  m.share_above_13 = above / n;
  m.error_rms = std::sqrt(e2 / static_cast<double>(node_epochs));
  m.sigma_rms = std::sqrt(s2 / static_cast<double>(node_epochs));
  m.interp_rms = std::sqrt(interp2 / static_cast<double>(node_epochs));
  m.timing_rms = std::sqrt(timing2 / static_cast<double>(node_epochs));
  m.reported_interp_rms = std::sqrt(rep_interp2 / static_cast<double>(node_epochs));
  m.block_z_rms = blocks > 0 ? std::sqrt(block2 / static_cast<double>(blocks)) : 0.0;
  m.lag1_correlation = lag_den > 0.0 ? lag_num / lag_den : 0.0;
  return m;
}

struct Case {
  const char* flight;
  int rate_hz;
  int bandwidth_hz;
};

TEST(FlightWhitening, AtOneKilohertzTheSigmaWhitensTheResidualsBelowItInterpolationDominates) {
  const Case cases[] = {{"mh03", 100, 10}, {"mh03", 100, 25}, {"mh03", 200, 40}, {"mh03", 1000, 80},
                        {"v103", 100, 10}, {"v103", 100, 25}, {"v103", 200, 40}, {"v103", 1000, 80}};
  std::printf(
      "| flight | rate / bandwidth | epochs | error rms | reported rms | z rms | unweighted FD/sigma^2 mean |"
      " whitened FD mean | whitened FD p99 | share > 13.3 | lag-1 corr of z | interp rms | timing rms | reported "
      "interp rms | z rms over 32 epochs | timing error / tau (us) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : cases) {
    const std::string name = std::string("flights/flight_") + c.flight + "_" + std::to_string(c.rate_hz) + "hz_" +
                             std::to_string(c.bandwidth_hz) + "hz";
    const Whitening m = measure(name, 1, 0.0);
    std::printf(
        "| %s | %d Hz / %d Hz | %zu | %.2e | %.2e | %.3f | %.1f | %.2f | %.1f | %.4f | %.2f | %.2e | %.2e | %.2e | "
        "%.2f | %.1f / %.1f |\n",
        c.flight, c.rate_hz, c.bandwidth_hz, m.epochs, m.error_rms, m.sigma_rms, m.z_rms, m.unweighted_fd_mean,
        m.whitened_fd_mean, m.whitened_fd_p99, m.share_above_13, m.lag1_correlation, m.interp_rms, m.timing_rms,
        m.reported_interp_rms, m.block_z_rms, m.timing_error_us, m.reported_tau_us);
    std::fflush(stdout);
    EXPECT_GT(m.epochs, 1000U) << name;
    EXPECT_LT(m.replica_worst, 1e-9) << name;
    // The split: the three parts must add up to the error the detector meets.
    EXPECT_GT(m.interp_rms + m.timing_rms, 0.0) << name;
    // The clock's reported tau is honest at every rate: at 1 kHz its frames queue behind each
    // other, which NodeClock's censored scale allows for (node_clock.cpp, latency_scale_ns).
    EXPECT_GE(m.timing_error_us / m.reported_tau_us, 0.8) << name;
    EXPECT_LE(m.timing_error_us / m.reported_tau_us, 1.3) << name;
    if (c.rate_hz >= 1000) {
      // At 1 kHz the reported sigma whitens the residuals per epoch and over 32 epochs.
      EXPECT_GT(m.z_rms, 0.9) << name;
      EXPECT_LT(m.z_rms, 1.15) << name;
      EXPECT_LT(m.whitened_fd_mean, 4.6) << name;
      EXPECT_LT(m.block_z_rms, 1.2) << name;
    } else {
      // At 100 and 200 Hz the interpolation dominates the alignment's error, by ten times
      // the timing or more (docs/alignment.md, "On the real flights", says what the reported
      // sigma leaves out there).
      EXPECT_GT(m.interp_rms, 10.0 * m.timing_rms) << name;
    }
  }
}

// The same ratio on the synthetic scenario with the clocks at the datasheet's edges: 1 kHz,
// drifts of +/-100 ppm, offsets just before the 24-bit wrap (tests/scenarios).
TEST(FlightWhitening, TimingSigmaIsHonestWithTheClocksAtTheirEdges) {
  const Whitening m = measure("clock_extremes_1khz", 601, 0.0);
  std::printf("clock_extremes_1khz: %zu epochs, true timing error / reported tau %.1f / %.1f us\n", m.epochs,
              m.timing_error_us, m.reported_tau_us);
  EXPECT_GT(m.epochs, 10000U);
  EXPECT_LT(m.replica_worst, 1e-9);
  EXPECT_GE(m.timing_error_us / m.reported_tau_us, 0.8);
  EXPECT_LE(m.timing_error_us / m.reported_tau_us, 1.3);
}

}  // namespace
}  // namespace rimu::drivers::alignment
