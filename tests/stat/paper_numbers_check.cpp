// The reproduction checked against the seed paper's own printed numbers (issue 15 item 3):
// every cell of paper_numbers.csv (Tables 2-3 and the figure quotes) against `rimu-mc
// --paper`'s code, run at the paper's trial counts (10,000 per pair at F/N 10, 1,000 per F/N
// point: a second in all, so no reduction is needed). A cell fits when its z, the difference
// over the binomial standard error of the paper's count and ours combined, is within --z
// (default 3.29: two-sided 1e-3 per cell), or its bound holds. The cells of
// paper_deviations.csv must not fit, beyond --z on the side recorded: a deviation that
// disappears fails too, so the list cannot go stale. Also cross-checks this transcription
// against tools/mc/paper_reference.hpp's, which the report uses. Exit 0 pass, 1 fail, 2 usage.
//
//   paper_numbers_check PAPER_NUMBERS.csv PAPER_DEVIATIONS.csv [--z Z]

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "tools/mc/experiments.hpp"
#include "tools/mc/paper_preset.hpp"
#include "tools/mc/paper_reference.hpp"

namespace {

using rimu::fdi::FaultClass;
using rimu::fdi::Method;
using rimu::mc::OutcomeTally;
using rimu::mc::ScenarioRow;

constexpr double kDefaultZ = 3.29;
constexpr double kAngleDigits = 0.005;  // Table 2 prints two decimals

struct Cell {
  std::string id, source, seed_line, pair, method_name, quantity, bound, words;
  double fn = 0.0, value = 0.0;
  std::int64_t paper_trials = 0;
  Method method = Method::epsa;
};

struct Deviation {
  double measured_z = 0.0;
  std::string why;
};

std::vector<std::string> split(const std::string& line, std::size_t fields, const std::string& where) {
  std::vector<std::string> out;
  std::size_t pos = 0;
  while (out.size() + 1 < fields) {
    const std::size_t comma = line.find(',', pos);
    if (comma == std::string::npos)
      throw std::runtime_error(where + ": expected " + std::to_string(fields) + " fields");
    out.push_back(line.substr(pos, comma - pos));
    pos = comma + 1;
  }
  std::string last = line.substr(pos);  // the free text, quoted because it may hold commas
  if (last.size() >= 2 && last.front() == '"' && last.back() == '"') last = last.substr(1, last.size() - 2);
  out.push_back(last);
  return out;
}

// The data lines of a CSV (comments and the header row skipped), each with its "file:line".
std::vector<std::pair<std::string, std::string>> data_lines(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  std::vector<std::pair<std::string, std::string>> lines;
  int n = 0;
  bool header = true;
  for (std::string line; std::getline(in, line);) {
    ++n;
    if (line.empty() || line.front() == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    lines.emplace_back(path + ":" + std::to_string(n), line);
  }
  return lines;
}

double number(const std::string& text, const std::string& where) {
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty()) throw std::runtime_error(where + ": '" + text + "' is not a number");
  return value;
}

std::vector<Cell> read_cells(const std::string& path) {
  std::vector<Cell> cells;
  for (const auto& [where, line] : data_lines(path)) {
    const auto f = split(line, 11, where);
    Cell c{f[0], f[1], f[2], f[3], f[5], f[6], f[7], f[10]};
    c.fn = number(f[4], where);
    c.value = number(f[8], where);
    c.paper_trials = static_cast<std::int64_t>(number(f[9], where));
    if (!rimu::fdi::parse_method(c.method_name, c.method)) throw std::runtime_error(where + ": method '" + f[5] + "'");
    cells.push_back(c);
  }
  return cells;
}

std::map<std::string, Deviation> read_deviations(const std::string& path) {
  std::map<std::string, Deviation> deviations;
  for (const auto& [where, line] : data_lines(path)) {
    const auto f = split(line, 3, where);
    deviations[f[0]] = {number(f[1], where), f[2]};
  }
  return deviations;
}

std::string fixed(double x, int decimals) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", decimals, x);
  return text;
}

// Our runs, at the paper's own trial counts and the --paper preset, made on first use.
class OurRuns {
 public:
  OurRuns() {
    settings_.false_alarm_probability = rimu::mc::paper_preset::kFalseAlarmProbability;
    settings_.dsd_threshold_sigma = rimu::mc::paper_preset::kDsdThresholdSigma;
    settings_.conditions.sigma_mps2 = rimu::mc::paper_preset::kSigmaMps2;
    settings_.conditions.motion_sigma_mps2 = rimu::mc::paper_preset::kMotionSigmaMps2;
  }

  // Cells at 10,000 trials come from the tables' run (F/N 10), the others from a sweep.
  const ScenarioRow& row(const Cell& c) {
    const int second = c.pair.size() == 3 ? c.pair[2] - '0' : 0;
    if (c.pair.size() != 3 || c.pair.substr(0, 2) != "1-" || second < 2 || second > 7) {
      throw std::runtime_error(c.id + ": pair '" + c.pair + "' is not one of 1-2 .. 1-7");
    }
    const rimu::fdi::SensorSet faulty{0, second - 1};
    if (c.paper_trials == rimu::mc::paper::kTableTrials) {
      if (table_.empty()) {
        table_ = rimu::mc::run_pair_table(rimu::mc::MonteCarlo(settings_), rimu::mc::paper::kTableFaultToNoise,
                                          rimu::mc::paper_preset::kSigns, c.paper_trials, false);
      }
      return find(table_, faulty, rimu::mc::paper::kTableFaultToNoise, c.id);
    }
    auto& sweep = sweeps_[second];
    if (sweep.empty()) {
      sweep = rimu::mc::run_sweep(rimu::mc::MonteCarlo(settings_), faulty, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10},
                                  rimu::mc::paper_preset::kSigns, rimu::mc::paper::kSweepTrials, false);
    }
    return find(sweep, faulty, c.fn, c.id);
  }

 private:
  static const ScenarioRow& find(const std::vector<ScenarioRow>& rows, rimu::fdi::SensorSet faulty, double fn,
                                 const std::string& id) {
    for (const ScenarioRow& r : rows) {
      if (r.scenario.faulty == faulty && r.scenario.fault_to_noise == fn) return r;
    }
    throw std::runtime_error(id + ": no run at F/N " + fixed(fn, 1) + " (the sweep covers F/N 1..10)");
  }

  rimu::mc::MonteCarloSettings settings_;
  std::vector<ScenarioRow> table_;
  std::map<int, std::vector<ScenarioRow>> sweeps_;
};

struct Share {
  std::int64_t hits = 0;
  std::int64_t of = 0;
};

Share our_share(const Cell& c, const OutcomeTally& t) {
  const std::string& q = c.quantity;
  if (q == "count_fault1") return {t.count(FaultClass::fault1), t.trials};
  if (q == "count_fault2" || q == "fault2_share") return {t.count(FaultClass::fault2), t.trials};
  if (q == "count_fault3") return {t.count(FaultClass::fault3), t.trials};
  if (q.starts_with("count_isolated_s") && q.size() == 17) {
    return {t.isolated_by_sensor[static_cast<std::size_t>(q[16] - '1')], t.trials};
  }
  if (q == "detected") return {t.detected(), t.trials};
  if (q == "pair_isolated") return {t.exact_isolated, t.trials};
  if (q == "isolated_first") return {t.first_isolated, t.trials};
  if (q == "isolated_first_of_detected") return {t.first_isolated, t.detected()};
  throw std::runtime_error(c.id + ": unknown quantity '" + q + "'");
}

// The deviation of ours from the paper's in standard errors of the difference, both runs'.
double z_of(double ours, std::int64_t our_trials, double theirs, std::int64_t their_trials) {
  if (ours == theirs) return 0.0;
  const double var = ours * (1.0 - ours) / static_cast<double>(our_trials) +
                     theirs * (1.0 - theirs) / static_cast<double>(their_trials);
  if (var <= 0.0) return ours > theirs ? INFINITY : -INFINITY;
  return (ours - theirs) / std::sqrt(var);
}

struct Verdict {
  std::string ours;
  double z = 0.0;
  bool fits = false;
};

Verdict judge(const Cell& c, OurRuns& runs, double z_max) {
  const ScenarioRow& row = runs.row(c);
  if (c.quantity == "angle_deg") {
    const double diff = row.fault_direction_angle_deg - c.value;
    return {fixed(row.fault_direction_angle_deg, 3), diff / kAngleDigits, std::abs(diff) <= kAngleDigits};
  }
  const OutcomeTally& t = row.outcome.of(c.method);
  const bool is_count = c.quantity.starts_with("count_");
  const double theirs = is_count ? c.value / static_cast<double>(c.paper_trials) : c.value / 100.0;
  if (c.quantity == "count_isolated_s1_or_s7") {
    // The one 1-7 count the extraction kept may be either row: the nearer one is compared.
    const double z1 = z_of(static_cast<double>(t.isolated_by_sensor[0]) / static_cast<double>(t.trials), t.trials,
                           theirs, c.paper_trials);
    const double z7 = z_of(static_cast<double>(t.isolated_by_sensor[6]) / static_cast<double>(t.trials), t.trials,
                           theirs, c.paper_trials);
    const double z = std::abs(z1) < std::abs(z7) ? z1 : z7;
    return {std::to_string(t.isolated_by_sensor[0]) + " / " + std::to_string(t.isolated_by_sensor[6]), z,
            std::abs(z) <= z_max};
  }
  const Share s = our_share(c, t);
  if (s.of == 0) return {"none detected", -INFINITY, false};
  const double ours = static_cast<double>(s.hits) / static_cast<double>(s.of);
  const double z = z_of(ours, s.of, theirs, c.paper_trials);
  const std::string shown = is_count ? std::to_string(s.hits) : fixed(100.0 * ours, 1) + " %";
  if (c.bound == "equal") return {shown, z, std::abs(z) <= z_max};
  if (c.bound == "at_most" || c.bound == "below") return {shown, z, z <= z_max};
  if (c.bound == "at_least") return {shown, z, z >= -z_max};
  throw std::runtime_error(c.id + ": unknown bound '" + c.bound + "'");
}

// The report's transcription (tools/mc/paper_reference.hpp) must say what this file says.
std::vector<std::string> transcription_mismatches(const std::vector<Cell>& cells) {
  std::map<std::string, double> by_id;
  for (const Cell& c : cells) by_id[c.id] = c.value;
  std::vector<std::string> mismatches;
  const auto expect = [&](const std::string& id, double header_value) {
    if (!by_id.contains(id)) {
      mismatches.push_back(id + ": in paper_reference.hpp, not in this file");
    } else if (by_id.at(id) != header_value) {
      mismatches.push_back(id + ": " + fixed(by_id.at(id), 2) + " here, " + fixed(header_value, 2) +
                           " in paper_reference.hpp");
    }
  };
  for (const auto& col : rimu::mc::paper::kTable2) {
    const std::string pair = "1-" + std::to_string(col.second_sensor);
    expect("t2.angle." + pair, col.angle_deg);
    expect("t2.fault1." + pair, col.fault1);
    expect("t2.fault2." + pair, col.fault2);
    expect("t2.fault3." + pair, col.fault3);
  }
  for (const auto& col : rimu::mc::paper::kTable3) {
    for (std::size_t k = 0; k < col.isolated.size(); ++k) {
      if (!col.isolated[k]) continue;
      expect("t3.s" + std::to_string(k + 1) + ".1-" + std::to_string(col.second_sensor), *col.isolated[k]);
    }
  }
  expect("t3.s1_or_s7.1-7", rimu::mc::paper::kTable3Pair17Survivor);
  return mismatches;
}

int run(const std::string& numbers_path, const std::string& deviations_path, double z_max) {
  const std::vector<Cell> cells = read_cells(numbers_path);
  const std::map<std::string, Deviation> deviations = read_deviations(deviations_path);
  OurRuns runs;
  int failures = 0;
  std::map<std::string, bool> seen;
  std::cout << "cell | seed line | paper | ours | z | verdict\n";
  for (const Cell& c : cells) {
    const Verdict v = judge(c, runs, z_max);
    const auto listed = deviations.find(c.id);
    seen[c.id] = true;
    std::string verdict = v.fits ? "fits" : "DOES NOT FIT";
    bool ok = v.fits;
    if (listed != deviations.end()) {
      const bool same_side = (v.z > 0) == (listed->second.measured_z > 0);
      ok = !v.fits && same_side;
      verdict = ok ? "expected deviation (listed z " + fixed(listed->second.measured_z, 1) + ")"
                   : "LISTED AS A DEVIATION (z " + fixed(listed->second.measured_z, 1) +
                         ") BUT NOW FITS OR CHANGED SIDE: the list is stale";
    }
    failures += ok ? 0 : 1;
    std::cout << c.id << " | " << c.seed_line << " | " << (c.bound == "equal" ? "" : c.bound + " ") << c.value << " | "
              << v.ours << " | " << fixed(v.z, 2) << " | " << verdict << "\n";
  }
  for (const auto& [id, d] : deviations) {
    if (!seen.contains(id)) {
      std::cout << id << ": listed in " << deviations_path << " but not a cell of " << numbers_path << "\n";
      ++failures;
    }
  }
  for (const std::string& m : transcription_mismatches(cells)) {
    std::cout << "transcription mismatch: " << m << "\n";
    ++failures;
  }
  std::cout << cells.size() << " cells, " << deviations.size() << " expected deviations, |z| <= " << z_max << " fits; "
            << failures << " failure(s)\n";
  return failures == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 && !(argc == 5 && std::string(argv[3]) == "--z")) {
    std::cerr << "usage: paper_numbers_check PAPER_NUMBERS.csv PAPER_DEVIATIONS.csv [--z Z]\n";
    return 2;
  }
  try {
    return run(argv[1], argv[2], argc == 5 ? number(argv[4], "--z") : kDefaultZ);
  } catch (const std::exception& e) {
    std::cerr << "paper_numbers_check: " << e.what() << "\n";
    return 2;
  }
}
