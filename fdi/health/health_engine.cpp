#include "fdi/health/health_engine.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#include "fdi/configuration_error.hpp"
#include "fdi/health/sequential_detector.hpp"
#include "fdi/symmetric3.hpp"

namespace rimu::fdi {
namespace {

constexpr int kMaxPersistenceWindow = 64;
// A latched sensor's reported fault magnitude is an inverse-variance weighted mean of its
// residuals against the healthy sensors' estimate, older epochs forgotten by this factor per
// epoch (about 10 epochs' memory): one residual is as noisy as one sample, and a fault may
// still change (a ramp, a stuck value under motion).
constexpr double kFaultEstimateForgetting = 0.9;
// The alignment's uncertainty dominates a sensor's variance above this share of it ("dynamics"),
// and stops dominating below the lower share (hysteresis, so the reason does not flap).
constexpr double kDynamicsEnterShare = 0.5;
constexpr double kDynamicsLeaveShare = 0.2;
// An isolation on a window the alignment's uncertainty dominated is confirmed over this much
// time before it latches: there the alignment's errors are correlated over epochs, and on the
// real flights such an artefact looked like a 2-3 sigma fault for up to half a second
// (docs/fdi.md section 8); a sensor fault is still there after it.
constexpr std::int64_t kDynamicConfirmationNs = 400'000'000;
// Weak evidence while the vehicle moves waits longer: an isolated magnitude under this many of
// the sensor's own sigmas. On the real flights the vibration the nodes alias (content near their
// sampling rate, which no node's own samples show, so its alignment sigma stays small) made a
// healthy sensor look 2-5 sigma biased for more than half a second, on windows the alignment did
// not weigh; issue 14's 8 sigma faults must latch within 1 s and 5 sigma ones within 2 s.
constexpr double kStrongFaultSigmas = 6.0;
constexpr std::int64_t kWeakConfirmationNs = 1'000'000'000;
// The vehicle moves while some sensor's alignment uncertainty is at least this share of its
// variance (a >= sigma / 7; at rest the aligner reports 0), and for this long after.
constexpr double kMotionShare = 0.02;
constexpr std::int64_t kRecentMotionNs = 1'000'000'000;
// Online noise scale: slow EWMA of healthy parity energy, bounded so a fault that hides in the
// noise cannot talk the detector into ignoring it.
constexpr double kNoiseScaleSmoothing = 1e-3;
constexpr double kNoiseScaleMin = 0.25;
constexpr double kNoiseScaleMax = 4.0;

FdiCapability capability_for(int in_use) {
  if (in_use >= 6) return FdiCapability::single_and_double;
  if (in_use == 5) return FdiCapability::single_only;
  if (in_use == 4) return FdiCapability::detection_only;
  return FdiCapability::none;
}

// `settling` only where the settling sensors are all that keeps the capability down: a start
// or a node's reboot is not a loss of redundancy.
FdiCapability capability_for(int in_use, int settling) {
  const FdiCapability now = capability_for(in_use);
  return settling > 0 && capability_for(in_use + settling) != now ? FdiCapability::settling : now;
}

// Belief in a decision from its log-likelihood margin over the next explanation: the odds are
// exp(margin / 2), so the belief is 1 - exp(-margin / 2) (the sequential detector's own form).
double belief_from_margin(double margin) { return std::isinf(margin) ? 1.0 : 1.0 - std::exp(-0.5 * margin); }

// How likely healthy data is to name a sensor in k of the last n epochs, each naming at most
// at the core's false-alarm probability: C(n, k) p^k bounds it, and the belief is the rest.
double persistence_belief(int k, int n, double false_alarm_probability) {
  double ways = 1.0;
  for (int i = 0; i < k; ++i) ways = ways * (n - i) / (i + 1);
  return std::clamp(1.0 - ways * std::pow(false_alarm_probability, k), 0.0, 1.0);
}

IsolationClass isolation_class(DetectorKind detector, FaultClass kind) {
  if (detector == DetectorKind::sequential)
    return kind == FaultClass::fault2 ? IsolationClass::sequential_pair : IsolationClass::sequential_single;
  if (kind == FaultClass::fault2) return IsolationClass::fault2;
  if (kind == FaultClass::fault3) return IsolationClass::fault3;
  return IsolationClass::fault1;
}

HealthReason invalid_reason(std::uint8_t flags) {
  if (flags & kReadingNoMeasurement) return HealthReason::no_measurement;
  if (flags & kReadingSelfTestFailed) return HealthReason::node_self_test_failed;
  if (flags & kReadingSaturated) return HealthReason::node_saturated;
  if (flags & kReadingOverTemperature) return HealthReason::node_over_temperature;
  return HealthReason::no_measurement;
}

EpsaSettings core_settings(const HealthEngineSettings& s) {
  EpsaSettings core = s.epsa;
  // The sequential detector needs the core's residuals and FD of all sensors, not its groups
  // or its DSD.
  core.method = parity_method_of(s.detector);
  core.group_statistics = s.detector != DetectorKind::sequential;
  return core;
}

void validate(const HealthEngineSettings& s) {
  if (s.persistence_n < 1 || s.persistence_n > kMaxPersistenceWindow) {
    throw ConfigurationError(Setting::persistence_n,
                             "health engine: persistence n = " + std::to_string(s.persistence_n) + " is outside 1.." +
                                 std::to_string(kMaxPersistenceWindow));
  }
  if (s.persistence_k < 1 || s.persistence_k > s.persistence_n) {
    throw ConfigurationError(Setting::persistence_k,
                             "health engine: persistence k = " + std::to_string(s.persistence_k) +
                                 " must be in 1..n (n = " + std::to_string(s.persistence_n) + ")");
  }
  if (!std::isfinite(s.bias_limit_mps2) || s.bias_limit_mps2 <= 0.0) {
    throw ConfigurationError(
        Setting::bias_limit_mps2,
        "health engine: bias limit " + std::to_string(s.bias_limit_mps2) + " m/s^2 must be positive");
  }
  if (s.flat_line_epochs < 0 || s.flat_line_epochs == 1) {
    throw ConfigurationError(Setting::flat_line_epochs,
                             "health engine: flat-line epochs = " + std::to_string(s.flat_line_epochs) +
                                 " (0 disables; otherwise at least 2)");
  }
}

}  // namespace

struct HealthEngine::State {
  State(const Geometry& geometry, const NoiseModel& noise, const HealthEngineSettings& s)
      : n(geometry.sensor_count()),
        settings(s),
        core(geometry, noise, core_settings(s)),
        sequential(geometry, noise, s.sequential),
        bias(geometry.sensor_count(), s.bias_time_constant_epochs) {
    validate(s);
    for (int k = 0; k < n; ++k) {
      axes[static_cast<std::size_t>(k)] = geometry.axis(k);
      whitening[static_cast<std::size_t>(k)] = noise.whitening(k);
      weight[static_cast<std::size_t>(k)] = noise.whitening(k) * noise.whitening(k);
    }
    reference_variance = noise.reference_sigma_mps2() * noise.reference_sigma_mps2();
    for (int k = 0; k < n; ++k) sigma[static_cast<std::size_t>(k)] = noise.sigma_mps2(k);
    status.detector = s.detector;
    status.sensor_count = n;
  }

  // estimate_sigma > 0: the detector's own estimate from its window, the prior of the tracking
  // that follows; 0: none (the tracking starts from this epoch's residual). `confidence` is the
  // belief of the isolating decision; it stays with the latch.
  void latch(int k, HealthReason reason, double estimate, double estimate_sigma, std::int64_t onset_ns,
             double confidence, std::int64_t time_ns) {
    const auto i = static_cast<std::size_t>(k);
    SensorHealth& h = status.sensors[i];
    h.state = SensorState::faulty;
    h.reason = reason;
    h.since_ns = time_ns;
    h.onset_ns = onset_ns;
    h.fault_estimate_mps2 = estimate;
    h.fault_sigma_mps2 = estimate_sigma;
    fault_track[i] = {};
    if (estimate_sigma > 0.0) {
      const double information = 1.0 / (estimate_sigma * estimate_sigma);
      fault_track[i] = {estimate * information, information, information};
      epoch.primed = epoch.primed.with(k);
    }
    h.confidence = confidence;
    ++h.isolations;
    ++status.isolations_total;
    status.isolated_this_epoch = status.isolated_this_epoch.with(k);
  }

  void enter(SensorHealth& h, SensorState state, HealthReason reason, std::int64_t time_ns) {
    if (h.state != state || h.reason != reason) {
      h.state = state;
      h.reason = reason;
      h.since_ns = time_ns;
    }
  }

  SensorSet persistent(SensorSet named, SensorSet in_use) {
    if (in_use != persistence_set) {
      persistence_set = in_use;
      persistence_filled = 0;
    }
    persistence_ring[static_cast<std::size_t>(persistence_head)] = named;
    persistence_head = (persistence_head + 1) % settings.persistence_n;
    persistence_filled = std::min(persistence_filled + 1, settings.persistence_n);
    SensorSet confirmed;
    suspects = {};
    for (int k : in_use) {
      int count = 0;
      for (int e = 0; e < persistence_filled; ++e) count += persistence_ring[static_cast<std::size_t>(e)].contains(k);
      persistence_count[static_cast<std::size_t>(k)] = count;
      if (count >= settings.persistence_k) {
        confirmed = confirmed.with(k);
      } else if (count > 0) {
        suspects = suspects.with(k);
      }
    }
    return confirmed;
  }

  // The weighted Gram matrix of `sensors`' axes, inverted; false when they do not span 3-D.
  bool invert_gram(SensorSet sensors, Symmetric3& inverse) const { return invert_gram(sensors, weight, inverse); }
  bool invert_gram(SensorSet sensors, const std::array<double, kMaxSensors>& by, Symmetric3& inverse) const {
    // The six distinct sums as scalars: Eigen's 3x3 outer products stored halves and reloaded
    // them whole (a store-forwarding stall per sensor, most of this function's time).
    double xx = 0.0, xy = 0.0, xz = 0.0, yy = 0.0, yz = 0.0, zz = 0.0;
    for (int k : sensors) {
      const auto i = static_cast<std::size_t>(k);
      const Eigen::Vector3d& h = axes[i];
      const double wx = by[i] * h.x(), wy = by[i] * h.y(), wz = by[i] * h.z();
      xx += wx * h.x();
      xy += wx * h.y();
      xz += wx * h.z();
      yy += wy * h.y();
      yz += wy * h.z();
      zz += wz * h.z();
    }
    Eigen::Matrix3d gram;
    gram << xx, xy, xz, xy, yy, yz, xz, yz, zz;
    return invert_symmetric(gram, inverse);
  }

  struct LoneBias {
    int sensor = -1;
    double bias_mps2 = 0.0;
    double confidence = 0.0;  // that it is this sensor's bias, not the next best one's
    double sigma_mps2 = 0.0;
  };

  // A bias past the budget is a fault: of the one sensor that is beyond it whatever the
  // others' (within) biases are (ResidualBiasTracker::beyond_budget), with the bias a lone bias
  // on it implies; where two or more must be beyond, of the one a lone bias explains best. That
  // bias's residual pattern leaves the others' estimates, so they do not carry it once it is out.
  std::optional<LoneBias> judge_bias_drift(SensorSet sensors) {
    // Every healthy epoch stops here, inline, as cheap as before the search existed.
    if (!bias.any_past(sensors, settings.bias_limit_mps2)) return std::nullopt;
    const int beyond = bias.beyond_budget(sensors, axes, settings.bias_limit_mps2);
    Symmetric3 inverse;
    if (beyond == ResidualBiasTracker::kWithinBudget || beyond == ResidualBiasTracker::kAmbiguous ||
        !invert_gram(sensors, inverse))
      return std::nullopt;
    LoneBias worst;
    worst.sensor = beyond;
    std::array<double, kMaxSensors> score{};
    for (int k : sensors) {
      const auto i = static_cast<std::size_t>(k);
      const double own = 1.0 - weight[i] * axes[i].dot(inverse.times(axes[i]));  // 1 - leverage
      const double b = bias.estimate_mps2(k);
      score[i] = own > 1e-9 ? weight[i] * b * b / own : 0.0;
      if (beyond < 0 && (worst.sensor < 0 || score[i] > score[static_cast<std::size_t>(worst.sensor)]))
        worst.sensor = k;
    }
    const double worst_score = score[static_cast<std::size_t>(worst.sensor)];
    double runner_up_score = 0.0;
    for (int k : sensors)
      if (k != worst.sensor) runner_up_score = std::max(runner_up_score, score[static_cast<std::size_t>(k)]);
    worst.confidence = bias_drift_belief(worst_score - runner_up_score);
    // Column `worst` of the residual projector: the residual pattern of a unit bias on it.
    const auto w = static_cast<std::size_t>(worst.sensor);
    const Eigen::Vector3d spread = weight[w] * inverse.times(axes[w]);
    std::array<double, kMaxSensors> pattern{};
    for (int j : sensors) {
      const auto i = static_cast<std::size_t>(j);
      pattern[i] = (j == worst.sensor ? 1.0 : 0.0) - axes[i].dot(spread);
    }
    worst.bias_mps2 = bias.estimate_mps2(worst.sensor) / pattern[w];
    // The tracked estimate averages about 2T epochs of the sensor's visible residual
    // (variance sigma^2 (1 - leverage) each), then divided by (1 - leverage).
    const double epochs = 2.0 * std::max(1, settings.bias_time_constant_epochs);
    worst.sigma_mps2 = sigma[w] / std::sqrt(epochs * std::max(pattern[w], 1e-9));
    bias.remove(std::span<const double>(pattern.data(), static_cast<std::size_t>(n)), sensors, worst.bias_mps2);
    return worst;
  }

  // The tracked biases average the residual over about 2 tau epochs, so a score difference in
  // reference-variance units, times 2 tau, is the log-likelihood margin of the lone-bias fit.
  double bias_drift_belief(double score_margin) const {
    const double epochs = 2.0 * settings.bias_time_constant_epochs;
    return belief_from_margin(std::max(0.0, score_margin) * epochs / reference_variance);
  }

  // Weighted least squares over the sensors finally in use this epoch, each weighed by this
  // epoch's variance (its own and the alignment's).
  void estimate_specific_force() {
    Eigen::Vector3d moment = Eigen::Vector3d::Zero();
    for (int k : status.in_use) {
      const auto i = static_cast<std::size_t>(k);
      moment += epoch_weight[i] * values[i] * axes[i];
    }
    Symmetric3 inverse;
    status.specific_force_valid = status.in_use.size() >= 3 && invert_gram(status.in_use, epoch_weight, inverse);
    if (!status.specific_force_valid) {
      status.specific_force_mps2.setZero();
      status.specific_force_covariance.setZero();
      return;
    }
    status.specific_force_mps2 = inverse.times(moment);
    status.specific_force_covariance = reference_variance * inverse.matrix();
  }

  // update()'s stages, in the order it runs them. Each reads what the earlier ones left in
  // `epoch` (this epoch's scratch) and the status.

  void begin_epoch(std::int64_t time_ns) {
    // Field by field rather than `epoch = Epoch{}`: `before` is written below and
    // `estimates` by either decision stage, so only the rest needs clearing.
    epoch.candidates = {};
    epoch.isolate = {};
    epoch.suspects = {};
    epoch.kind = FaultClass::none;
    epoch.detected = false;
    epoch.not_isolable = false;
    epoch.transient = false;
    epoch.trust.fill(1.0);
    epoch.belief = 1.0;
    epoch.settling = 0;
    epoch.drift.reset();
    epoch.primed = {};
    epoch.uniform = true;
    epoch.moving = false;
    for (int k = 0; k < n; ++k) {
      const SensorHealth& h = status.sensors[static_cast<std::size_t>(k)];
      epoch.before[static_cast<std::size_t>(k)] = {h.state, h.reason};
    }
    epoch.capability_before = status.capability;
    epoch.not_isolable_before = status.fault_present_not_isolable;
    status.time_ns = time_ns;
    ++status.epoch;
    status.isolated_this_epoch = {};
  }

  // Exclusion: stale and invalid sensors leave FDI without blame; a latched fault stays. What
  // is left, less the flat-lined, are this epoch's candidates.
  void exclude(std::span<const SensorReading> readings, std::int64_t time_ns) {
    for (int k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(k);
      const SensorReading& r = readings[i];
      SensorHealth& h = status.sensors[i];
      h.in_use = false;
      const bool fresh = r.status == ReadingStatus::fresh && std::isfinite(r.value_mps2);
      // FDI and the specific force see the values less the tracked bias.
      if (fresh) values[i] = r.value_mps2 - bias.estimate_mps2(k);
      weigh(k, fresh ? r.alignment_sigma_mps2 : 0.0);
      fresh_now[i] = fresh;
      switch (r.status) {
        case ReadingStatus::stale: ++h.epochs_stale; break;
        case ReadingStatus::invalid: ++h.epochs_invalid; break;
        case ReadingStatus::missing: ++h.epochs_missing; break;
        case ReadingStatus::fresh:
        case ReadingStatus::settling: break;
      }
      if (h.state == SensorState::faulty) continue;
      if (r.status == ReadingStatus::settling) {
        enter(h, SensorState::settling, HealthReason::clock_settling, time_ns);
        flat_count[i] = 0;
        ++epoch.settling;
        continue;
      }
      if (r.status == ReadingStatus::stale) {
        enter(h, SensorState::stale, HealthReason::no_data, time_ns);
        flat_count[i] = 0;
        continue;
      }
      if (r.status == ReadingStatus::invalid) {
        enter(h, SensorState::invalid, invalid_reason(r.flags), time_ns);
        continue;
      }
      if (r.status == ReadingStatus::fresh && !std::isfinite(r.value_mps2)) {
        enter(h, SensorState::invalid, HealthReason::non_finite, time_ns);
        continue;
      }
      if (r.status == ReadingStatus::missing) {  // keeps its state: nothing to say this epoch
        if (h.state == SensorState::settling) ++epoch.settling;
        continue;
      }
      if (h.state == SensorState::stale || h.state == SensorState::invalid || h.state == SensorState::settling)
        enter(h, SensorState::ok, HealthReason::none, time_ns);
      if (flat_lined(k, r.value_mps2, time_ns)) {
        // Identical values for this many epochs are not noise: no doubt left to weigh.
        latch(k, HealthReason::flat_line, 0.0, 0.0, flat_since_ns[i], 1.0, time_ns);
        status.last_isolation = IsolationClass::flat_line;
        continue;
      }
      epoch.candidates = epoch.candidates.with(k);
    }
  }

  // This epoch's variance of sensor k relative to sigma_ref^2: its own and the alignment's. A
  // non-finite or negative alignment uncertainty says nothing: the sensor's own alone.
  void weigh(int k, double alignment_sigma_mps2) {
    const auto i = static_cast<std::size_t>(k);
    const double a = std::isfinite(alignment_sigma_mps2) && alignment_sigma_mps2 > 0.0 ? alignment_sigma_mps2 : 0.0;
    alignment[i] = a;
    const double own = sigma[i] * sigma[i];
    epoch_variance[i] = own + a * a;
    epoch.moving = epoch.moving || a * a >= kMotionShare * epoch_variance[i];
    epoch_weight[i] = reference_variance / epoch_variance[i];
    if (a > 0.0) epoch.uniform = false;
  }

  // A latched sensor's magnitude: its residuals against this epoch's specific force from the
  // sensors in use, each weighed by its variance (the sensor's, the alignment's, the estimate's),
  // averaged with a short memory. The spread of that mean is reported beside it.
  void track_fault_estimates() {
    if (!status.specific_force_valid) return;
    for (int k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(k);
      SensorHealth& h = status.sensors[i];
      if (h.state != SensorState::faulty || !fresh_now[i] || epoch.primed.contains(k)) continue;
      const double residual = values[i] - axes[i].dot(status.specific_force_mps2);
      const double variance = epoch_variance[i] + axes[i].dot(status.specific_force_covariance * axes[i]);
      FaultTrack& t = fault_track[i];
      const double information = 1.0 / variance;
      t.weighted_sum = kFaultEstimateForgetting * t.weighted_sum + information * residual;
      t.information = kFaultEstimateForgetting * t.information + information;
      t.squared_weights = kFaultEstimateForgetting * kFaultEstimateForgetting * t.squared_weights + information;
      h.fault_estimate_mps2 = t.weighted_sum / t.information;
      h.fault_sigma_mps2 = std::sqrt(t.squared_weights) / t.information;
    }
  }

  // Flat line (PX4's "value equal" check): a live sensor's noise never repeats exactly.
  bool flat_lined(int k, double value_mps2, std::int64_t time_ns) {
    if (settings.flat_line_epochs <= 0) return false;
    const auto i = static_cast<std::size_t>(k);
    if (flat_count[i] > 0 && value_mps2 == flat_value[i]) {
      ++flat_count[i];
    } else {
      flat_count[i] = 1;
      flat_value[i] = value_mps2;
      flat_since_ns[i] = time_ns;
    }
    return flat_count[i] >= settings.flat_line_epochs;
  }

  // Per-epoch core: parity, EPSA groups, DSD against the previous epoch's in-use values.
  void evaluate_core() {
    const EpochInput input{std::span<const double>(values.data(), static_cast<std::size_t>(n)), epoch.candidates,
                           std::span<const double>(previous_values.data(), static_cast<std::size_t>(n)),
                           previous_in_use};
    core.evaluate(input, core_result);
  }

  void decide_sequentially(std::int64_t time_ns) {
    const SequentialDecision& d =
        sequential.update(epoch.candidates, core.whitened_residuals(), noise_scale,
                          std::span<const double>(alignment.data(), static_cast<std::size_t>(n)),
                          std::span<const double>(values.data(), static_cast<std::size_t>(n)));
    detector_times[static_cast<std::size_t>(detector_head)] = time_ns;
    epoch.onset_ns = d.onset_epochs > 0 ? detector_time(d.onset_epochs - 1) : 0;
    detector_head = (detector_head + 1) % kDetectorTimes;
    epoch.sigmas = d.fault_sigma_mps2;
    epoch.isolate = d.isolate;
    epoch.detected = d.detected;
    epoch.suspects = d.suspects;
    epoch.kind = d.kind;
    epoch.not_isolable = d.not_isolable;
    epoch.transient = d.transient;
    epoch.estimates = d.fault_estimate_mps2;
    epoch.belief = d.confidence;
    confirm_over_dynamics(d, time_ns);
    // A sensor that no parity relation among the candidates involves has evidence 0/0: FDI
    // cannot check it, so it earns no confidence (and NaN would pass std::clamp).
    for (int k : epoch.candidates) {
      const double evidence = d.evidence[static_cast<std::size_t>(k)];
      epoch.trust[static_cast<std::size_t>(k)] = std::isfinite(evidence) ? std::clamp(1.0 - evidence, 0.0, 1.0) : 0.0;
    }
  }

  // An isolation judged on epochs the alignment dominated waits until the detector has named the
  // same sensors for kDynamicConfirmationNs (kWeakConfirmationNs for weak evidence), evidence
  // never lapsing; meanwhile they are suspects on weak evidence (`dynamics`). A window free of
  // such epochs latches at once, unless its evidence is weak and the vehicle moved within
  // kRecentMotionNs: then it waits kWeakConfirmationNs too.
  void confirm_over_dynamics(const SequentialDecision& d, std::int64_t time_ns) {
    if (epoch.moving) last_motion_ns = time_ns;
    if (!d.detected) {
      pending = {};
      return;
    }
    if (epoch.isolate.empty()) return;
    bool weak = false;
    for (int k : epoch.isolate) {
      const auto i = static_cast<std::size_t>(k);
      weak = weak || !(std::abs(d.fault_estimate_mps2[i]) >= kStrongFaultSigmas * sigma[i]);
    }
    const bool moved = time_ns - last_motion_ns < kRecentMotionNs;
    const std::int64_t needed = d.dynamic_window ? (weak ? kWeakConfirmationNs : kDynamicConfirmationNs)
                                                 : (weak && moved ? kWeakConfirmationNs : 0);
    if (needed == 0) {
      pending = {};
      return;
    }
    if (epoch.isolate != pending) {
      pending = epoch.isolate;
      pending_since_ns = time_ns;
    }
    if (time_ns - pending_since_ns >= needed) {
      pending = {};
      return;
    }
    epoch.suspects = epoch.isolate;
    epoch.isolate = {};
    epoch.transient = true;
  }

  // EPSA / Modified-EPSA: the core's verdict, isolated once named in k of the last n epochs.
  void decide_by_persistence() {
    const EpochResult& c = core_result;
    const bool isolating = c.fault_class == FaultClass::fault1 || c.fault_class == FaultClass::fault2 ||
                           c.fault_class == FaultClass::fault3;
    epoch.isolate = persistent(isolating ? c.isolated : SensorSet{}, epoch.candidates);
    epoch.suspects = suspects;
    epoch.kind = c.fault_class;
    epoch.detected = c.fault_class != FaultClass::none;
    epoch.not_isolable = c.fault_class == FaultClass::not_isolable;
    epoch.estimates = c.fault_estimate_mps2;
    epoch.belief =
        persistence_belief(settings.persistence_k, settings.persistence_n, settings.epsa.false_alarm_probability);
    epoch.sigmas.fill(0.0);
    epoch.onset_ns = 0;
    for (int k : epoch.candidates) {
      epoch.trust[static_cast<std::size_t>(k)] =
          1.0 - static_cast<double>(persistence_count[static_cast<std::size_t>(k)]) / settings.persistence_k;
    }
  }

  // The sequential detector's sigma scale, from epochs it detects nothing in.
  void learn_noise_scale() {
    const int size = epoch.candidates.size();
    if (!settings.estimate_noise_online || epoch.detected || size < 4 || !std::isfinite(core_result.fd_all)) return;
    const double ratio = core_result.fd_all / ((size - 3) * reference_variance);
    noise_scale =
        std::clamp(noise_scale + kNoiseScaleSmoothing * (ratio - noise_scale), kNoiseScaleMin, kNoiseScaleMax);
  }

  // Learn biases only from epochs nothing is detected in, so a fault is never learnt while it
  // is being judged; a latched sensor leaves the candidates and its estimate stays put.
  void learn_bias() {
    if (!bias.enabled() || epoch.detected || !epoch.isolate.empty() || epoch.candidates.size() < 4) return;
    const std::span<const double> whitened = core.whitened_residuals();
    for (int k : epoch.candidates) {
      const auto i = static_cast<std::size_t>(k);
      residual_mps2[i] = whitened[i] / whitening[i];
    }
    bias.learn(epoch.candidates, std::span<const double>(residual_mps2.data(), static_cast<std::size_t>(n)));
    epoch.drift = judge_bias_drift(epoch.candidates);
  }

  // A bias drift, else the detector's isolation, is latched and leaves the candidates.
  void latch_isolated(std::int64_t time_ns) {
    if (epoch.drift) {
      latch(epoch.drift->sensor, HealthReason::bias_drift, epoch.drift->bias_mps2, epoch.drift->sigma_mps2, 0,
            epoch.drift->confidence, time_ns);
      status.last_isolation = IsolationClass::bias_drift;
      epoch.candidates = epoch.candidates.without(epoch.drift->sensor);
    } else if (!epoch.isolate.empty()) {
      const HealthReason reason = epoch.isolate.size() >= 2 ? HealthReason::parity_double : HealthReason::parity_single;
      for (int k : epoch.isolate) {
        const auto i = static_cast<std::size_t>(k);
        latch(k, reason, epoch.estimates[i], epoch.sigmas[i], epoch.onset_ns, epoch.belief, time_ns);
      }
      status.last_isolation = isolation_class(settings.detector, epoch.kind);
      epoch.candidates = epoch.candidates.without(epoch.isolate);
    }
  }

  // The candidates left are the sensors in use: their state, confidence and what FDI can do.
  // A suspect's reason is the hypothesis the evidence points at: one sensor or a pair.
  void publish_in_use(std::int64_t time_ns) {
    const SensorSet in_use = epoch.candidates;
    status.in_use = in_use;
    status.capability = capability_for(in_use.size(), epoch.settling);
    status.fault_present_not_isolable = epoch.not_isolable;
    const SensorSet suspected = epoch.suspects & in_use;
    const HealthReason suspected_as = suspected.size() >= 2 ? HealthReason::parity_double : HealthReason::parity_single;
    for (int k : in_use) {
      const auto i = static_cast<std::size_t>(k);
      SensorHealth& h = status.sensors[i];
      h.in_use = true;
      ++h.epochs_in_use;
      // Evidence the alignment's uncertainty dominates is weak: said as `dynamics`, not as a state.
      const bool weak = dominated_by_alignment(k);
      const HealthReason reason = weak ? HealthReason::dynamics : HealthReason::none;
      if (suspected.contains(k)) {
        // So is evidence the detector refused as not persistent (a manoeuvre's artefact).
        enter(h, SensorState::suspect, weak || epoch.transient ? HealthReason::dynamics : suspected_as, time_ns);
        suspected_ns[i] = time_ns;
        ++h.epochs_suspect;
      } else if (h.state == SensorState::suspect && time_ns - suspected_ns[i] < HealthEngineSettings::kSuspectHoldNs) {
        // Held, with the reason the evidence last gave, until it has been gone for the hold.
        ++h.epochs_suspect;
      } else {
        enter(h, SensorState::ok, reason, time_ns);
      }
      h.confidence = epoch.trust[i];
    }
    for (int k = 0; k < n; ++k) {
      SensorHealth& h = status.sensors[static_cast<std::size_t>(k)];
      h.bias_estimate_mps2 = bias.estimate_mps2(k);
      if (h.state == SensorState::stale || h.state == SensorState::invalid) h.confidence = 1.0;
      if (h.state == SensorState::settling) h.confidence = 0.0;
    }
  }

  // Whether the alignment's share of sensor k's variance dominates (with hysteresis): its evidence
  // is weak this epoch, which HEALTH says rather than flipping the state.
  bool dominated_by_alignment(int k) {
    const auto i = static_cast<std::size_t>(k);
    const double share = 1.0 - sigma[i] * sigma[i] / epoch_variance[i];
    dynamics[i] = dynamics[i] ? share > kDynamicsLeaveShare : share > kDynamicsEnterShare;
    return dynamics[i];
  }

  std::int64_t detector_time(int epochs_ago) const {
    return detector_times[static_cast<std::size_t>((detector_head - epochs_ago + kDetectorTimes) % kDetectorTimes)];
  }

  // The core already fitted the candidates with the configured weights; reuse its estimate
  // when it used the same set and no alignment uncertainty reweighs this epoch.
  void update_specific_force() {
    const EpochResult& c = core_result;
    if (epoch.uniform && c.isolated.empty() && c.available == status.in_use && c.specific_force_valid) {
      status.specific_force_valid = true;
      status.specific_force_mps2 = c.specific_force_mps2;
      status.specific_force_covariance = c.specific_force_covariance;
    } else {
      estimate_specific_force();
    }
  }

  // The next epoch's DSD differences against this one's values and sensors in use.
  void remember_epoch() {
    previous_values = values;
    previous_in_use = status.in_use;
  }

  void detect_change() {
    status.changed = status.capability != epoch.capability_before ||
                     status.fault_present_not_isolable != epoch.not_isolable_before;
    for (int k = 0; k < n && !status.changed; ++k) {
      const SensorHealth& h = status.sensors[static_cast<std::size_t>(k)];
      status.changed = epoch.before[static_cast<std::size_t>(k)] != std::pair{h.state, h.reason};
    }
  }

  int n;
  HealthEngineSettings settings;
  ExtendedParitySpace core;
  SequentialDetector sequential;
  ResidualBiasTracker bias;
  HealthStatus status;
  EpochResult core_result;
  std::array<Eigen::Vector3d, kMaxSensors> axes{};
  std::array<double, kMaxSensors> whitening{};      // w_k
  std::array<double, kMaxSensors> weight{};         // w_k^2
  std::array<double, kMaxSensors> residual_mps2{};  // scratch: the core's residuals, unwhitened
  double reference_variance = 0.0;
  double noise_scale = 1.0;

  std::array<double, kMaxSensors> sigma{};           // the sensors' own sigma
  std::array<double, kMaxSensors> alignment{};       // this epoch's alignment sigma (0: none)
  std::array<double, kMaxSensors> epoch_variance{};  // sigma^2 + alignment^2
  std::array<double, kMaxSensors> epoch_weight{};    // sigma_ref^2 / epoch_variance
  std::array<bool, kMaxSensors> dynamics{};
  std::array<bool, kMaxSensors> fresh_now{};  // a finite value this epoch

  // A latched sensor's fault magnitude: forgetting-weighted sums of residual / variance,
  // 1 / variance and (for its spread) the weights squared times the variance.
  struct FaultTrack {
    double weighted_sum = 0.0;
    double information = 0.0;
    double squared_weights = 0.0;
  };
  std::array<FaultTrack, kMaxSensors> fault_track{};

  // Epoch times of the sequential detector's updates, so its window says when the fault began.
  static constexpr int kDetectorTimes = 64;
  std::array<std::int64_t, kDetectorTimes> detector_times{};
  int detector_head = 0;

  std::array<double, kMaxSensors> values{};
  std::array<double, kMaxSensors> previous_values{};
  SensorSet previous_in_use;

  std::array<double, kMaxSensors> flat_value{};
  std::array<std::int64_t, kMaxSensors> flat_since_ns{};
  std::array<int, kMaxSensors> flat_count{};

  std::array<SensorSet, kMaxPersistenceWindow> persistence_ring{};
  std::array<int, kMaxSensors> persistence_count{};
  int persistence_head = 0;
  int persistence_filled = 0;
  SensorSet persistence_set;
  SensorSet suspects;

  std::array<std::int64_t, kMaxSensors> suspected_ns{};  // when the detector last named each as suspect

  SensorSet pending;  // isolated on a dynamic window, being confirmed since pending_since_ns
  std::int64_t pending_since_ns = 0;
  std::int64_t last_motion_ns = std::numeric_limits<std::int64_t>::min() / 2;  // never yet

  // This epoch's scratch, handed from stage to stage (a member, so update() never allocates).
  struct Epoch {
    std::array<std::pair<SensorState, HealthReason>, kMaxSensors> before{};  // for `changed`
    FdiCapability capability_before = FdiCapability::none;
    bool not_isolable_before = false;
    SensorSet candidates;  // sensors FDI judges this epoch; after latching, the ones in use
    SensorSet isolate;     // the detector's verdict
    SensorSet suspects;
    FaultClass kind = FaultClass::none;
    bool detected = false;
    bool not_isolable = false;
    bool transient = false;                       // the detector named a fault that did not persist
    std::array<double, kMaxSensors> estimates{};  // fault magnitude of each isolated sensor
    std::array<double, kMaxSensors> sigmas{};     // and its standard uncertainty (0: none)
    std::int64_t onset_ns = 0;                    // the isolating window's first epoch (0: none)
    SensorSet primed;                             // latched with the detector's estimate this epoch
    bool uniform = true;                          // no alignment uncertainty on any candidate
    bool moving = false;                          // some sensor's alignment uncertainty kMotionShare or more
    std::array<double, kMaxSensors> trust{};      // confidence of each candidate
    double belief = 1.0;                          // confidence of this epoch's isolation
    int settling = 0;                             // sensors settling this epoch
    std::optional<LoneBias> drift;
  } epoch;
};

HealthEngine::HealthEngine(const Geometry& geometry, const NoiseModel& noise, const HealthEngineSettings& settings)
    : state_(std::make_unique<State>(geometry, noise, settings)) {}
HealthEngine::~HealthEngine() = default;
HealthEngine::HealthEngine(HealthEngine&&) noexcept = default;
HealthEngine& HealthEngine::operator=(HealthEngine&&) noexcept = default;

int HealthEngine::sensor_count() const { return state_->n; }
const HealthStatus& HealthEngine::status() const { return state_->status; }
const EpochResult& HealthEngine::last_epoch_result() const { return state_->core_result; }
const SequentialDecision& HealthEngine::last_sequential_decision() const { return state_->sequential.last_decision(); }

const HealthStatus& HealthEngine::update(std::int64_t time_ns, std::span<const SensorReading> readings) {
  State& s = *state_;
  if (static_cast<int>(readings.size()) != s.n) {
    throw std::invalid_argument("health engine: " + std::to_string(readings.size()) + " readings for " +
                                std::to_string(s.n) + " sensors");
  }
  s.begin_epoch(time_ns);
  s.exclude(readings, time_ns);
  s.evaluate_core();
  if (s.settings.detector == DetectorKind::sequential) {
    s.decide_sequentially(time_ns);
    s.learn_noise_scale();
  } else {
    s.decide_by_persistence();
  }
  s.learn_bias();
  s.latch_isolated(time_ns);
  s.publish_in_use(time_ns);
  s.update_specific_force();
  s.track_fault_estimates();
  s.remember_epoch();
  s.detect_change();
  return s.status;
}

bool HealthEngine::reset(int sensor, std::int64_t time_ns) {
  State& s = *state_;
  if (sensor < 0 || sensor >= s.n) return false;
  SensorHealth& h = s.status.sensors[static_cast<std::size_t>(sensor)];
  s.flat_count[static_cast<std::size_t>(sensor)] = 0;
  if (h.state == SensorState::faulty) {
    // Released, not yet judged: no epoch has checked it since, so it reads as a start does
    // until its next fresh value reaches FDI (not `ok` 1.0, which no evidence backs).
    s.enter(h, SensorState::settling, HealthReason::not_judged, time_ns);
    h.fault_estimate_mps2 = 0.0;
    h.fault_sigma_mps2 = 0.0;
    h.onset_ns = 0;
    s.fault_track[static_cast<std::size_t>(sensor)] = {};
    h.confidence = 0.0;
  }
  return true;
}

void HealthEngine::reset_all(std::int64_t time_ns) {
  for (int k = 0; k < state_->n; ++k) reset(k, time_ns);
}

bool HealthEngine::carry_over(const HealthStatus& previous) {
  State& s = *state_;
  if (previous.sensor_count != s.n) return false;
  for (int k = 0; k < s.n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    SensorHealth& h = s.status.sensors[i];
    h = previous.sensors[i];
    s.fault_track[i] = {};
    if (h.state == SensorState::faulty && h.fault_sigma_mps2 > 0.0) {
      // The reported magnitude goes on from where it was, as the prior of the tracking.
      const double information = 1.0 / (h.fault_sigma_mps2 * h.fault_sigma_mps2);
      s.fault_track[i] = {h.fault_estimate_mps2 * information, information, information};
    }
    // A suspect stays suspect, with its reason and confidence, and its hold goes on from the last
    // epoch reported: turning it `ok` at confidence 1 would claim evidence nobody has seen, and a
    // reload is no reason to end a suspect episode.
    if (h.state == SensorState::suspect) s.suspected_ns[i] = previous.time_ns;
  }
  s.status.time_ns = previous.time_ns;
  s.status.epoch = previous.epoch;
  s.status.isolations_total = previous.isolations_total;
  s.status.last_isolation = previous.last_isolation;
  s.status.in_use = previous.in_use;
  s.status.capability = previous.capability;
  s.status.fault_present_not_isolable = previous.fault_present_not_isolable;
  return true;
}

}  // namespace rimu::fdi
