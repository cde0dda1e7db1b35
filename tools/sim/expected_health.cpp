#include "tools/sim/expected_health.hpp"

#include <algorithm>
#include <cstdio>

#include "drivers/node_sample.hpp"

namespace rimu::sim {
namespace {

// EPSA isolates one fault with 5 sensors in use and two with 6 (fdi FdiCapability).
constexpr int kSensorsToIsolateOne = 5;
constexpr int kSensorsToIsolateTwo = 6;

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f s", s);
  return buf;
}

}  // namespace

std::string_view to_string(ExpectedState s) {
  switch (s) {
    case ExpectedState::ok: return "ok";
    case ExpectedState::faulty: return "faulty";
    case ExpectedState::stale: return "stale";
    case ExpectedState::invalid: return "invalid";
  }
  return "unknown";
}

std::string_view to_string(ExpectedReason r) {
  switch (r) {
    case ExpectedReason::none: return "none";
    case ExpectedReason::parity: return "parity";
    case ExpectedReason::flat_line: return "flat_line";
    case ExpectedReason::no_data: return "no_data";
    case ExpectedReason::no_measurement: return "no_measurement";
    case ExpectedReason::node_self_test_failed: return "node_self_test_failed";
    case ExpectedReason::node_saturated: return "node_saturated";
    case ExpectedReason::node_over_temperature: return "node_over_temperature";
  }
  return "unknown";
}

ExpectedHealth::ExpectedHealth(int node_count, const TruthCriteria& criteria)
    : criteria_(criteria), nodes_(static_cast<std::size_t>(node_count)) {}

void ExpectedHealth::latch(NodeTrack& n, double t_s, ExpectedReason reason) {
  n.latched = true;
  n.result.state = ExpectedState::faulty;
  n.result.reason = reason;
  n.result.detectable_by_s = t_s;
}

bool ExpectedHealth::isolable(double t_s, std::string& why) const {
  int usable = 0;
  int deviating = 0;
  for (const NodeTrack& j : nodes_) {
    if (j.latched || !j.last_valid_s || t_s - *j.last_valid_s > criteria_.stale_after_s) continue;
    ++usable;
    if (j.current_deviation_sigmas >= criteria_.marginal_sigmas) ++deviating;
  }
  const bool ok = (deviating <= 1 && usable >= kSensorsToIsolateOne) ||
                  (deviating == 2 && usable >= kSensorsToIsolateTwo);
  if (!ok) {
    why = "at " + seconds_text(t_s) + " " + std::to_string(deviating) + " of the " + std::to_string(usable) +
          " usable nodes deviated: not isolable";
  }
  return ok;
}

void ExpectedHealth::observe(int node_index, const SampleObservation& o) {
  NodeTrack& n = nodes_[static_cast<std::size_t>(node_index)];
  if (o.delivered) {
    n.ever_delivered = true;
    n.last_delivered_ns = o.receive_ns;
    n.last_delivered_has_value = o.has_value;
    n.last_delivered_status = o.status;
  }
  if (n.latched) return;  // faulty is latched: nothing later changes it

  const bool valid = o.transmitted && o.has_value && o.status == 0;
  if (!valid) {
    // Silent or flagged: the daemon excludes the node, so evidence against it starts over.
    n.run_start_s.reset();
    n.flat_run = 0;
    n.has_valid_raw = false;
    n.current_deviation_sigmas = 0.0;
    return;
  }
  n.current_deviation_sigmas = o.deviation_sigmas;
  if (!o.delivered) return;  // lost on the bus: a missing epoch, not a reason to forget

  n.last_valid_s = o.time_s;
  n.result.max_deviation_sigmas = std::max(n.result.max_deviation_sigmas, o.deviation_sigmas);
  n.flat_run = (n.has_valid_raw && o.raw == n.last_valid_raw) ? n.flat_run + 1 : 1;
  n.last_valid_raw = o.raw;
  n.has_valid_raw = true;
  n.result.longest_flat_run = std::max(n.result.longest_flat_run, n.flat_run);
  // Twice the check's length: a correct engine has certainly fired by then, even if the
  // alignment missed a few epochs.
  if (n.flat_run >= 2 * static_cast<std::uint64_t>(criteria_.flat_line_epochs)) {
    latch(n, o.time_s, ExpectedReason::flat_line);
    return;
  }
  if (o.deviation_sigmas >= criteria_.detectable_sigmas) {
    if (!n.run_start_s) n.run_start_s = o.time_s;
    if (o.time_s - *n.run_start_s >= criteria_.min_detect_s) {
      std::string why;
      if (isolable(o.time_s, why)) {
        latch(n, o.time_s, ExpectedReason::parity);
      } else if (n.isolation_note.empty()) {
        n.isolation_note = why;
      }
    }
  } else {
    n.run_start_s.reset();
  }
}

void ExpectedHealth::finish(std::int64_t end_of_log_ns) {
  for (NodeTrack& n : nodes_) {
    NodeExpectation& r = n.result;
    if (n.latched) continue;
    const double silence_s = n.ever_delivered ? static_cast<double>(end_of_log_ns - n.last_delivered_ns) * 1e-9
                                              : static_cast<double>(end_of_log_ns) * 1e-9;
    std::vector<std::string> notes;
    if (silence_s >= criteria_.stale_after_s) {
      r.state = ExpectedState::stale;
      r.reason = ExpectedReason::no_data;
      if (silence_s < 2.0 * criteria_.stale_after_s)
        notes.push_back("silent for only " + seconds_text(silence_s) + " at the end");
    } else {
      if (silence_s >= 0.5 * criteria_.stale_after_s)
        notes.push_back("silent for " + seconds_text(silence_s) + " at the end");
      if (!n.last_delivered_has_value) {
        r.state = ExpectedState::invalid;
        r.reason = ExpectedReason::no_measurement;
      } else if (n.last_delivered_status != 0) {
        const std::uint8_t s = n.last_delivered_status;
        r.state = ExpectedState::invalid;
        r.reason = (s & drivers::kNodeSelfTestFailed) ? ExpectedReason::node_self_test_failed
                   : (s & drivers::kNodeSaturated)    ? ExpectedReason::node_saturated
                                                      : ExpectedReason::node_over_temperature;
      }
    }
    if (r.max_deviation_sigmas >= criteria_.marginal_sigmas) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "deviated by up to %.2f sigma without a detectable run", r.max_deviation_sigmas);
      notes.emplace_back(buf);
    }
    if (r.longest_flat_run >= static_cast<std::uint64_t>(criteria_.flat_line_epochs)) {
      notes.push_back(std::to_string(r.longest_flat_run) + " identical values in a row");
    }
    if (!n.isolation_note.empty()) notes.push_back(n.isolation_note);
    r.marginal = !notes.empty();
    for (const std::string& s : notes) r.note += (r.note.empty() ? "" : "; ") + s;
  }
}

}  // namespace rimu::sim
