// The CI guard of docs/fdi.md section 4's targets (issue 15 item 3): one row of the online
// targets, `rimu-mc online`'s code run at a reduced trial count, judged by one-sided
// Clopper-Pearson bounds (binomial_bound.hpp), or the healthy run's false-isolation rate.
// tests/stat/online_targets.csv lists the rows CTest runs; exit 0 pass, 1 fail, 2 usage.
//
//   online_targets_check --pair I-J|I --fn F --horizon H --trials N --goal P [--wrong-at-most Q]
//                        [--manoeuvre A] [--bias-walk W] [--alpha A] [--seed S]
//   online_targets_check --healthy --epochs N --rate-at-most R [--manoeuvre A] [--timing-error S]
//                        [--alpha A] [--seed S]

#include <cstdio>
#include <iostream>
#include <map>
#include <stdexcept>
#include <string>

#include "tests/stat/binomial_bound.hpp"
#include "tools/mc/argument_parsing.hpp"
#include "tools/mc/online_experiment.hpp"

namespace {

using rimu::mc::parse_number;

constexpr double kDefaultAlpha = 1e-3;
constexpr int kSensorCount = 7;
// The healthy row's power is quoted at ten times the goal's rate: 10^6 epochs cannot see less.
constexpr double kHealthyAlternativeFactor = 10.0;

std::string percent(double share) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2f %%", 100.0 * share);
  return text;
}

std::string general(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", x);
  return text;
}

double share(std::int64_t count, std::int64_t of) { return static_cast<double>(count) / static_cast<double>(of); }

std::map<std::string, std::string> parse_options(int argc, char** argv) {
  std::map<std::string, std::string> options;
  for (int i = 1; i < argc; ++i) {
    const std::string name = argv[i];
    if (!name.starts_with("--")) throw rimu::mc::ArgumentError("'" + name + "': expected an option");
    if (name == "--healthy") {
      options[name] = "";
      continue;
    }
    if (i + 1 >= argc) throw rimu::mc::ArgumentError(name + ": needs a value");
    options[name] = argv[++i];
  }
  return options;
}

std::string required(const std::map<std::string, std::string>& o, const std::string& name) {
  const auto it = o.find(name);
  if (it == o.end()) throw rimu::mc::ArgumentError(name + ": required");
  return it->second;
}

std::int64_t count_option(const std::map<std::string, std::string>& o, const std::string& name) {
  const double value = parse_number(name, required(o, name));
  if (!(value >= 1.0 && value <= 1e12) || value != static_cast<double>(static_cast<std::int64_t>(value))) {
    throw rimu::mc::ArgumentError(name + " '" + o.at(name) + "': expected a whole number of at least 1");
  }
  return static_cast<std::int64_t>(value);
}

double number_or(const std::map<std::string, std::string>& o, const std::string& name, double fallback) {
  const auto it = o.find(name);
  return it == o.end() ? fallback : parse_number(name, it->second);
}

rimu::mc::OnlineSettings settings_from(const std::map<std::string, std::string>& o) {
  rimu::mc::OnlineSettings s;
  s.engine.detector = rimu::fdi::DetectorKind::sequential;
  s.manoeuvre_mps2 = number_or(o, "--manoeuvre", 0.0);
  s.bias_walk_mps2_per_sqrt_s = number_or(o, "--bias-walk", 0.0);
  s.timing_error_s = number_or(o, "--timing-error", 0.0);
  if (o.contains("--seed")) s.seed = static_cast<std::uint64_t>(count_option(o, "--seed"));
  if (o.contains("--horizon")) s.horizon_epochs = static_cast<int>(count_option(o, "--horizon"));
  s.threads = 1;  // CTest runs the rows side by side
  return s;
}

std::string conditions(const rimu::mc::OnlineSettings& s) {
  std::string text = s.manoeuvre_mps2 > 0.0 ? "manoeuvre " + general(s.manoeuvre_mps2) : "at rest";
  if (s.bias_walk_mps2_per_sqrt_s > 0.0) text += ", bias walk " + general(s.bias_walk_mps2_per_sqrt_s);
  if (s.timing_error_s > 0.0) text += ", timing error " + general(s.timing_error_s) + " s reported";
  return text;
}

// One line per goal: the verdict, the bound, and what the test can and cannot see.
bool report(const std::string& goal, const rimu::stat::BinomialVerdict& v, std::int64_t trials, bool at_least) {
  std::cout << "  " << goal << ": Clopper-Pearson " << (at_least ? "upper" : "lower") << " bound "
            << (v.alternative < 1e-3 ? general(v.bound) : percent(v.bound)) << (v.passes ? " -> pass" : " -> FAIL")
            << " (fails at " << (at_least ? "<= " : ">= ") << v.failing_count << " of " << trials
            << "; false-fail probability " << general(v.false_fail_probability) << " at the goal; power "
            << general(v.power) << " at " << general(v.alternative) << ")\n";
  return v.passes;
}

bool check_fault_row(const std::map<std::string, std::string>& o, double alpha) {
  const rimu::mc::OnlineSettings s = settings_from(o);
  const rimu::fdi::SensorSet faulty = rimu::mc::parse_faulty_set("--pair", required(o, "--pair"), kSensorCount);
  const double fn = parse_number("--fn", required(o, "--fn"));
  const std::int64_t trials = count_option(o, "--trials");
  const double goal = parse_number("--goal", required(o, "--goal"));
  const rimu::mc::OnlineRow row = rimu::mc::run_online(s, faulty, fn, rimu::mc::FaultSigns::same, trials);
  std::cout << "sequential, pair " << required(o, "--pair") << " at F/N " << general(fn) << ", " << conditions(s)
            << ", horizon " << s.horizon_epochs << ": " << row.isolated_within_horizon << " of " << trials
            << " exactly isolated (" << percent(share(row.isolated_within_horizon, trials)) << "), "
            << row.false_isolations << " wrong (" << percent(share(row.false_isolations, trials)) << ")\n";
  // The power is quoted where the shortfall from the goal is twice what it may be.
  bool ok = report("exactly isolated >= " + percent(goal),
                   rimu::stat::judge(rimu::stat::AtLeastTest{goal, alpha}, row.isolated_within_horizon, trials,
                                     1.0 - 2.0 * (1.0 - goal)),
                   trials, true);
  if (o.contains("--wrong-at-most")) {
    const double wrong = parse_number("--wrong-at-most", o.at("--wrong-at-most"));
    ok = report("wrong <= " + percent(wrong),
                rimu::stat::judge(rimu::stat::AtMostTest{wrong, alpha}, row.false_isolations, trials, 2.0 * wrong),
                trials, false) &&
         ok;
  }
  return ok;
}

bool check_healthy(const std::map<std::string, std::string>& o, double alpha) {
  const rimu::mc::OnlineSettings s = settings_from(o);
  const std::int64_t epochs = count_option(o, "--epochs");
  const double rate = parse_number("--rate-at-most", required(o, "--rate-at-most"));
  const rimu::mc::HealthyRow row = rimu::mc::run_online_healthy(s, epochs);
  std::cout << "sequential, healthy, " << conditions(s) << ": " << row.false_isolations << " false isolations in "
            << epochs << " epochs; 95 % upper bound "
            << general(rimu::stat::upper_bound(row.false_isolations, epochs, 0.95)) << " per epoch\n";
  return report("false isolations <= " + general(rate) + " per epoch",
                rimu::stat::judge(rimu::stat::AtMostTest{rate, alpha}, row.false_isolations, epochs,
                                  kHealthyAlternativeFactor * rate),
                epochs, false);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const auto options = parse_options(argc, argv);
    const double alpha = number_or(options, "--alpha", kDefaultAlpha);
    const bool ok = options.contains("--healthy") ? check_healthy(options, alpha) : check_fault_row(options, alpha);
    return ok ? 0 : 1;
  } catch (const std::invalid_argument& e) {
    std::cerr << "online_targets_check: " << e.what() << "\n";
    return 2;
  }
}
