#include "daemon/pipeline/setup_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "daemon/config/unit_hints.hpp"
#include "drivers/alignment/saturating_time.hpp"
#include "drivers/transport/sample_codec.hpp"

namespace rimu::daemon {
namespace {

std::string interpolant_name(drivers::alignment::Interpolant interpolant) {
  return interpolant == drivers::alignment::Interpolant::kLinear ? "linear" : "cubic";
}

constexpr std::uint8_t kCounterMask = 0x0F;

std::string hex_id(std::uint32_t id) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%03X", static_cast<unsigned>(id));
  return buf;
}

std::string id_range(std::uint32_t first, std::uint32_t last) {
  return first == last ? hex_id(first) : hex_id(first) + "-" + hex_id(last);
}

// 36000 -> "36,000": counts a person reads at a glance.
std::string grouped(std::uint64_t v) {
  const std::string digits = std::to_string(v);
  std::string out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i != 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}

std::string number(double v, int digits) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

// A rate as one would configure it: whole hertz above 20 Hz.
std::string rate_text(double hz) { return hz >= 20.0 ? std::to_string(std::lround(hz)) : number(hz, 3); }

// [1,2,3,5] -> "nodes 1-3, 5"; [7] -> "node 7".
std::string nodes_text(const std::vector<int>& nodes) {
  std::string out = nodes.size() == 1 ? "node " : "nodes ";
  for (std::size_t i = 0; i < nodes.size();) {
    std::size_t j = i;
    while (j + 1 < nodes.size() && nodes[j + 1] == nodes[j] + 1) ++j;
    if (i != 0) out += ", ";
    out += std::to_string(nodes[i]);
    if (j > i) {
      out += '-';
      out += std::to_string(nodes[j]);
    }
    i = j + 1;
  }
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 != 0 ? v[m] : (v[m - 1] + v[m]) / 2.0;
}

bool same_identity(const SetupWarning& a, const SetupWarning& b) { return a.code == b.code && a.subject == b.subject; }

}  // namespace

const char* to_string(SetupCode code) {
  switch (code) {
    case SetupCode::config_unit: return "config_unit";
    case SetupCode::unknown_node_ids: return "unknown_node_ids";
    case SetupCode::node_not_configured: return "node_not_configured";
    case SetupCode::node_never_heard: return "node_never_heard";
    case SetupCode::sample_rate_mismatch: return "sample_rate_mismatch";
    case SetupCode::parity_too_large: return "parity_too_large";
    case SetupCode::parity_too_small: return "parity_too_small";
  }
  return "unknown";
}

SetupCheck::SetupCheck(const DaemonConfig& config) : config_(config), traffic_(drivers::NodeIdMap::kMaxStandardId + 1) {
  take_noise();
  for (const NodeConfig& n : config_.nodes) {
    if (n.can_id <= drivers::NodeIdMap::kMaxStandardId) node_of_id_[n.can_id] = static_cast<std::uint8_t>(n.id);
    if (n.can_id != config_.can_base_id + static_cast<std::uint32_t>(n.id)) default_ids_ = false;
  }
  take_hints();
  warnings_ = config_hints_;
  if (!warnings_.empty()) ++revision_;
}

void SetupCheck::take_hints() {
  config_hints_.clear();
  for (const UnitHint& h : unit_hints(config_)) {
    config_hints_.push_back(SetupWarning{SetupCode::config_unit, h.key, h.message, h.key, h.suggestion, {}, 0});
  }
}

void SetupCheck::apply_reload(const DaemonConfig& config) {
  config_ = config;
  take_noise();
  take_hints();
}

void SetupCheck::take_noise() {
  const fdi::NoiseModel noise = config_.noise_model();
  const fdi::Geometry geometry = config_.geometry();
  const auto n = static_cast<Eigen::Index>(config_.node_count);
  reference_sigma_mps2_ = noise.reference_sigma_mps2();
  parity_dof_ = config_.node_count - 3;
  whitening_.resize(n);
  parity_fd_.reserve(kMaxParityEpochs);
  fdi::AxisMatrix h = geometry.axes();
  for (Eigen::Index k = 0; k < n; ++k) {
    whitening_(k) = reference_sigma_mps2_ / noise.sigma_mps2(static_cast<int>(k));
    h.row(k) *= whitening_(k);
  }
  try {
    parity_.emplace(h);
  } catch (const std::exception&) {
    parity_.reset();  // the engine refuses such a geometry too (the loader said so)
  }
}

void SetupCheck::observe_frame(const drivers::ReceivedFrame& received) {
  if (first_frame_ns_ == 0) {
    first_frame_ns_ = received.host_time_ns;
    next_check_ns_ = drivers::alignment::saturating_add(received.host_time_ns, kInterval_ns);
  }
  const drivers::CanFrame& f = received.frame;
  if (f.error || f.fd || f.remote || f.extended || f.id > drivers::NodeIdMap::kMaxStandardId ||
      f.length != drivers::kSampleLength) {
    return;
  }
  IdTraffic& t = traffic_[f.id];
  const auto counter = static_cast<std::uint8_t>(f.data[7] & kCounterMask);
  const std::uint32_t time_us = static_cast<std::uint32_t>(f.data[4]) | (static_cast<std::uint32_t>(f.data[5]) << 8U) |
                                (static_cast<std::uint32_t>(f.data[6]) << 16U);
  const bool follows = t.frames != 0 && counter == ((t.last_counter + 1) & kCounterMask) &&
                       (f.data[7] & drivers::kStatusReservedBit) == 0;
  if (follows) {
    ++t.in_sequence;
    const std::uint32_t dt = (time_us - t.last_time_us) % drivers::kNodeTimeModulus_us;
    if (dt > 0 && dt < 1'000'000) {
      ++t.timed_pairs;
      t.timed_us += dt;
    }
  }
  ++t.frames;
  t.last_counter = counter;
  t.last_time_us = time_us;
}

void SetupCheck::observe_readings(std::span<const fdi::SensorReading> readings, std::int64_t time_ns) {
  const auto n = static_cast<std::size_t>(config_.node_count);
  if (parity_closed_ || !parity_ || readings.size() != n) return;
  fdi::SensorVector m(static_cast<Eigen::Index>(n));
  for (std::size_t k = 0; k < n; ++k) {
    if (readings[k].status != fdi::ReadingStatus::fresh || !std::isfinite(readings[k].value_mps2)) return;
    const auto i = static_cast<Eigen::Index>(k);
    m(i) = whitening_(i) * readings[k].value_mps2;
  }
  const double fd = fdi::ParityMatrix::fault_detection(parity_->parity(m));
  if (parity_fd_.empty()) parity_first_ns_ = time_ns;
  parity_fd_.push_back(fd / (reference_sigma_mps2_ * reference_sigma_mps2_));  // within the reserved capacity
  const bool full = parity_fd_.size() >= kMinParityEpochs && time_ns - parity_first_ns_ >= kParityWindow_ns;
  if (full || parity_fd_.size() == kMaxParityEpochs) close_parity_window();
}

void SetupCheck::close_parity_window() {
  parity_closed_ = true;
  const auto middle = parity_fd_.begin() + static_cast<std::ptrdiff_t>(parity_fd_.size() / 2);
  std::nth_element(parity_fd_.begin(), middle, parity_fd_.end());
  // Wilson-Hilferty: chi-square(d)'s median is d (1 - 2/(9d))^3 within 0.3 % for d >= 1.
  const double d = parity_dof_;
  const double chi2_median = d * std::pow(1.0 - 2.0 / (9.0 * d), 3.0);
  parity_median_ratio_ = *middle / chi2_median;
}

bool SetupCheck::looks_like_node(std::uint32_t can_id) const {
  const IdTraffic& t = traffic_.at(can_id);
  return t.frames >= kMinFrames &&
         static_cast<double>(t.in_sequence) >= kMinInSequence * static_cast<double>(t.frames - 1);
}

std::optional<double> SetupCheck::measured_rate_hz(std::uint32_t can_id) const {
  const IdTraffic& t = traffic_.at(can_id);
  if (t.timed_pairs < kMinTimedPairs || t.timed_us == 0) return std::nullopt;
  return static_cast<double>(t.timed_pairs) / (static_cast<double>(t.timed_us) * 1e-6);
}

std::optional<double> SetupCheck::parity_median_ratio() const {
  if (!parity_closed_) return std::nullopt;
  return parity_median_ratio_;
}

std::optional<double> SetupCheck::sigma_ratio_squared() const {
  const std::optional<double> r = parity_median_ratio();
  if (!r) return std::nullopt;
  return *r / interpolation_variance_factor(config_.aligner_config().interpolant);
}

SetupWarning SetupCheck::node_block_warning(std::uint32_t first, std::uint32_t last) const {
  std::uint64_t frames = 0;
  std::vector<double> rates;
  for (std::uint32_t id = first; id <= last; ++id) {
    frames += traffic_[id].frames;
    if (const std::optional<double> r = measured_rate_hz(id)) rates.push_back(*r);
  }
  const int count = static_cast<int>(last - first + 1);
  const std::string seen = grouped(frames) + " frames on " + id_range(first, last) + " look like " +
                           (count == 1 ? std::string("a sensor node's") : std::to_string(count) + " sensor nodes");
  SetupWarning w;
  w.subject = id_range(first, last);
  const int n = config_.node_count;
  const std::uint32_t top = config_.can_base_id + static_cast<std::uint32_t>(n);
  if (default_ids_ && first == top + 1 && n + count <= fdi::kMaxSensors) {
    w.code = SetupCode::node_not_configured;
    w.key = "imu.node_count";
    w.suggestion = std::to_string(n + count);
    for (int k = n + 1; k <= n + count; ++k) w.nodes.push_back(k);
    w.message = seen + ", right after the " + std::to_string(n) + " configured nodes (" +
                id_range(config_.can_base_id + 1, top) + "): set [imu] node_count = " + w.suggestion + "?";
    return w;
  }
  w.code = SetupCode::unknown_node_ids;
  if (count < drivers::NodeIdMap::kMinNodes || first == 0) {
    w.key = "node.can_id";
    w.message = seen + ", but no configured node has " + (count == 1 ? "that CAN ID" : "those CAN IDs") +
                ": a [[node]] can_id?";
    return w;
  }
  w.key = "can.base_id";
  w.suggestion = hex_id(first - 1);
  w.message = seen + " (node k at base + k): set [can] base_id = " + w.suggestion;
  if (count != n) w.message += " and [imu] node_count = " + std::to_string(count);
  if (!rates.empty()) {
    const double r = median(rates);
    if (std::abs(r / config_.sample_rate_hz - 1.0) > kRateTolerance) {
      w.message += " and [imu] sample_rate_hz = " + rate_text(r) + " (they send at " + rate_text(r) + " Hz)";
    }
  }
  w.message += "?";
  return w;
}

void SetupCheck::judge_unknown_ids(std::vector<SetupWarning>& out) const {
  for (std::uint32_t id = 0; id <= drivers::NodeIdMap::kMaxStandardId; ++id) {
    if (is_configured(id) || !looks_like_node(id)) continue;
    std::uint32_t last = id;
    while (last < drivers::NodeIdMap::kMaxStandardId && !is_configured(last + 1) && looks_like_node(last + 1)) ++last;
    out.push_back(node_block_warning(id, last));
    id = last;
  }
}

void SetupCheck::judge_rates(std::vector<SetupWarning>& out) const {
  std::vector<double> rates;
  std::vector<int> off;
  std::uint64_t frames = 0;
  for (const NodeConfig& n : config_.nodes) {
    const std::optional<double> r = measured_rate_hz(n.can_id);
    if (!r) continue;
    rates.push_back(*r);
    if (std::abs(*r / config_.sample_rate_hz - 1.0) > kRateTolerance) {
      off.push_back(n.id);
      frames += traffic_[n.can_id].frames;
    }
  }
  if (off.empty()) return;
  const double typical = median(rates);
  SetupWarning w;
  w.code = SetupCode::sample_rate_mismatch;
  w.subject = "imu.sample_rate_hz";
  w.key = "imu.sample_rate_hz";
  w.nodes = off;
  const bool all = off.size() == rates.size();
  w.suggestion = all ? rate_text(typical) : "";
  w.message = nodes_text(off) + (off.size() == 1 ? " sends" : " send") + " at " +
              (all ? rate_text(typical) : "other rates than the rest") + " Hz (measured from " + grouped(frames) +
              " frames' own timestamps), [imu] sample_rate_hz is " + rate_text(config_.sample_rate_hz) +
              (all ? ": set [imu] sample_rate_hz = " + w.suggestion + "?" : ": check those nodes' rate setting");
  out.push_back(std::move(w));
}

void SetupCheck::judge_silent_nodes(std::int64_t now_ns, std::vector<SetupWarning>& out) const {
  if (now_ns - first_frame_ns_ < kGrace_ns) return;
  std::vector<int> silent;
  for (const NodeConfig& n : config_.nodes) {
    if (traffic_[n.can_id].frames == 0) silent.push_back(n.id);
  }
  if (silent.empty()) return;
  const int n = config_.node_count;
  const auto count = static_cast<int>(silent.size());
  SetupWarning w;
  w.code = SetupCode::node_never_heard;
  w.subject = "nodes";
  w.nodes = silent;
  const std::string grace = std::to_string(kGrace_ns / 1'000'000'000) + " s";
  if (count == n) {
    w.message = "none of the " + std::to_string(n) + " configured nodes (" +
                (default_ids_ ? id_range(config_.can_base_id + 1, config_.can_base_id + static_cast<std::uint32_t>(n))
                              : std::string("their [[node]] can_id")) +
                ") has sent a sample frame in " + grace + " of bus traffic: check [can] base_id and the bus";
    out.push_back(std::move(w));
    return;
  }
  std::string which = nodes_text(silent) + " (";
  for (std::size_t i = 0; i < silent.size(); ++i) {
    which += (i != 0 ? ", " : "") + hex_id(config_.nodes[static_cast<std::size_t>(silent[i] - 1)].can_id);
  }
  which += ")";
  const bool last_ones = silent.front() == n - count + 1 && silent.back() == n;
  if (last_ones && n - count >= drivers::NodeIdMap::kMinNodes) {
    w.key = "imu.node_count";
    w.suggestion = std::to_string(n - count);
    w.message = which + " sent nothing in " + grace + " while nodes 1-" + w.suggestion + " did: if the IMU has " +
                w.suggestion + " nodes, set [imu] node_count = " + w.suggestion + "?";
  } else {
    w.message = which + " sent nothing in " + grace +
                " while the other nodes did: check its power, wiring and CAN ID ([[node]] can_id)";
  }
  out.push_back(std::move(w));
}

void SetupCheck::judge_parity(std::vector<SetupWarning>& out) const {
  if (!parity_closed_) return;
  const double ratio = *sigma_ratio_squared();
  const bool large = ratio > kParityTooLarge;
  if (!large && ratio >= kParityTooSmall) return;
  SetupWarning w;
  w.code = large ? SetupCode::parity_too_large : SetupCode::parity_too_small;
  w.subject = "noise";
  w.key = "noise.sigma_mps2";
  const double scale = std::sqrt(ratio);
  const bool uniform = std::all_of(config_.nodes.begin(), config_.nodes.end(),
                                   [&](const NodeConfig& n) { return n.sigma_mps2 == config_.sigma_mps2; });
  const std::string measured = number(config_.sigma_mps2 * scale, 2);
  w.suggestion = uniform ? measured : "";
  w.message = "the parity of the first " + grouped(parity_fd_.size()) + " epochs is " + number(ratio, 3) +
              " times what the configured sigma gives (median of chi-square(" + std::to_string(parity_dof_) + "), " +
              interpolant_name(config_.aligner_config().interpolant) + " interpolation): " +
              (large ? "if the nodes are healthy and the geometry right" : "unless the nodes are quieter than that") +
              ", their noise is about " +
              (uniform ? measured + " m/s^2, not " + number(config_.sigma_mps2, 3) +
                             ": set [noise] sigma_mps2 = " + measured + "?"
                       : number(scale, 2) + " times the configured sigmas: scale each sigma_mps2 by it?");
  if (!large) w.message += " (a sigma that large hides faults of several times the real noise)";
  out.push_back(std::move(w));
}

std::size_t SetupCheck::evaluate(std::int64_t now_ns) {
  next_check_ns_ = drivers::alignment::saturating_add(now_ns, kInterval_ns);
  std::vector<SetupWarning> fresh = config_hints_;
  if (first_frame_ns_ != 0 && now_ns - first_frame_ns_ >= kSettle_ns) {
    judge_unknown_ids(fresh);
    judge_rates(fresh);
  }
  if (first_frame_ns_ != 0) judge_silent_nodes(now_ns, fresh);
  // The parity says "sigma" only when the nodes, their IDs and rate are right: a wrong node
  // count or geometry shows as large parity too, and its own warning is the one to act on.
  if (fresh.size() == config_hints_.size()) judge_parity(fresh);

  // Known ones first, in their order, keeping when they were raised; then the new ones.
  std::vector<SetupWarning> next;
  for (const SetupWarning& old : warnings_) {
    const auto it =
        std::find_if(fresh.begin(), fresh.end(), [&](const SetupWarning& w) { return same_identity(w, old); });
    if (it == fresh.end()) continue;
    it->since_ns = old.since_ns;
    next.push_back(std::move(*it));
    fresh.erase(it);
  }
  const std::size_t kept = next.size();
  for (SetupWarning& w : fresh) {
    w.since_ns = now_ns;
    next.push_back(std::move(w));
  }
  const std::size_t raised = next.size() - kept;
  if (raised != 0 || kept != warnings_.size()) ++revision_;
  warnings_ = std::move(next);
  return raised;
}

}  // namespace rimu::daemon
