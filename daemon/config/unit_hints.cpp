#include "daemon/config/unit_hints.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace rimu::daemon {
namespace {

// A sigma of 0.1 g per sample is ten times a poor MEMS part's; below 1e-4 m/s^2 (10 ug) is
// better than navigation-grade parts at these rates.
constexpr double kStandardGravity_mps2 = 9.80665;
constexpr double kMaxPlausibleSigma_mps2 = 0.1 * kStandardGravity_mps2;
constexpr double kMinPlausibleSigma_mps2 = 1e-4;
constexpr double kMinPlausibleRate_hz = 10.0;

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

void check_budget(const DaemonConfig& c, std::vector<UnitHint>& out) {
  const double period_us = 1e6 / c.sample_rate_hz;
  if (static_cast<double>(c.latency_budget_us) >= period_us) return;
  const std::string ms_meant = std::to_string(c.latency_budget_us * 1000);
  out.push_back(UnitHint{
      "alignment.latency_budget_us",
      "alignment.latency_budget_us = " + std::to_string(c.latency_budget_us) + " is under one sample period (" +
          number(period_us) + " us at " + number(c.sample_rate_hz) +
          " Hz): most epochs will go out before their nodes' next sample and count them missing; the key is in "
          "microseconds: if " +
          std::to_string(c.latency_budget_us) + " was meant in ms, set " + ms_meant,
      ms_meant});
}

void check_sigma(const std::string& key, const std::string& label, double sigma, std::vector<UnitHint>& out) {
  if (sigma >= kMaxPlausibleSigma_mps2) {
    const double from_mg = sigma * 1e-3 * kStandardGravity_mps2;
    out.push_back(UnitHint{key,
                           label + " = " + number(sigma) + " m/s^2 is " + number(sigma / kStandardGravity_mps2) +
                               " g of white noise per sample, far more than any MEMS accelerometer's; if it was meant "
                               "in mg, set " +
                               number(from_mg),
                           number(from_mg)});
  } else if (sigma < kMinPlausibleSigma_mps2) {
    const double from_g = sigma * kStandardGravity_mps2;
    out.push_back(UnitHint{key,
                           label + " = " + number(sigma) +
                               " m/s^2 is below what a MEMS accelerometer reaches (parity will flag healthy nodes); "
                               "if it was meant in g, set " +
                               number(from_g),
                           number(from_g)});
  }
}

void check_rate(const DaemonConfig& c, std::vector<UnitHint>& out) {
  if (c.sample_rate_hz >= kMinPlausibleRate_hz) return;
  const double from_khz = std::min(c.sample_rate_hz * 1000.0, drivers::alignment::kMaxSampleRate_hz);
  out.push_back(UnitHint{"imu.sample_rate_hz",
                         "imu.sample_rate_hz = " + number(c.sample_rate_hz) +
                             " Hz is slower than any sensor node samples (protocol.md: 100 Hz by default, up to 1 "
                             "kHz); if it was meant in kHz, set " +
                             number(from_khz),
                         number(from_khz)});
}

}  // namespace

std::vector<UnitHint> unit_hints(const DaemonConfig& config) {
  std::vector<UnitHint> out;
  check_rate(config, out);
  check_budget(config, out);
  check_sigma("noise.sigma_mps2", "noise.sigma_mps2", config.sigma_mps2, out);
  for (const NodeConfig& n : config.nodes) {
    if (n.sigma_mps2 != config.sigma_mps2) {
      check_sigma("node.sigma_mps2", "node " + std::to_string(n.id) + "'s sigma_mps2", n.sigma_mps2, out);
    }
  }
  return out;
}

}  // namespace rimu::daemon
