// How arrivals spread above their lower envelope on real buses (shared/real-data/candump,
// recorded by others on real cars). A periodic identifier is a node without timestamps: its
// sender's clock sends every P, so arrival i belongs to send instant i P on that clock, and
// NodeClock fits it as it fits a node (node time = i P). Printed per identifier: the spread
// of the arrivals above the fitted envelope (quantiles), and the latency scale NodeClock learns
// from the 0.25 s bins' minima two ways: the censored maximum likelihood it uses
// (node_clock.cpp, latency_scale_ns) over the plain mean of (n + 1) x minimum it used before.
// 1: the density is flat from the floor up to where the minima lie, as the plain mean assumes;
// above 1: it grows away from the floor, as when a node's frames queue behind its own late
// ones (1 kHz) or behind other identifiers' (a bus), and the plain mean learnt too small a
// scale, so too small a tau. docs/alignment.md, "On a real bus", quotes the table. Asserted:
// the envelope model holds (almost no arrival lies below the fitted line by more than a few
// reported sigmas).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "drivers/alignment/node_clock.hpp"
#include "replay/candump/candump_reader.hpp"

namespace rimu::drivers::alignment {
namespace {

struct Arrivals {
  std::vector<std::int64_t> time_ns;
};

std::map<std::uint32_t, Arrivals> read_by_identifier(const std::string& path) {
  replay::CandumpReader reader(path);
  std::map<std::uint32_t, Arrivals> by_id;
  replay::CandumpRecord r;
  while (reader.next(r)) {
    if (r.frame.error || r.frame.remote) continue;
    by_id[r.frame.id].time_ns.push_back(r.time_ns);
  }
  return by_id;
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

// Send indices from arrival times: the median interval is the period, refined over the log so
// the fitted slope starts near zero; a gap of k periods is k - 1 frames lost.
std::vector<double> send_indices(const std::vector<std::int64_t>& t, double& period_ns) {
  std::vector<double> dt;
  for (std::size_t i = 1; i < t.size(); ++i) dt.push_back(static_cast<double>(t[i] - t[i - 1]));
  period_ns = percentile(dt, 0.5);
  std::vector<double> index(t.size(), 0.0);
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t i = 1; i < t.size(); ++i)
      index[i] = index[i - 1] + std::max(1.0, std::round(static_cast<double>(t[i] - t[i - 1]) / period_ns));
    period_ns = static_cast<double>(t.back() - t.front()) / index.back();
  }
  return index;
}

struct Spread {
  double period_ms = 0.0;
  std::size_t frames = 0;
  double p10_us = 0.0, p50_us = 0.0, p90_us = 0.0, p99_us = 0.0;
  double scale_ratio = 0.0;  // censored scale over the plain mean, from the bins' minima
  double tau_us = 0.0;       // the clock's reported sigma at the last arrival
  double below_share = 0.0;  // arrivals more than 3 tau + 20 us below the fitted line
};

// NodeClock's two ways of learning the scale from the bins' minima above its fit (the window's
// last 128 bins), as node_clock.cpp computes them.
template <typename NodeTime>
double censored_over_plain_scale(const NodeClock& clock, double period_ns, std::size_t n, NodeTime node_time_us,
                                 const std::vector<std::int64_t>& t) {
  const NodeClockConfig config;
  std::map<std::int64_t, std::pair<double, double>> bins;  // index -> (lowest excess, count)
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t x = node_time_us(i);
    const double e = std::max(0.0, static_cast<double>(t[i] - clock.host_time_ns(x) - config.min_receive_latency_ns));
    auto [it, fresh] = bins.try_emplace(x / config.bin_us, e, 0.0);
    it->second.first = std::min(it->second.first, e);
    it->second.second += 1.0;
  }
  std::vector<std::pair<double, double>> minima;
  for (const auto& [index, bin] : bins) minima.push_back(bin);
  minima.erase(minima.begin(), minima.end() - std::min<std::ptrdiff_t>(config.window_bins, std::ssize(minima)));
  double plain = 0.0;
  for (const auto& [e, count] : minima) plain += (count + 1.0) * e;
  plain /= static_cast<double>(minima.size());
  std::vector<double> sorted;
  for (const auto& m : minima) sorted.push_back(m.first);
  std::sort(sorted.begin(), sorted.end());
  const double cap = std::max(period_ns / 16.0, sorted[std::min<std::size_t>(4, sorted.size()) - 1]);
  double exposure = 0.0, below = 0.0;
  for (const auto& [e, count] : minima) {
    exposure += (count + 1.0) * std::min(e, cap);
    below += e <= cap ? 1.0 : 0.0;
  }
  return exposure / below / plain;
}

Spread measure(const std::vector<std::int64_t>& t) {
  Spread s;
  double period_ns = 0.0;
  const std::vector<double> index = send_indices(t, period_ns);
  NodeClock clock;
  const auto node_time_us = [&](std::size_t i) { return std::llround(index[i] * period_ns * 1e-3); };
  for (std::size_t i = 0; i < t.size(); ++i) clock.observe(node_time_us(i), t[i]);
  // The final fit covers the last window (32 s); measure the arrivals within it.
  std::vector<double> excess_us;
  const NodeClockConfig config;
  const std::int64_t window_us = config.bin_us * config.window_bins;
  const std::int64_t newest = node_time_us(t.size() - 1);
  s.tau_us = clock.timing_sigma_ns(newest) * 1e-3;
  std::size_t below = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (node_time_us(i) < newest - window_us) continue;
    const double e_us =
        static_cast<double>(t[i] - clock.host_time_ns(node_time_us(i)) - config.min_receive_latency_ns) * 1e-3;
    excess_us.push_back(e_us);
    if (e_us < -3.0 * clock.timing_sigma_ns(node_time_us(i)) * 1e-3 - 20.0) ++below;
  }
  s.period_ms = period_ns * 1e-6;
  s.frames = excess_us.size();
  s.p10_us = percentile(excess_us, 0.10);
  s.p50_us = percentile(excess_us, 0.50);
  s.p90_us = percentile(excess_us, 0.90);
  s.p99_us = percentile(excess_us, 0.99);
  s.scale_ratio = censored_over_plain_scale(clock, period_ns, t.size(), node_time_us, t);
  s.below_share = static_cast<double>(below) / static_cast<double>(excess_us.size());
  return s;
}

TEST(RealBusArrivals, SpreadAboveTheEnvelopeOfPeriodicIdentifiers) {
  // The one real vehicle bus among the logs long enough for the clock's window (README: 45 s;
  // the civic and evox logs are real but hold no identifier at 25 Hz or more for 20 s, the
  // others are simulators' or writers' samples).
  const char* logs[] = {"eldominio_ralliart_wentuptothirdsmalldrive.log"};
  std::printf(
      "| log | id | period (ms) | arrivals in the last window | excess p10 / p50 / p90 / p99 (us) | scale: censored / "
      "plain | tau at the end (us) |\n|---|---|---|---|---|---|---|\n");
  std::size_t measured = 0;
  for (const char* log : logs) {
    const auto by_id = read_by_identifier(std::string(RIMU_REAL_DATA_DIR) + "/candump/" + log);
    for (const auto& [id, arrivals] : by_id) {
      // Periodic and fast enough to fill the window's bins: at least 25 Hz for 20 s.
      if (arrivals.time_ns.size() < 500) continue;
      const double span_s = static_cast<double>(arrivals.time_ns.back() - arrivals.time_ns.front()) * 1e-9;
      if (span_s < 20.0 || static_cast<double>(arrivals.time_ns.size()) / span_s < 25.0) continue;
      const Spread s = measure(arrivals.time_ns);
      std::printf("| %s | 0x%03X | %.2f | %zu | %.0f / %.0f / %.0f / %.0f | %.2f | %.1f |\n", log, id, s.period_ms,
                  s.frames, s.p10_us, s.p50_us, s.p90_us, s.p99_us, s.scale_ratio, s.tau_us);
      ++measured;
      EXPECT_LT(s.below_share, 0.01) << log << " id " << id;
    }
  }
  EXPECT_GE(measured, 10U);
}

}  // namespace
}  // namespace rimu::drivers::alignment
