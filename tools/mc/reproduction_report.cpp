#include "tools/mc/reproduction_report.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "tools/mc/experiments.hpp"
#include "tools/mc/paper_preset.hpp"
#include "tools/mc/paper_reference.hpp"

namespace rimu::mc {
namespace {

using fdi::FaultClass;
using fdi::Method;
using paper::Quantity;

// Scans use ten times the paper's sweep trials so our own Monte Carlo error is small
// beside the paper's.
constexpr std::int64_t kScanTrials = std::int64_t{10} * paper::kSweepTrials;

std::string fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

std::string signed_fixed(double value, int decimals) {
  if (!std::isfinite(value)) return value > 0 ? "+inf" : "-inf";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%+.*f", decimals, value);
  return buffer;
}

// Deviation of two binomial proportions in units of the standard error of their difference;
// both are Monte Carlo estimates, so both errors count.
double z_proportion(double ours, std::int64_t our_trials, double theirs, std::int64_t their_trials) {
  const double var = ours * (1.0 - ours) / static_cast<double>(our_trials) +
                     theirs * (1.0 - theirs) / static_cast<double>(their_trials);
  if (ours == theirs) return 0.0;
  if (var <= 0.0)
    return ours > theirs ? std::numeric_limits<double>::infinity() : -std::numeric_limits<double>::infinity();
  return (ours - theirs) / std::sqrt(var);
}

double z_counts(std::int64_t ours, std::int64_t theirs, std::int64_t trials) {
  return z_proportion(static_cast<double>(ours) / static_cast<double>(trials), trials,
                      static_cast<double>(theirs) / static_cast<double>(trials), trials);
}

MonteCarloSettings preset_settings(int threads) {
  MonteCarloSettings s;
  s.false_alarm_probability = paper_preset::kFalseAlarmProbability;
  s.dsd_threshold_sigma = paper_preset::kDsdThresholdSigma;
  s.conditions.sigma_mps2 = paper_preset::kSigmaMps2;
  s.conditions.motion_sigma_mps2 = paper_preset::kMotionSigmaMps2;
  s.threads = threads;
  return s;
}

fdi::SensorSet pair_of(int first, int second) {
  return second == 0 ? fdi::SensorSet{first - 1} : fdi::SensorSet{first - 1, second - 1};
}

// The four readings of "isolation rate" the figures could plot.
enum class Metric { first_of_all, first_of_detected, pair_of_all, pair_of_detected };
constexpr std::array<Metric, 4> kMetrics{Metric::first_of_all, Metric::first_of_detected, Metric::pair_of_all,
                                         Metric::pair_of_detected};
constexpr Metric kFigureMetric = Metric::first_of_all;

std::string_view metric_name(Metric m) {
  switch (m) {
    case Metric::first_of_all: return "sensor 1 isolated, of all trials";
    case Metric::first_of_detected: return "sensor 1 isolated, of detected";
    case Metric::pair_of_all: return "pair exactly, of all trials";
    case Metric::pair_of_detected: return "pair exactly, of detected";
  }
  return "";
}

bool of_detected(Metric m) { return m == Metric::first_of_detected || m == Metric::pair_of_detected; }

struct Rate {
  double value = 0.0;
  std::int64_t trials = 0;
};

Rate metric_rate(const OutcomeTally& t, Metric m) {
  const std::int64_t hits = (m == Metric::first_of_all || m == Metric::first_of_detected) ? t.first_isolated
                                                                                          : t.exact_isolated;
  const std::int64_t of = of_detected(m) ? t.detected() : t.trials;
  return {of == 0 ? 0.0 : static_cast<double>(hits) / static_cast<double>(of), of};
}

class Reproduction {
 public:
  explicit Reproduction(int threads) : preset_(preset_settings(threads)) {}

  const OutcomeTally& sweep_point(int second, double fn, Method m) const {
    if (!sweeps_.contains(second)) {
      const std::vector<double> fns = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
      sweeps_[second] =
          run_sweep(MonteCarlo(preset_), pair_of(1, second), fns, paper_preset::kSigns, paper::kSweepTrials, false);
    }
    for (const ScenarioRow& row : sweeps_.at(second)) {
      if (row.scenario.fault_to_noise == fn) return row.outcome.of(m);
    }
    throw std::logic_error("no sweep point at F/N " + std::to_string(fn));
  }

  // Our value of a quote, from the sweep the figures are made of (or the tables, at F/N 10
  // with the tables' trial count).
  Rate ours(const paper::Quote& q, Metric metric) const {
    const OutcomeTally& t = (q.paper_trials == paper::kTableTrials)
                                ? table_row(q.second_sensor).outcome.of(q.method)
                                : sweep_point(q.second_sensor, q.fault_to_noise, q.method);
    auto share = [&](std::int64_t count) {
      return Rate{static_cast<double>(count) / static_cast<double>(t.trials), t.trials};
    };
    switch (q.quantity) {
      case Quantity::detected: return share(t.detected());
      case Quantity::fault2_class: return share(t.count(FaultClass::fault2));
      case Quantity::pair_isolated: return share(t.exact_isolated);
      case Quantity::isolation: return metric_rate(t, metric);
      case Quantity::isolation_of_detected:
        return metric_rate(t, metric == Metric::first_of_all || metric == Metric::first_of_detected
                                  ? Metric::first_of_detected
                                  : Metric::pair_of_detected);
    }
    return {};
  }

  const ScenarioRow& table_row(int second) const {
    if (table_.empty()) {
      table_ = run_pair_table(MonteCarlo(preset_), paper::kTableFaultToNoise, paper_preset::kSigns, paper::kTableTrials,
                              false);
    }
    for (const ScenarioRow& row : table_) {
      if (row.scenario.faulty == pair_of(1, second)) return row;
    }
    throw std::logic_error("no table row for 1-" + std::to_string(second));
  }

  const MonteCarloSettings& preset() const { return preset_; }

  // Sections, by placeholder name.
  void settings(std::ostream& out) const;
  void pfa_scan(std::ostream& out) const;
  void t2_scan(std::ostream& out) const;
  void motion_scan(std::ostream& out) const;
  void table2(std::ostream& out) const;
  void table3(std::ostream& out) const;
  void symmetry(std::ostream& out) const;
  void metric(std::ostream& out) const;
  void quotes(std::ostream& out) const;
  void improvement(std::ostream& out) const;
  void false_alarm(std::ostream& out) const;
  void misalignment(std::ostream& out) const;

 private:
  MonteCarloSettings preset_;
  // Run on first use, so a template pays only for the sections it names; the same as
  // `rimu-mc table2 --paper` and `rimu-mc sweep --paper --pair 1-J`.
  mutable std::vector<ScenarioRow> table_;
  mutable std::map<int, std::vector<ScenarioRow>> sweeps_;
};

void Reproduction::settings(std::ostream& out) const {
  out << "| setting | `--paper` value | option |\n|---|---|---|\n";
  out << "| false-alarm probability per parity group | " << paper_preset::kFalseAlarmProbability << " | `--pfa` |\n";
  out << "| DSD threshold T2 | " << paper_preset::kDsdThresholdSigma << " sigma | `--t2` |\n";
  out << "| sensor noise sigma | " << paper_preset::kSigmaMps2 << " m/s^2 (EPSA is scale-free) | `--sigma` |\n";
  out << "| motion between t-1 and t | " << paper_preset::kMotionSigmaMps2 << " m/s^2 (static) | `--motion` |\n";
  out << "| fault signs | " << to_string(paper_preset::kSigns) << " | `--signs` |\n";
  out << "| specific force at t-1 | (0, 0, 9.80665) m/s^2 | - |\n";
  out << "| seed | " << preset_.seed << " | `--seed` |\n";
}

// The figure quotes that EPSA alone decides (their values do not depend on T2 or motion),
// evaluated on kScanTrials trials of their scenario under `mc`.
double epsa_quotes_sum_z2(const MonteCarlo& mc) {
  std::map<std::pair<int, double>, OutcomeTally> points;
  double sum = 0.0;
  for (const paper::Quote& q : paper::kQuotes) {
    if (q.method != Method::epsa || q.paper_trials != paper::kSweepTrials || q.bound != paper::Bound::equal) continue;
    const auto key = std::make_pair(q.second_sensor, q.fault_to_noise);
    if (!points.contains(key)) {
      points[key] =
          mc.run(FaultScenario{pair_of(q.first_sensor, q.second_sensor), q.fault_to_noise, paper_preset::kSigns},
                 kScanTrials, false)
              .epsa;
    }
    const OutcomeTally& t = points[key];
    Rate r;
    if (q.quantity == Quantity::detected) {
      r = {static_cast<double>(t.detected()) / static_cast<double>(t.trials), t.trials};
    } else {
      r = metric_rate(t, q.quantity == Quantity::isolation ? kFigureMetric : Metric::first_of_detected);
    }
    const double z = z_proportion(r.value, r.trials, q.percent / 100.0, q.paper_trials);
    sum += z * z;
  }
  return sum;
}

void Reproduction::pfa_scan(std::ostream& out) const {
  const std::array<int, 4> columns{2, 3, 6, 7};
  out << "| pfa | fault1 1-2 (z) | fault1 1-3 (z) | fault1 1-6 (z) | fault1 1-7 (z) | sum z^2, these 4 | z, 1-2 and "
         "1-7 "
         "pooled | z, 1-3 and 1-6 pooled | Fig. 9: detection 1-2 F/N 5 (paper 69%) | sum z^2, EPSA figure quotes |\n";
  out << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (double pfa : {0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.10, 0.12, 0.15, 0.20}) {
    MonteCarloSettings s = preset_;
    s.false_alarm_probability = pfa;
    const MonteCarlo mc(s);
    std::map<int, std::int64_t> fault1;
    double sum_z2 = 0.0;
    for (int second : columns) {
      const auto t = mc.run(FaultScenario{pair_of(1, second), paper::kTableFaultToNoise, paper_preset::kSigns},
                            paper::kTableTrials, false);
      fault1[second] = t.epsa.count(FaultClass::fault1);
    }
    auto paper_fault1 = [](int second) { return paper::kTable2[static_cast<std::size_t>(second - 2)].fault1; };
    out << "| " << pfa;
    for (int second : columns) {
      const double z = z_counts(fault1[second], paper_fault1(second), paper::kTableTrials);
      sum_z2 += z * z;
      out << " | " << fault1[second] << " (" << signed_fixed(z, 1) << ")";
    }
    const double z_wide =
        z_counts(fault1[2] + fault1[7], paper_fault1(2) + paper_fault1(7), std::int64_t{2} * paper::kTableTrials);
    const double z_mid =
        z_counts(fault1[3] + fault1[6], paper_fault1(3) + paper_fault1(6), std::int64_t{2} * paper::kTableTrials);
    const auto d = mc.run(FaultScenario{pair_of(1, 2), 5.0, paper_preset::kSigns}, kScanTrials, false);
    const double detection = static_cast<double>(d.epsa.detected()) / static_cast<double>(d.epsa.trials);
    out << " | " << fixed(sum_z2, 1) << " | " << signed_fixed(z_wide, 1) << " | " << signed_fixed(z_mid, 1) << " | "
        << fixed(100.0 * detection, 1) << "% ("
        << signed_fixed(z_proportion(detection, d.epsa.trials, 0.69, paper::kSweepTrials), 1) << ") | "
        << fixed(epsa_quotes_sum_z2(mc), 1) << " |\n";
  }
}

void Reproduction::t2_scan(std::ostream& out) const {
  struct Target {
    int second;
    double fn;
    double percent;
  };
  const std::array<Target, 3> targets{{{4, 4, 55.0}, {2, 5, 50.5}, {2, 6, 65.0}}};
  out << "| T2 (sigma) | M-EPSA 1-4 F/N 4 (paper 55%) | M-EPSA 1-2 F/N 5 (paper 50.5%) | M-EPSA 1-2 F/N 6 (paper 65%) "
         "| gain over EPSA, same trials: 1-4 F/N 4 / 1-2 F/N 5 / 1-2 F/N 6 (paper +8 / +27.8 / +28) | sum z^2 |\n";
  out << "|---|---|---|---|---|---|\n";
  for (double t2 : {2.0, 2.5, 3.0, 3.5, 4.0, 5.0}) {
    MonteCarloSettings s = preset_;
    s.dsd_threshold_sigma = t2;
    const MonteCarlo mc(s);
    out << "| " << t2;
    double sum_z2 = 0.0;
    std::string gains;
    for (const Target& target : targets) {
      const auto t =
          mc.run(FaultScenario{pair_of(1, target.second), target.fn, paper_preset::kSigns}, kScanTrials, false);
      const Rate m = metric_rate(t.modified_epsa, kFigureMetric);
      const Rate e = metric_rate(t.epsa, kFigureMetric);
      const double z = z_proportion(m.value, m.trials, target.percent / 100.0, paper::kSweepTrials);
      sum_z2 += z * z;
      out << " | " << fixed(100.0 * m.value, 1) << "% (" << signed_fixed(z, 1) << ")";
      gains += (gains.empty() ? "" : " / ") + signed_fixed(100.0 * (m.value - e.value), 1);
    }
    out << " | " << gains << " | " << fixed(sum_z2, 1) << " |\n";
  }
}

void Reproduction::motion_scan(std::ostream& out) const {
  out << "| motion sigma (m/s^2) | in sensor sigmas | EPSA 1-2 F/N 5 | M-EPSA 1-2 F/N 5 (paper 50.5%) | M-EPSA 1-2 F/N "
         "6 "
         "(paper 65%) | M-EPSA 1-4 F/N 4 (paper 55%) | fault-free: M-EPSA isolates |\n";
  out << "|---|---|---|---|---|---|---|\n";
  for (double in_sigmas : {0.0, 0.25, 0.5, 1.0, 2.0, 5.0}) {
    MonteCarloSettings s = preset_;
    s.conditions.motion_sigma_mps2 = in_sigmas * preset_.conditions.sigma_mps2;
    const MonteCarlo mc(s);
    const auto a = mc.run(FaultScenario{pair_of(1, 2), 5.0, paper_preset::kSigns}, kScanTrials, false);
    const auto b = mc.run(FaultScenario{pair_of(1, 2), 6.0, paper_preset::kSigns}, kScanTrials, false);
    const auto c = mc.run(FaultScenario{pair_of(1, 4), 4.0, paper_preset::kSigns}, kScanTrials, false);
    const auto f = mc.run(FaultScenario{fdi::SensorSet{}, 0.0, paper_preset::kSigns}, kScanTrials, false);
    auto pct = [](const OutcomeTally& t) { return fixed(100.0 * metric_rate(t, kFigureMetric).value, 1) + "%"; };
    out << "| " << s.conditions.motion_sigma_mps2 << " | " << in_sigmas << " | " << pct(a.epsa) << " | "
        << pct(a.modified_epsa) << " | " << pct(b.modified_epsa) << " | " << pct(c.modified_epsa) << " | "
        << fixed(
               100.0 * static_cast<double>(f.modified_epsa.any_isolated) / static_cast<double>(f.modified_epsa.trials),
               2)
        << "% |\n";
  }
}

void Reproduction::table2(std::ostream& out) const {
  out << "| pair | angle (deg), paper / ours | fault1: paper / ours (z) | fault2: paper / ours (z) | fault3: paper / "
         "ours "
         "| none or unclassified: paper / ours (z) |\n|---|---|---|---|---|---|\n";
  for (const paper::Table2Column& c : paper::kTable2) {
    const ScenarioRow& row = table_row(c.second_sensor);
    const OutcomeTally& t = row.outcome.epsa;
    const std::int64_t n = paper::kTableTrials;
    const std::int64_t paper_rest = n - c.fault1 - c.fault2 - c.fault3;
    const std::int64_t our_rest = t.count(FaultClass::none) + t.count(FaultClass::unclassified);
    out << "| 1-" << c.second_sensor << " | " << fixed(c.angle_deg, 2) << " / "
        << fixed(row.fault_direction_angle_deg, 2) << " | " << c.fault1 << " / " << t.count(FaultClass::fault1) << " ("
        << signed_fixed(z_counts(t.count(FaultClass::fault1), c.fault1, n), 1) << ") | " << c.fault2 << " / "
        << t.count(FaultClass::fault2) << " (" << signed_fixed(z_counts(t.count(FaultClass::fault2), c.fault2, n), 1)
        << ") | " << c.fault3 << " / " << t.count(FaultClass::fault3) << " | " << paper_rest << " / " << our_rest
        << " (" << signed_fixed(z_counts(our_rest, paper_rest, n), 1) << ") |\n";
  }
}

void Reproduction::table3(std::ostream& out) const {
  out << "| pair | s1 | s2 | s3 | s4 | s5 | s6 | s7 | pair exactly (ours) |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const paper::Table3Column& c : paper::kTable3) {
    const OutcomeTally& t = table_row(c.second_sensor).outcome.epsa;
    out << "| 1-" << c.second_sensor;
    for (std::size_t k = 0; k < 7; ++k) {
      const std::int64_t ours = t.isolated_by_sensor[k];
      out << " | ";
      std::optional<int> theirs = c.isolated[k];
      if (!theirs && c.second_sensor == 7 && (k == 0 || k == 6)) theirs = paper::kTable3Pair17Survivor;
      if (theirs) {
        out << *theirs << (c.isolated[k] ? "" : "?") << " / " << ours << " ("
            << signed_fixed(z_counts(ours, *theirs, paper::kTableTrials), 1) << ")";
      } else {
        out << "- / " << ours;
      }
    }
    out << " | " << t.exact_isolated << " |\n";
  }
}

void Reproduction::symmetry(std::ostream& out) const {
  // The cone is symmetric about sensor 1's azimuth: pair 1-k mirrors pair 1-(9-k), and
  // sensor j of one maps to sensor (9-j) mod 7 of the other (1-based).
  auto mirror_sensor = [](int j) { return j == 1 ? 1 : 9 - j; };
  out << "| quantity | paper, 1-2 vs 1-7 | z | paper, 1-3 vs 1-6 | z | ours, 1-2 vs 1-7 | z | ours, 1-3 vs 1-6 | z |\n";
  out << "|---|---|---|---|---|---|---|---|---|\n";
  auto row = [&](const std::string& name, std::int64_t p12, std::int64_t p17, std::int64_t p13, std::int64_t p16,
                 std::int64_t o12, std::int64_t o17, std::int64_t o13, std::int64_t o16) {
    const std::int64_t n = paper::kTableTrials;
    out << "| " << name << " | " << p12 << " vs " << p17 << " | " << signed_fixed(z_counts(p12, p17, n), 1) << " | "
        << p13 << " vs " << p16 << " | " << signed_fixed(z_counts(p13, p16, n), 1) << " | " << o12 << " vs " << o17
        << " | " << signed_fixed(z_counts(o12, o17, n), 1) << " | " << o13 << " vs " << o16 << " | "
        << signed_fixed(z_counts(o13, o16, n), 1) << " |\n";
  };
  const auto& t12 = table_row(2).outcome.epsa;
  const auto& t13 = table_row(3).outcome.epsa;
  const auto& t16 = table_row(6).outcome.epsa;
  const auto& t17 = table_row(7).outcome.epsa;
  row("Table 2 fault1", paper::kTable2[0].fault1, paper::kTable2[5].fault1, paper::kTable2[1].fault1,
      paper::kTable2[4].fault1, t12.count(FaultClass::fault1), t17.count(FaultClass::fault1),
      t13.count(FaultClass::fault1), t16.count(FaultClass::fault1));
  for (int j = 2; j <= 7; ++j) {
    const auto uj = static_cast<std::size_t>(j - 1);
    const auto um = static_cast<std::size_t>(mirror_sensor(j) - 1);
    out << "| Table 3 s" << j << " of 1-3 vs s" << mirror_sensor(j) << " of 1-6 | | | "
        << *paper::kTable3[1].isolated[uj] << " vs " << *paper::kTable3[4].isolated[um] << " | "
        << signed_fixed(z_counts(*paper::kTable3[1].isolated[uj], *paper::kTable3[4].isolated[um], paper::kTableTrials),
                        1)
        << " | | | " << t13.isolated_by_sensor[uj] << " vs " << t16.isolated_by_sensor[um] << " | "
        << signed_fixed(z_counts(t13.isolated_by_sensor[uj], t16.isolated_by_sensor[um], paper::kTableTrials), 1)
        << " |\n";
  }
}

void Reproduction::metric(std::ostream& out) const {
  out << "| quote | paper";
  for (Metric m : kMetrics) out << " | " << metric_name(m);
  out << " |\n|---|---";
  for (std::size_t i = 0; i < kMetrics.size(); ++i) out << "|---";
  out << "|\n";
  std::array<double, 4> sum_z2{};
  for (const paper::Quote& q : paper::kQuotes) {
    if (q.quantity != Quantity::isolation || q.bound != paper::Bound::equal) continue;
    out << "| " << q.source << ": " << q.words << " | " << q.percent << "%";
    for (std::size_t i = 0; i < kMetrics.size(); ++i) {
      const Rate r = ours(q, kMetrics[i]);
      const double z = z_proportion(r.value, r.trials, q.percent / 100.0, q.paper_trials);
      sum_z2[i] += z * z;
      out << " | " << fixed(100.0 * r.value, 1) << "% (" << signed_fixed(z, 1) << ")";
    }
    out << " |\n";
  }
  out << "| **sum of z^2** | ";
  for (double s : sum_z2) out << " | **" << fixed(s, 1) << "**";
  out << " |\n";
}

void Reproduction::quotes(std::ostream& out) const {
  out << "| source | the paper says | paper | ours | z | within |\n|---|---|---|---|---|---|\n";
  for (const paper::Quote& q : paper::kQuotes) {
    const Rate r = ours(q, kFigureMetric);
    const double p = q.percent / 100.0;
    const double z = z_proportion(r.value, r.trials, p, q.paper_trials);
    const char* relation = "=";
    bool ok = std::abs(z) <= 2.0;
    switch (q.bound) {
      case paper::Bound::equal: break;
      case paper::Bound::at_most:
        relation = "<=";
        ok = r.value <= p || z <= 2.0;
        break;
      case paper::Bound::below:
        relation = "<";
        ok = r.value < p || z < 2.0;
        break;
      case paper::Bound::at_least:
        relation = ">=";
        ok = r.value >= p || z >= -2.0;
        break;
    }
    out << "| " << q.source << " | " << q.words << " (" << to_string(q.method) << ", 1-" << q.second_sensor << ", F/N "
        << q.fault_to_noise << ") | " << relation << " " << q.percent << "% | " << fixed(100.0 * r.value, 1) << "% | "
        << signed_fixed(z, 1) << " | " << (ok ? "yes" : "**no**") << " |\n";
  }
}

void Reproduction::improvement(std::ostream& out) const {
  out << "| pair (angle) | F/N | EPSA | Modified-EPSA | gain (points) | paper's conclusion "
         "|\n|---|---|---|---|---|---|\n";
  for (int second : {4, 2}) {
    for (double fn : {4.0, 5.0, 6.0}) {
      const Rate e = metric_rate(sweep_point(second, fn, Method::epsa), kFigureMetric);
      const Rate m = metric_rate(sweep_point(second, fn, Method::modified_epsa), kFigureMetric);
      out << "| 1-" << second << " (" << fixed(table_row(second).fault_direction_angle_deg, 2) << ") | " << fn << " | "
          << fixed(100.0 * e.value, 1) << "% | " << fixed(100.0 * m.value, 1) << "% | "
          << signed_fixed(100.0 * (m.value - e.value), 1) << " | " << (second == 4 ? "+5 to +10" : "+20 to +25")
          << " |\n";
    }
  }
}

void Reproduction::false_alarm(std::ostream& out) const {
  MonteCarloSettings s = preset_;
  const MonteCarlo mc(s);
  const ScenarioRow row = run_false_alarm(mc, paper::kTableTrials);
  out << "| method | trials | some sensor isolated | classified fault 1 / 2 / 3 | unclassified (FDN 1, 3-5) |\n";
  out << "|---|---|---|---|---|\n";
  for (Method m : {Method::psa, Method::epsa, Method::modified_epsa}) {
    const OutcomeTally& t = row.outcome.of(m);
    out << "| " << to_string(m) << " | " << t.trials << " | " << t.any_isolated << " ("
        << fixed(100.0 * static_cast<double>(t.any_isolated) / static_cast<double>(t.trials), 2) << "%) | "
        << t.count(FaultClass::fault1) << " / " << t.count(FaultClass::fault2) << " / " << t.count(FaultClass::fault3)
        << " | " << t.count(FaultClass::unclassified) << " |\n";
  }
}

void Reproduction::misalignment(std::ostream& out) const {
  out << "| misalignment (mrad) | IMU | fault1 1-2 vs 1-7 (paper 130 vs 228) | z | fault1 1-3 vs 1-6 (paper 39 vs 118) "
         "| z "
         "| Table 3: s2 of 1-3 vs s7 of 1-6 (paper 630 vs 916) | z | fault-free: PSA alarms |\n";
  out << "|---|---|---|---|---|---|---|---|---|\n";
  const std::int64_t n = paper::kTableTrials;
  for (double mrad : {0.0, 0.1, 0.2}) {
    for (std::uint64_t imu = 1; imu <= (mrad > 0.0 ? 4U : 1U); ++imu) {
      MonteCarloSettings s = preset_;
      s.conditions.misalignment_mrad = mrad;
      s.conditions.misalignment_seed = imu;
      const MonteCarlo mc(s);
      std::map<int, OutcomeTally> t;
      for (int second : {2, 3, 6, 7}) {
        t[second] =
            mc.run(FaultScenario{pair_of(1, second), paper::kTableFaultToNoise, paper_preset::kSigns}, n, false).epsa;
      }
      const auto f = mc.run(FaultScenario{}, n, true);
      auto f1 = [&](int second) { return t[second].count(FaultClass::fault1); };
      const std::int64_t s2 = t[3].isolated_by_sensor[1];
      const std::int64_t s7 = t[6].isolated_by_sensor[6];
      out << "| " << mrad << " | " << (mrad > 0.0 ? std::to_string(imu) : "-") << " | " << f1(2) << " vs " << f1(7)
          << " | " << signed_fixed(z_counts(f1(2), f1(7), n), 1) << " | " << f1(3) << " vs " << f1(6) << " | "
          << signed_fixed(z_counts(f1(3), f1(6), n), 1) << " | " << s2 << " vs " << s7 << " | "
          << signed_fixed(z_counts(s2, s7, n), 1) << " | "
          << fixed(100.0 * static_cast<double>(f.psa.any_isolated) / static_cast<double>(n), 1) << "% |\n";
    }
  }
}

// The numbers the prose quotes, each by name ({{v:NAME}} in the template), computed from the
// same runs as the tables, so no number in the text is typed and none can go stale.
using ValueTable = std::map<std::string, std::function<std::string()>>;

// Beyond Monte Carlo error: two-sided 1e-3, as the CTest stat.paper judges each cell.
constexpr double kBeyondMonteCarloZ = 3.29;

const paper::Quote& quote(std::string_view source, int second, double fn, Method m, Quantity q) {
  for (const paper::Quote& c : paper::kQuotes) {
    if (c.source == source && c.second_sensor == second && c.fault_to_noise == fn && c.method == m && c.quantity == q)
      return c;
  }
  throw std::logic_error("no paper quote " + std::string(source) + " 1-" + std::to_string(second));
}

double quote_z(const Reproduction& r, const paper::Quote& q) {
  const Rate ours = r.ours(q, kFigureMetric);
  return z_proportion(ours.value, ours.trials, q.percent / 100.0, q.paper_trials);
}

double figure_rate(const Reproduction& r, int second, double fn, Method m) {
  return metric_rate(r.sweep_point(second, fn, m), kFigureMetric).value;
}

double gain_points(const Reproduction& r, int second, double fn) {
  return 100.0 * (figure_rate(r, second, fn, Method::modified_epsa) - figure_rate(r, second, fn, Method::epsa));
}

double share(std::int64_t count, std::int64_t of) { return static_cast<double>(count) / static_cast<double>(of); }

// The 1-2 table run under other fault signs, or other settings, for the prose's what-ifs.
OutcomeTally epsa_run(const MonteCarloSettings& s, int second, double fn, FaultSigns signs, std::int64_t trials) {
  return MonteCarlo(s).run(FaultScenario{pair_of(1, second), fn, signs}, trials, false).epsa;
}

std::string range(double a, double b, int decimals) {
  const double low = std::min(a, b);
  const double high = std::max(a, b);
  return fixed(low, decimals) == fixed(high, decimals) ? fixed(low, decimals)
                                                       : fixed(low, decimals) + "-" + fixed(high, decimals);
}

void add_setting_values(ValueTable& v, const Reproduction& r) {
  const std::int64_t n = paper::kTableTrials;
  v["pair12_exact_pct"] = [&r] {
    return fixed(100.0 * share(r.table_row(2).outcome.epsa.exact_isolated, paper::kTableTrials), 0);
  };
  v["opposite_angle_deg"] = [&r] { return fixed(180.0 - r.table_row(2).fault_direction_angle_deg, 0); };
  for (const auto& [name, signs] :
       {std::pair{"opposite", FaultSigns::opposite}, std::pair{"random", FaultSigns::random}}) {
    v[std::string("pair12_exact_") + name + "_pct"] = [&r, signs, n] {
      return fixed(100.0 * share(epsa_run(r.preset(), 2, paper::kTableFaultToNoise, signs, n).exact_isolated, n), 0);
    };
  }
  // As the pfa and T2 scans compute them: kScanTrials trials at the preset.
  v["fig9_z"] = [&r] {
    const OutcomeTally t = epsa_run(r.preset(), 2, 5, paper_preset::kSigns, kScanTrials);
    return signed_fixed(z_proportion(share(t.detected(), t.trials), t.trials, 0.69, paper::kSweepTrials), 1);
  };
  v["t2_gains"] = [&r] {
    std::string gains;
    for (const auto& [second, fn] : {std::pair{4, 4.0}, std::pair{2, 5.0}, std::pair{2, 6.0}}) {
      const auto t =
          MonteCarlo(r.preset()).run(FaultScenario{pair_of(1, second), fn, paper_preset::kSigns}, kScanTrials, false);
      const double gain = metric_rate(t.modified_epsa, kFigureMetric).value - metric_rate(t.epsa, kFigureMetric).value;
      gains += (gains.empty() ? "" : " / ") + signed_fixed(100.0 * gain, 1);
    }
    return gains;
  };
  // |m(t) - m(t-1)| of a healthy static sensor is N(0, 2 sigma^2): two-sided beyond T2.
  v["t2_healthy_flag_pct"] = [&r] { return fixed(100.0 * std::erfc(r.preset().dsd_threshold_sigma / 2.0), 1); };
  v["pfa_pct"] = [&r] { return fixed(100.0 * r.preset().false_alarm_probability, 0); };
}

void add_table_values(ValueTable& v, const Reproduction& r) {
  const std::int64_t n = paper::kTableTrials;
  auto fault1 = [&r](int second) { return r.table_row(second).outcome.epsa.count(FaultClass::fault1); };
  auto paper_fault1 = [](int second) { return paper::kTable2[static_cast<std::size_t>(second - 2)].fault1; };
  for (int second : {2, 6, 7}) {
    v["t2_fault1_z_1" + std::to_string(second)] = [=] {
      return signed_fixed(z_counts(fault1(second), paper_fault1(second), n), 1);
    };
    v["t2_fault1_1" + std::to_string(second)] = [=] { return std::to_string(fault1(second)); };
  }
  v["t2_fault1_pooled_z"] = [=] {
    return signed_fixed(z_counts(fault1(2) + fault1(7), paper_fault1(2) + paper_fault1(7), 2 * n), 1);
  };
  auto isolated = [&r](int second, int sensor) {
    return r.table_row(second).outcome.epsa.isolated_by_sensor[static_cast<std::size_t>(sensor - 1)];
  };
  auto paper_isolated = [](int second, int sensor) {
    return *paper::kTable3[static_cast<std::size_t>(second - 2)].isolated[static_cast<std::size_t>(sensor - 1)];
  };
  v["t3_s1_13"] = [=] { return std::to_string(isolated(3, 1)); };
  v["t3_s1_16"] = [=] { return std::to_string(isolated(6, 1)); };
  // The mean of two counts, exact: a half stays a half.
  auto mean = [](std::int64_t a, std::int64_t b) {
    return fixed(0.5 * static_cast<double>(a + b), static_cast<int>((a + b) % 2));
  };
  v["t3_s1_mirror_mean"] = [=] { return mean(isolated(3, 1), isolated(6, 1)); };
  v["t3_wrong_mirror_mean"] = [=] { return mean(isolated(3, 2), isolated(6, 7)); };
  v["paper_t3_s1_mirror_mean"] = [=] { return mean(paper_isolated(3, 1), paper_isolated(6, 1)); };
  v["paper_t3_wrong_mirror_mean"] = [=] { return mean(paper_isolated(3, 2), paper_isolated(6, 7)); };
  // The paper's mirror columns that disagree beyond Monte Carlo error (stat.paper's z), in
  // standard errors: Table 2's fault 1 and Table 3's cells.
  v["paper_mirror_z_range"] = [=] {
    std::vector<double> z = {std::abs(z_counts(paper_fault1(2), paper_fault1(7), n)),
                             std::abs(z_counts(paper_fault1(3), paper_fault1(6), n))};
    for (int j = 2; j <= 7; ++j) z.push_back(std::abs(z_counts(paper_isolated(3, j), paper_isolated(6, 9 - j), n)));
    double low = std::numeric_limits<double>::infinity();
    double high = 0.0;
    for (double x : z) {
      if (x <= kBeyondMonteCarloZ) continue;
      low = std::min(low, x);
      high = std::max(high, x);
    }
    return fixed(std::floor(low), 0) + " to " + fixed(std::floor(high), 0);
  };
}

void add_misalignment_values(ValueTable& v, const Reproduction& r) {
  const std::int64_t n = paper::kTableTrials;
  // IMU 1 at 0.1 mrad, the misalignment table's first tilted IMU.
  auto imu1 = [&r, n](int second) {
    MonteCarloSettings s = r.preset();
    s.conditions.misalignment_mrad = 0.1;
    s.conditions.misalignment_seed = 1;
    return epsa_run(s, second, paper::kTableFaultToNoise, paper_preset::kSigns, n);
  };
  v["imu1_fault1_12_17"] = [=] {
    return std::to_string(imu1(2).count(FaultClass::fault1)) + " vs " +
           std::to_string(imu1(7).count(FaultClass::fault1));
  };
  v["imu1_s2_13_s7_16"] = [=] {
    return std::to_string(imu1(3).isolated_by_sensor[1]) + " vs " + std::to_string(imu1(6).isolated_by_sensor[6]);
  };
}

void add_quote_values(ValueTable& v, const Reproduction& r) {
  const paper::Quote fig8_epsa = quote("Fig. 8", 4, 4, Method::epsa, Quantity::isolation);
  const paper::Quote fig8_mepsa = quote("Fig. 8", 4, 4, Method::modified_epsa, Quantity::isolation);
  v["fig8_z_epsa"] = [=, &r] { return signed_fixed(quote_z(r, fig8_epsa), 1); };
  v["fig8_z_mepsa"] = [=, &r] { return signed_fixed(quote_z(r, fig8_mepsa), 1); };
  v["fig8_points_above"] = [=, &r] { return fixed(100.0 * figure_rate(r, 4, 4, Method::epsa) - fig8_epsa.percent, 0); };
  v["gain_14_fn4"] = [=, &r] { return signed_fixed(gain_points(r, 4, 4), 1); };
  v["gain_14_fn4_rounded"] = [=, &r] { return signed_fixed(gain_points(r, 4, 4), 0); };
  v["gain_14_fn5"] = [=, &r] { return signed_fixed(gain_points(r, 4, 5), 0); };
  v["gain_14_fn6"] = [=, &r] { return signed_fixed(gain_points(r, 4, 6), 0); };
  v["epsa_14_fn5_fn6_pct"] = [=, &r] {
    return range(100.0 * figure_rate(r, 4, 5, Method::epsa), 100.0 * figure_rate(r, 4, 6, Method::epsa), 0);
  };
  v["gain_12_range"] = [=, &r] {
    double low = 1e9, high = -1e9;
    for (double fn : {4.0, 5.0, 6.0}) {
      low = std::min(low, gain_points(r, 2, fn));
      high = std::max(high, gain_points(r, 2, fn));
    }
    return range(low, high, 0);
  };
  v["gain_12_fn5"] = [=, &r] { return signed_fixed(gain_points(r, 2, 5), 1); };
  v["gain_12_fn6"] = [=, &r] { return signed_fixed(gain_points(r, 2, 6), 1); };
  // At the lower false-alarm probability the scan tries, 10,000 trials as the scan.
  v["fig8_epsa_at_pfa005_pct"] = [=, &r] {
    MonteCarloSettings s = r.preset();
    s.false_alarm_probability = 0.05;
    return fixed(100.0 * metric_rate(epsa_run(s, 4, 4, paper_preset::kSigns, kScanTrials), kFigureMetric).value, 0);
  };
  v["fig9_detection_at_pfa005_pct"] = [=, &r] {
    MonteCarloSettings s = r.preset();
    s.false_alarm_probability = 0.05;
    const OutcomeTally t = epsa_run(s, 2, 5, paper_preset::kSigns, kScanTrials);
    return fixed(100.0 * share(t.detected(), t.trials), 1);
  };
  // The EPSA 1-4 curve's steepness around F/N 4, points per unit of F/N.
  v["fig8_slope_range"] = [=, &r] {
    const double below = 100.0 * (figure_rate(r, 4, 4, Method::epsa) - figure_rate(r, 4, 3, Method::epsa));
    const double above = 100.0 * (figure_rate(r, 4, 5, Method::epsa) - figure_rate(r, 4, 4, Method::epsa));
    return range(below, above, 0);
  };
  const paper::Quote epsa_of_det = quote("Fig. 10", 2, 5, Method::epsa, Quantity::isolation_of_detected);
  const paper::Quote mepsa_of_det = quote("Fig. 10", 2, 5, Method::modified_epsa, Quantity::isolation_of_detected);
  const paper::Quote mepsa_fn5 = quote("Fig. 10", 2, 5, Method::modified_epsa, Quantity::isolation);
  v["fig10_z_epsa_of_detected"] = [=, &r] { return signed_fixed(quote_z(r, epsa_of_det), 1); };
  v["fig10_z_mepsa_of_detected"] = [=, &r] { return signed_fixed(quote_z(r, mepsa_of_det), 1); };
  v["fig10_z_mepsa_fn5"] = [=, &r] { return signed_fixed(quote_z(r, mepsa_fn5), 1); };
  v["fig10_points_under"] = [=, &r] {
    return fixed(mepsa_fn5.percent - 100.0 * figure_rate(r, 2, 5, Method::modified_epsa), 0);
  };
  // The paper's own EPSA value at F/N 5 is its share of detected times its detection rate.
  v["paper_epsa_12_fn5_pct"] = [=, &r] {
    return fixed(epsa_of_det.percent * quote("Fig. 9", 2, 5, Method::epsa, Quantity::detected).percent / 100.0, 1);
  };
  v["paper_gain_12_fn5"] = [=, &r] {
    return signed_fixed(mepsa_fn5.percent - epsa_of_det.percent *
                                                quote("Fig. 9", 2, 5, Method::epsa, Quantity::detected).percent / 100.0,
                        1);
  };
  v["paper_gain_12_fn5_rounded"] = [=, &r] {
    return signed_fixed(mepsa_fn5.percent - epsa_of_det.percent *
                                                quote("Fig. 9", 2, 5, Method::epsa, Quantity::detected).percent / 100.0,
                        0);
  };
  v["paper_gain_14_fn4"] = [=, &r] {
    return signed_fixed(quote("Fig. 8", 4, 4, Method::modified_epsa, Quantity::isolation).percent -
                            quote("Fig. 8", 4, 4, Method::epsa, Quantity::isolation).percent,
                        0);
  };
  v["paper_gain_12_fn6"] = [=, &r] {
    return fixed(quote("Fig. 10", 2, 6, Method::modified_epsa, Quantity::isolation).percent -
                     quote("Fig. 10", 2, 6, Method::epsa, Quantity::isolation).percent,
                 0);
  };
  v["single_detected_fn5_pct"] = [=, &r] {
    const auto rows =
        run_sweep(MonteCarlo(r.preset()), fdi::SensorSet{0}, {5.0}, paper_preset::kSigns, paper::kSweepTrials, false);
    return fixed(100.0 * share(rows.front().outcome.epsa.detected(), rows.front().outcome.epsa.trials), 0);
  };
}

void add_false_alarm_values(ValueTable& v, const Reproduction& r) {
  auto fault_free = [&r] { return run_false_alarm(MonteCarlo(r.preset()), paper::kTableTrials); };
  v["psa_false_alarm_pct"] = [=] {
    const OutcomeTally t = fault_free().outcome.psa;
    return fixed(100.0 * share(t.any_isolated, t.trials), 1);
  };
  v["epsa_unclassified_pct"] = [=] {
    const OutcomeTally t = fault_free().outcome.epsa;
    return fixed(100.0 * share(t.count(FaultClass::unclassified), t.trials), 0);
  };
}

ValueTable value_table(const Reproduction& r) {
  ValueTable v;
  add_setting_values(v, r);
  add_table_values(v, r);
  add_misalignment_values(v, r);
  add_quote_values(v, r);
  add_false_alarm_values(v, r);
  return v;
}

}  // namespace

void write_reproduction_report(std::ostream& out, const std::string& template_path, int threads) {
  std::ifstream in(template_path);
  if (!in) throw std::runtime_error(template_path + ": cannot be read");
  const Reproduction r(threads);
  const std::map<std::string, std::function<void(std::ostream&)>> sections{
      {"settings", [&](std::ostream& o) { r.settings(o); }},
      {"pfa_scan", [&](std::ostream& o) { r.pfa_scan(o); }},
      {"t2_scan", [&](std::ostream& o) { r.t2_scan(o); }},
      {"motion_scan", [&](std::ostream& o) { r.motion_scan(o); }},
      {"table2", [&](std::ostream& o) { r.table2(o); }},
      {"table3", [&](std::ostream& o) { r.table3(o); }},
      {"symmetry", [&](std::ostream& o) { r.symmetry(o); }},
      {"metric", [&](std::ostream& o) { r.metric(o); }},
      {"quotes", [&](std::ostream& o) { r.quotes(o); }},
      {"improvement", [&](std::ostream& o) { r.improvement(o); }},
      {"false_alarm", [&](std::ostream& o) { r.false_alarm(o); }},
      {"misalignment", [&](std::ostream& o) { r.misalignment(o); }},
  };
  const ValueTable values = value_table(r);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  // Every placeholder is checked before any section runs, so a typo fails at once.
  for (bool write : {false, true}) {
    for (std::size_t n = 0; n < lines.size(); ++n) {
      const std::string& line = lines[n];
      const std::string where = template_path + ":" + std::to_string(n + 1);
      std::size_t pos = 0;
      while (true) {
        const std::size_t open = line.find("{{", pos);
        if (open == std::string::npos) {
          if (write) out << line.substr(pos);
          break;
        }
        const std::size_t close = line.find("}}", open);
        if (close == std::string::npos) throw std::runtime_error(where + ": '{{' without '}}'");
        const std::string name = line.substr(open + 2, close - open - 2);
        if (name.starts_with("v:")) {
          const auto value = values.find(name.substr(2));
          if (value == values.end()) throw std::runtime_error(where + ": unknown value {{" + name + "}}");
          if (write) out << line.substr(pos, open - pos) << value->second();
          pos = close + 2;
          continue;
        }
        const auto section = sections.find(name);
        if (section == sections.end()) throw std::runtime_error(where + ": unknown placeholder {{" + name + "}}");
        if (write) {
          out << line.substr(pos, open - pos);
          section->second(out);
        }
        pos = close + 2;
      }
      if (write) out << '\n';
    }
  }
}

}  // namespace rimu::mc
