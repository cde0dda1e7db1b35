#include "tools/mc/online_experiment.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <iomanip>
#include <numbers>
#include <ostream>
#include <thread>

#include "fdi/geometry.hpp"
#include "fdi/noise_model.hpp"

namespace rimu::mc {
namespace {

constexpr std::int64_t kNsPerEpoch = static_cast<std::int64_t>(1e9 / OnlineSettings::kEpochRateHz);
constexpr std::array<double, 3> kManoeuvreHz = {0.3, 0.5, 0.2};
constexpr int kHealthyStreams = 8;

// One vehicle: gravity plus a smooth manoeuvre with this trial's phases.
class Vehicle {
 public:
  Vehicle(double amplitude_mps2, TrialRandom& random) : amplitude_(amplitude_mps2) {
    for (double& p : phase_) p = 2.0 * std::numbers::pi * random.uniform();
  }
  Eigen::Vector3d specific_force(std::int64_t epoch) const {
    const double t = static_cast<double>(epoch) / OnlineSettings::kEpochRateHz;
    Eigen::Vector3d x(0.0, 0.0, TrialConditions::kStandardGravityMps2);
    for (int a = 0; a < 3; ++a) {
      const auto i = static_cast<std::size_t>(a);
      x(a) += amplitude_ * std::sin(2.0 * std::numbers::pi * kManoeuvreHz[i] * t + phase_[i]);
    }
    return x;
  }
  // d/dt of specific_force, m/s^3: what a timing error turns into a value error.
  Eigen::Vector3d jerk(std::int64_t epoch) const {
    const double t = static_cast<double>(epoch) / OnlineSettings::kEpochRateHz;
    Eigen::Vector3d j = Eigen::Vector3d::Zero();
    for (int a = 0; a < 3; ++a) {
      const auto i = static_cast<std::size_t>(a);
      const double w = 2.0 * std::numbers::pi * kManoeuvreHz[i];
      j(a) = amplitude_ * w * std::cos(w * t + phase_[i]);
    }
    return j;
  }

 private:
  double amplitude_;
  std::array<double, 3> phase_{};
};

// What the sensors read beyond the vehicle's motion and white noise, each drawn only when
// asked for, so the default runs draw the same numbers as before these existed: a bias random
// walk per sensor, and the timestamp alignment's error, a timing error of --timing-error rms
// times the signal's slope, reported as the reading's alignment sigma (as the aligner does).
class SensorErrors {
 public:
  SensorErrors(const OnlineSettings& s, int sensors) : s_(s), n_(sensors) {}

  void add(const fdi::Geometry& geometry, const Vehicle& vehicle, std::int64_t epoch, TrialRandom& random,
           std::vector<fdi::SensorReading>& readings) {
    const double walk_step = s_.bias_walk_mps2_per_sqrt_s / std::sqrt(OnlineSettings::kEpochRateHz);
    const Eigen::Vector3d jerk = s_.timing_error_s > 0.0 ? vehicle.jerk(epoch) : Eigen::Vector3d::Zero();
    for (int k = 0; k < n_; ++k) {
      const auto i = static_cast<std::size_t>(k);
      if (walk_step > 0.0) {
        walk_[i] += walk_step * random.gaussian();
        readings[i].value_mps2 += walk_[i];
      }
      if (s_.timing_error_s > 0.0) {
        const double slope = geometry.axis(k).dot(jerk);
        readings[i].value_mps2 += s_.timing_error_s * random.gaussian() * slope;
        readings[i].alignment_sigma_mps2 = s_.report_alignment ? s_.timing_error_s * std::abs(slope) : 0.0;
      }
    }
  }
  double bias_mps2(int sensor) const { return walk_[static_cast<std::size_t>(sensor)]; }

 private:
  const OnlineSettings& s_;
  int n_;
  std::array<double, fdi::kMaxSensors> walk_{};
};

struct TrialOutcome {
  bool success = false;
  bool wrong = false;
  bool partial = false;
  int latency = -1;
};

fdi::SensorSet latched(const fdi::HealthStatus& s) {
  fdi::SensorSet f;
  for (int k = 0; k < s.sensor_count; ++k) {
    if (s.sensors[static_cast<std::size_t>(k)].state == fdi::SensorState::faulty) f = f.with(k);
  }
  return f;
}

TrialOutcome run_trial(const OnlineSettings& s, const fdi::Geometry& geometry, const fdi::NoiseModel& noise,
                       fdi::SensorSet faulty, double fn, FaultSigns signs, std::uint64_t index) {
  TrialRandom random(s.seed, index);
  fdi::HealthEngine engine(geometry, noise, s.engine);
  const Vehicle vehicle(s.manoeuvre_mps2, random);
  const int n = geometry.sensor_count();
  std::array<double, fdi::kMaxSensors> bias{};
  bool first = true;
  for (int k : faulty) {
    double sign = 1.0;
    if (signs == FaultSigns::opposite && !first) sign = -1.0;
    if (signs == FaultSigns::random && random.coin()) sign = -1.0;
    bias[static_cast<std::size_t>(k)] = sign * fn * s.sigma_mps2;
    first = false;
  }
  std::vector<fdi::SensorReading> readings(static_cast<std::size_t>(n));
  SensorErrors errors(s, n);
  TrialOutcome out;
  const int total = s.warmup_epochs + s.horizon_epochs;
  for (int e = 0; e < total; ++e) {
    const Eigen::Vector3d x = vehicle.specific_force(e);
    const bool faulting = e >= s.warmup_epochs;
    for (int k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(k);
      readings[i].value_mps2 = geometry.axis(k).dot(x) + s.sigma_mps2 * random.gaussian() + (faulting ? bias[i] : 0.0);
    }
    errors.add(geometry, vehicle, e, random, readings);
    const fdi::HealthStatus& st = engine.update(static_cast<std::int64_t>(e) * kNsPerEpoch, readings);
    if (st.isolated_this_epoch.empty()) continue;
    const fdi::SensorSet now = latched(st);
    if (!now.is_subset_of(faulty) || !faulting) {
      out.wrong = true;
      break;
    }
    if (now == faulty && !out.success) {
      out.success = true;
      out.latency = e - s.warmup_epochs;
    }
  }
  if (!out.wrong && !out.success) out.partial = !latched(engine.status()).empty();
  return out;
}

template <typename Work>
void parallel_for(std::int64_t count, int threads, Work work) {
  std::vector<std::thread> pool;
  const int used = static_cast<int>(std::max<std::int64_t>(1, std::min<std::int64_t>(threads, count)));
  pool.reserve(static_cast<std::size_t>(used));
  for (int t = 0; t < used; ++t) {
    pool.emplace_back([=, &work] {
      for (std::int64_t i = t; i < count; i += used) work(i);
    });
  }
  for (auto& th : pool) th.join();
}

double percentile(std::vector<int> values, double q) {
  if (values.empty()) return -1.0;
  std::sort(values.begin(), values.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size()))) - 1;
  return values[std::min(rank, values.size() - 1)];
}

}  // namespace

OnlineRow run_online(const OnlineSettings& s, fdi::SensorSet faulty, double fn, FaultSigns signs, std::int64_t trials) {
  const fdi::Geometry geometry = fdi::Geometry::cone();
  const fdi::NoiseModel noise = fdi::NoiseModel::uniform(geometry.sensor_count(), s.sigma_mps2);
  std::vector<TrialOutcome> outcomes(static_cast<std::size_t>(trials));
  parallel_for(trials, s.threads, [&](std::int64_t i) {
    outcomes[static_cast<std::size_t>(i)] =
        run_trial(s, geometry, noise, faulty, fn, signs, static_cast<std::uint64_t>(i));
  });
  OnlineRow row;
  row.method = std::string(fdi::to_string(s.engine.detector));
  row.faulty = faulty;
  row.fault_to_noise = fn;
  row.trials = trials;
  row.horizon_epochs = s.horizon_epochs;
  std::vector<int> latencies;
  for (const TrialOutcome& o : outcomes) {
    row.isolated_within_horizon += o.success && !o.wrong;
    row.false_isolations += o.wrong;
    row.partial += o.partial;
    if (o.success && !o.wrong) latencies.push_back(o.latency);
  }
  row.latency_median = percentile(latencies, 0.5);
  row.latency_p95 = percentile(latencies, 0.95);
  return row;
}

HealthyRow run_online_healthy(const OnlineSettings& s, std::int64_t epochs) {
  const fdi::Geometry geometry = fdi::Geometry::cone();
  const fdi::NoiseModel noise = fdi::NoiseModel::uniform(geometry.sensor_count(), s.sigma_mps2);
  const int n = geometry.sensor_count();
  const int streams = kHealthyStreams;
  std::vector<std::int64_t> isolations(static_cast<std::size_t>(streams));
  std::vector<std::int64_t> out_of_spec(static_cast<std::size_t>(streams));
  parallel_for(streams, s.threads, [&](std::int64_t stream) {
    // A fixed number of long flights, each with its own generator, whatever the thread count.
    TrialRandom random(s.seed ^ 0x5eedU, static_cast<std::uint64_t>(stream));
    fdi::HealthEngine engine(geometry, noise, s.engine);
    const Vehicle vehicle(s.manoeuvre_mps2, random);
    std::vector<fdi::SensorReading> readings(static_cast<std::size_t>(n));
    SensorErrors errors(s, n);
    const std::int64_t count = epochs / streams + (stream < epochs % streams ? 1 : 0);
    std::int64_t found = 0;
    std::int64_t beyond = 0;
    for (std::int64_t e = 0; e < count; ++e) {
      const Eigen::Vector3d x = vehicle.specific_force(e);
      for (int k = 0; k < n; ++k)
        readings[static_cast<std::size_t>(k)].value_mps2 = geometry.axis(k).dot(x) + s.sigma_mps2 * random.gaussian();
      errors.add(geometry, vehicle, e, random, readings);
      const fdi::HealthStatus& st = engine.update(e * kNsPerEpoch, readings);
      // A sensor within the bias budget was isolated falsely: released, the stream goes on as
      // healthy. One beyond it is a fault found: it stays latched and the others go on.
      for (int k : st.isolated_this_epoch) {
        if (std::abs(errors.bias_mps2(k)) <= s.engine.bias_limit_mps2) {
          ++found;
          engine.reset(k, e * kNsPerEpoch);
        } else {
          ++beyond;
        }
      }
    }
    isolations[static_cast<std::size_t>(stream)] = found;
    out_of_spec[static_cast<std::size_t>(stream)] = beyond;
  });
  HealthyRow row;
  row.method = std::string(fdi::to_string(s.engine.detector));
  row.epochs = epochs;
  for (std::int64_t v : isolations) row.false_isolations += v;
  for (std::int64_t v : out_of_spec) row.out_of_spec_isolations += v;
  return row;
}

void write_online_csv_header(std::ostream& out) {
  out << "method,pair,fn,trials,horizon,isolated_pair_within_horizon,false_isolations,partial,latency_median,latency_"
         "p95\n";
}

void write_online_csv_row(std::ostream& out, const OnlineRow& r) {
  out << r.method << ',' << scenario_label(r.faulty) << ',' << r.fault_to_noise << ',' << r.trials << ','
      << r.horizon_epochs << ',' << r.isolated_within_horizon << ',' << r.false_isolations << ',' << r.partial << ','
      << r.latency_median << ',' << r.latency_p95 << '\n';
}

void write_online_text(std::ostream& out, const std::vector<OnlineRow>& rows) {
  out << "method          faulty  F/N   trials  isolated within horizon  wrong isolation  latency median / p95 "
         "(epochs)\n";
  for (const OnlineRow& r : rows) {
    const double share =
        r.trials > 0 ? 100.0 * static_cast<double>(r.isolated_within_horizon) / static_cast<double>(r.trials) : 0.0;
    const double wrong = r.trials > 0 ? 100.0 * static_cast<double>(r.false_isolations) / static_cast<double>(r.trials)
                                      : 0.0;
    out << std::left << std::setw(16) << r.method << std::setw(8) << scenario_label(r.faulty) << std::setw(6)
        << r.fault_to_noise << std::setw(8) << r.trials << std::right << std::fixed << std::setprecision(1)
        << std::setw(8) << share << " % (within " << r.horizon_epochs << ")   " << std::setw(8) << wrong << " %        "
        << std::setprecision(0) << r.latency_median << " / " << r.latency_p95 << '\n'
        << std::defaultfloat << std::setprecision(6);
  }
}

void write_healthy_csv(std::ostream& out, const std::vector<HealthyRow>& rows) {
  out << "method,epochs,false_isolations,out_of_spec_isolations\n";
  for (const HealthyRow& r : rows)
    out << r.method << ',' << r.epochs << ',' << r.false_isolations << ',' << r.out_of_spec_isolations << '\n';
}

void write_healthy_text(std::ostream& out, const std::vector<HealthyRow>& rows) {
  out << "method          healthy epochs   false isolations   per epoch      beyond the bias budget\n";
  for (const HealthyRow& r : rows) {
    out << std::left << std::setw(16) << r.method << std::setw(17) << r.epochs << std::setw(19) << r.false_isolations
        << std::setw(15)
        << (r.epochs > 0 ? static_cast<double>(r.false_isolations) / static_cast<double>(r.epochs) : 0.0)
        << r.out_of_spec_isolations << '\n';
  }
}

}  // namespace rimu::mc
