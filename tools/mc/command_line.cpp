#include "tools/mc/command_line.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <exception>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>

#include "fdi/configuration_error.hpp"
#include "tools/mc/argument_parsing.hpp"
#include "tools/mc/experiments.hpp"
#include "tools/mc/online_experiment.hpp"
#include "tools/mc/paper_preset.hpp"
#include "tools/mc/paper_reference.hpp"
#include "tools/mc/report_format.hpp"
#include "tools/mc/reproduction_report.hpp"

namespace rimu::mc {
namespace {

constexpr std::int64_t kMaxTrials = 1'000'000'000;
constexpr int kMaxThreads = 256;
constexpr int kSensorCount = fdi::Geometry::kPaperSensorCount;

struct Command {
  std::string_view name;
  std::string_view summary;
  std::string_view usage;
};

constexpr std::string_view kSettingsUsage =
    "[--paper] [--trials N] [--pfa P] [--t2 K] [--sigma S] [--motion S] [--misalignment MRAD] [--imu-seed N] "
    "[--signs same|opposite|random] [--seed N] [--threads N]";

constexpr std::array<Command, 7> kCommands{{
    {"table2", "EPSA's classification of the double faults 1-2 .. 1-7 (paper Table 2)",
     "[--fn F] [--method psa|epsa|modified-epsa] [--csv]"},
    {"table3", "how often each sensor is isolated for the double faults 1-2 .. 1-7 (paper Table 3)",
     "[--fn F] [--method psa|epsa|modified-epsa] [--csv]"},
    {"sweep", "detection and isolation rates over an F/N range (paper Figs. 5, 7-10)",
     "--pair I-J|I [--fn A:B[:STEP]] [--method psa|epsa|modified-epsa] [--csv]"},
    {"false-alarm", "fault-free trials: how often each method isolates a sensor",
     "[--method psa|epsa|modified-epsa] [--csv]"},
    {"report", "docs/reproduction.md: a template with every comparison against the paper filled in",
     "--template FILE [--threads N]"},
    {"paper-quotes", "the values the paper quotes from its figures and text, as CSV (the plots' markers)", ""},
    {"online", "the online health engine epoch by epoch: isolation within a horizon, latency, false isolations",
     "(--pair I-J|I --fn F [--horizon H] [--warmup W] | --healthy [--epochs N]) [--method "
     "epsa|modified-epsa|sequential] "
     "[--persistence K/N] [--margin M] [--pair-penalty P] [--trials N] [--pfa P] [--t2 K] [--sigma S] [--manoeuvre A] "
     "[--bias-walk Q] [--timing-error S] [--unreported-alignment] "
     "[--signs same|opposite|random] "
     "[--seed N] [--threads N] [--csv]"},
}};

std::string usage_text(std::string_view command) {
  std::string text;
  for (const Command& c : kCommands) {
    if (!command.empty() && c.name != command) continue;
    text += std::string(text.empty() ? "usage: " : "       ") + "rimu-mc " + std::string(c.name) +
            (c.usage.empty() ? "" : " " + std::string(c.usage)) +
            (c.name == "report" || c.name == "paper-quotes" || c.name == "online" ? ""
                                                                                  : " " + std::string(kSettingsUsage)) +
            "\n";
  }
  text += "Run 'rimu-mc <command> --help' for what each option means.\n";
  return text;
}

// Every option is taken as text and checked here, so each message names the option and the
// value in the same words, whatever the type.
struct OptionText {
  std::string trials, seed, threads, pfa, t2, sigma, motion, misalignment, imu_seed, signs, method, fn, pair,
      template_path, horizon, warmup, epochs, persistence, manoeuvre, margin, pair_penalty, bias_walk, timing_error;
  bool csv = false;
  bool paper = false;
  bool healthy = false;
  bool unreported_alignment = false;
};

struct OptionHandles {
  CLI::Option* pfa = nullptr;
  CLI::Option* t2 = nullptr;
  CLI::Option* sigma = nullptr;
  CLI::Option* motion = nullptr;
  CLI::Option* misalignment = nullptr;
  CLI::Option* signs = nullptr;
  CLI::Option* method = nullptr;
  CLI::Option* fn = nullptr;
  CLI::Option* trials = nullptr;
};

std::int64_t parse_integer(std::string_view option, const std::string& text, std::int64_t low, std::int64_t high) {
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) {
    throw ArgumentError(std::string(option) + " '" + text + "': not an integer");
  }
  if (value < low || value > high) {
    throw ArgumentError(std::string(option) + " '" + text + "': must be between " + std::to_string(low) + " and " +
                        std::to_string(high));
  }
  return value;
}

std::uint64_t parse_seed(std::string_view option, const std::string& text) {
  std::uint64_t value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) {
    throw ArgumentError(std::string(option) + " '" + text + "': not a non-negative 64-bit integer");
  }
  return value;
}

void add_settings(CLI::App& sub, OptionText& o, OptionHandles& h, bool has_fn, bool has_method) {
  sub.add_flag("--paper", o.paper,
               "the reproduction preset: the paper's unprinted settings as docs/reproduction.md found them");
  h.trials = sub.add_option("--trials", o.trials, "trials per scenario (per pair, per F/N point)");
  sub.add_option("--seed", o.seed, "random seed; a seed gives the same output on any thread count");
  sub.add_option("--threads", o.threads, "worker threads (default: every core)");
  h.pfa = sub.add_option("--pfa", o.pfa,
                         "false-alarm probability per parity group, sets the chi-square thresholds, in (0, 1)");
  h.t2 = sub.add_option("--t2", o.t2, "Modified-EPSA's DSD threshold T2, in sensor sigmas");
  h.sigma = sub.add_option("--sigma", o.sigma, "white noise of every sensor, m/s^2");
  h.motion =
      sub.add_option("--motion", o.motion, "sigma of the specific-force change between t-1 and t, m/s^2 per axis");
  h.misalignment = sub.add_option("--misalignment", o.misalignment,
                                  "sigma of each sensor's axis tilt, mrad (eq. 1's M); the FDI keeps the nominal axes");
  sub.add_option("--imu-seed", o.imu_seed, "which misaligned IMU: the seed of the fixed tilts (default 1)");
  h.signs = sub.add_option("--signs", o.signs, "fault signs: same, opposite (first sensor high, other low) or random");
  if (has_fn) h.fn = sub.add_option("--fn", o.fn, "fault-to-noise ratio F/N (sweep: A:B or A:B:STEP)");
  if (has_method) h.method = sub.add_option("--method", o.method, "psa, epsa or modified-epsa");
  sub.add_flag("--csv", o.csv, "CSV with a header row instead of a table");
}

int thread_count(const OptionText& o) {
  const auto cores = static_cast<std::int64_t>(std::max(1U, std::thread::hardware_concurrency()));
  return static_cast<int>(o.threads.empty() ? std::min<std::int64_t>(cores, kMaxThreads)
                                            : parse_integer("--threads", o.threads, 1, kMaxThreads));
}

struct Resolved {
  MonteCarloSettings settings;
  FaultSigns signs = FaultSigns::same;
  std::int64_t trials = 0;
};

Resolved resolve_settings(const OptionText& o, const OptionHandles& h, std::int64_t default_trials) {
  Resolved r;
  MonteCarloSettings& s = r.settings;
  if (o.paper) {
    s.false_alarm_probability = paper_preset::kFalseAlarmProbability;
    s.dsd_threshold_sigma = paper_preset::kDsdThresholdSigma;
    s.conditions.sigma_mps2 = paper_preset::kSigmaMps2;
    s.conditions.motion_sigma_mps2 = paper_preset::kMotionSigmaMps2;
    r.signs = paper_preset::kSigns;
  }
  // An option given explicitly overrides the preset.
  if (h.pfa->count() > 0) {
    s.false_alarm_probability = parse_number("--pfa", o.pfa);
    if (!(s.false_alarm_probability > 0.0 && s.false_alarm_probability < 1.0)) {
      throw ArgumentError("--pfa '" + o.pfa + "': a false-alarm probability must lie strictly between 0 and 1");
    }
  }
  if (h.t2->count() > 0) {
    s.dsd_threshold_sigma = parse_number("--t2", o.t2);
    if (s.dsd_threshold_sigma < 0.0) throw ArgumentError("--t2 '" + o.t2 + "': T2 must not be negative");
  }
  if (h.sigma->count() > 0) {
    s.conditions.sigma_mps2 = parse_number("--sigma", o.sigma);
    if (!(s.conditions.sigma_mps2 > 0.0)) throw ArgumentError("--sigma '" + o.sigma + "': sigma must be positive");
  }
  if (h.motion->count() > 0) {
    s.conditions.motion_sigma_mps2 = parse_number("--motion", o.motion);
    if (s.conditions.motion_sigma_mps2 < 0.0) throw ArgumentError("--motion '" + o.motion + "': must not be negative");
  }
  if (h.misalignment->count() > 0) {
    s.conditions.misalignment_mrad = parse_number("--misalignment", o.misalignment);
    if (s.conditions.misalignment_mrad < 0.0) {
      throw ArgumentError("--misalignment '" + o.misalignment + "': must not be negative");
    }
  }
  if (!o.imu_seed.empty()) s.conditions.misalignment_seed = parse_seed("--imu-seed", o.imu_seed);
  if (h.signs->count() > 0 && !parse_fault_signs(o.signs, r.signs)) {
    throw ArgumentError("--signs '" + o.signs + "': expected same, opposite or random");
  }
  r.trials = o.trials.empty() ? default_trials : parse_integer("--trials", o.trials, 1, kMaxTrials);
  if (!o.seed.empty()) s.seed = parse_seed("--seed", o.seed);
  s.threads = thread_count(o);
  return r;
}

std::vector<fdi::Method> resolve_methods(const OptionText& o, const OptionHandles& h,
                                         std::vector<fdi::Method> fallback) {
  if (h.method == nullptr || h.method->count() == 0) return fallback;
  fdi::Method m{};
  if (!fdi::parse_method(o.method, m))
    throw ArgumentError("--method '" + o.method + "': expected psa, epsa or modified-epsa");
  return {m};
}

bool needs_psa(const std::vector<fdi::Method>& methods) {
  return std::find(methods.begin(), methods.end(), fdi::Method::psa) != methods.end();
}

double single_fn(const OptionText& o, const OptionHandles& h) {
  if (h.fn->count() == 0) return paper::kTableFaultToNoise;
  const double fn = parse_number("--fn", o.fn);
  if (fn < 0.0) throw ArgumentError("--fn '" + o.fn + "': F/N must not be negative");
  return fn;
}

void add_online_options(CLI::App& sub, OptionText& o) {
  sub.add_option("--pair", o.pair, "the faulty sensors, 1-based: I-J for a double fault, I for a single one");
  sub.add_option("--fn", o.fn, "fault-to-noise ratio F/N of the step fault");
  sub.add_option("--horizon", o.horizon,
                 "epochs after onset within which the faulty set must be isolated (default 50)");
  sub.add_option("--warmup", o.warmup, "healthy epochs before the onset (default 100)");
  sub.add_flag("--healthy", o.healthy, "fault-free flights instead: count false isolations");
  sub.add_option("--epochs", o.epochs, "healthy epochs in all, with --healthy (default 10^7)");
  sub.add_option("--method", o.method, "epsa, modified-epsa or sequential (default: all three)");
  sub.add_option("--persistence", o.persistence,
                 "k/n: epsa and modified-epsa latch a sensor named in k of the last n epochs (default 3/5)");
  sub.add_option("--trials", o.trials, "fault trials (default 1000)");
  sub.add_option("--pfa", o.pfa, "per-epoch core's false-alarm probability per parity group, in (0, 1)");
  sub.add_option("--t2", o.t2, "Modified-EPSA's DSD threshold T2, in sensor sigmas");
  sub.add_option("--sigma", o.sigma, "white noise of every sensor, m/s^2");
  sub.add_option("--manoeuvre", o.manoeuvre,
                 "amplitude of a smooth manoeuvre on each axis, m/s^2 (default 0: at rest)");
  // The defaults printed are the detector's own, so the help cannot drift from them.
  const fdi::SequentialSettings defaults;
  const auto number = [](double x) {
    std::ostringstream s;
    s << x;
    return s.str();
  };
  sub.add_option("--bias-walk", o.bias_walk,
                 "each sensor's bias random walk, m/s^2/sqrt(s) (default 0; rimu-sim's healthy scenarios: 2e-4)");
  sub.add_option(
      "--timing-error", o.timing_error,
      "the alignment's timing error, s rms, times the signal's slope; reported as alignment sigma (default 0)");
  sub.add_flag("--unreported-alignment", o.unreported_alignment,
               "with --timing-error: the readings carry no alignment sigma (the detector takes it for sensor noise)");
  sub.add_option("--margin", o.margin,
                 "sequential: unexplained parity by which the isolated set must beat every other (default " +
                     number(defaults.decision_margin) + ")");
  sub.add_option(
      "--pair-penalty", o.pair_penalty,
      "sequential: extra unexplained parity charged to a pair (default " + number(defaults.pair_penalty) + ")");
  sub.add_option("--signs", o.signs, "fault signs: same, opposite (first sensor high, other low) or random");
  sub.add_option("--seed", o.seed, "random seed; a seed gives the same output on any thread count");
  sub.add_option("--threads", o.threads, "worker threads (default: every core)");
  sub.add_flag("--csv", o.csv, "CSV with a header row instead of a table");
}

void run_online_command(const OptionText& o, std::ostream& text) {
  OnlineSettings s;
  if (!o.pfa.empty()) {
    s.engine.epsa.false_alarm_probability = parse_number("--pfa", o.pfa);
    if (!(s.engine.epsa.false_alarm_probability > 0.0 && s.engine.epsa.false_alarm_probability < 1.0)) {
      throw ArgumentError("--pfa '" + o.pfa + "': a false-alarm probability must lie strictly between 0 and 1");
    }
  }
  if (!o.t2.empty()) {
    s.engine.epsa.dsd_threshold_sigma = parse_number("--t2", o.t2);
    if (s.engine.epsa.dsd_threshold_sigma < 0.0) throw ArgumentError("--t2 '" + o.t2 + "': T2 must not be negative");
  }
  if (!o.sigma.empty()) {
    s.sigma_mps2 = parse_number("--sigma", o.sigma);
    if (!(s.sigma_mps2 > 0.0)) throw ArgumentError("--sigma '" + o.sigma + "': sigma must be positive");
  }
  if (!o.manoeuvre.empty()) {
    s.manoeuvre_mps2 = parse_number("--manoeuvre", o.manoeuvre);
    if (s.manoeuvre_mps2 < 0.0) throw ArgumentError("--manoeuvre '" + o.manoeuvre + "': must not be negative");
  }
  if (!o.bias_walk.empty()) {
    s.bias_walk_mps2_per_sqrt_s = parse_number("--bias-walk", o.bias_walk);
    if (!(s.bias_walk_mps2_per_sqrt_s >= 0.0))
      throw ArgumentError("--bias-walk '" + o.bias_walk + "': must not be negative");
  }
  if (!o.timing_error.empty()) {
    s.timing_error_s = parse_number("--timing-error", o.timing_error);
    if (!(s.timing_error_s >= 0.0 && s.timing_error_s < 1.0))
      throw ArgumentError("--timing-error '" + o.timing_error + "': seconds, at least 0 and below 1");
  }
  s.report_alignment = !o.unreported_alignment;
  if (!o.persistence.empty()) {
    const auto slash = o.persistence.find('/');
    if (slash == std::string::npos)
      throw ArgumentError("--persistence '" + o.persistence + "': expected k/n, e.g. 3/5");
    s.engine.persistence_k = static_cast<int>(parse_integer("--persistence", o.persistence.substr(0, slash), 1, 64));
    s.engine.persistence_n = static_cast<int>(parse_integer("--persistence", o.persistence.substr(slash + 1), 1, 64));
    if (s.engine.persistence_k > s.engine.persistence_n) {
      throw ArgumentError("--persistence '" + o.persistence + "': k must not exceed n");
    }
  }
  if (!o.margin.empty()) {
    s.engine.sequential.decision_margin = parse_number("--margin", o.margin);
    if (s.engine.sequential.decision_margin < 0.0)
      throw ArgumentError("--margin '" + o.margin + "': must not be negative");
  }
  if (!o.pair_penalty.empty()) {
    s.engine.sequential.pair_penalty = parse_number("--pair-penalty", o.pair_penalty);
    if (s.engine.sequential.pair_penalty < 0.0) {
      throw ArgumentError("--pair-penalty '" + o.pair_penalty + "': must not be negative");
    }
  }
  FaultSigns signs = FaultSigns::same;
  if (!o.signs.empty() && !parse_fault_signs(o.signs, signs)) {
    throw ArgumentError("--signs '" + o.signs + "': expected same, opposite or random");
  }
  if (!o.seed.empty()) s.seed = parse_seed("--seed", o.seed);
  s.threads = thread_count(o);
  if (!o.horizon.empty()) s.horizon_epochs = static_cast<int>(parse_integer("--horizon", o.horizon, 1, 100000));
  if (!o.warmup.empty()) s.warmup_epochs = static_cast<int>(parse_integer("--warmup", o.warmup, 0, 100000));

  std::vector<fdi::DetectorKind> detectors = {fdi::DetectorKind::epsa, fdi::DetectorKind::modified_epsa,
                                              fdi::DetectorKind::sequential};
  if (!o.method.empty()) {
    fdi::DetectorKind k{};
    if (!fdi::parse_detector_kind(o.method, k)) {
      throw ArgumentError("--method '" + o.method + "': expected epsa, modified-epsa or sequential");
    }
    detectors = {k};
  }

  if (o.healthy) {
    if (!o.pair.empty() || !o.fn.empty()) throw ArgumentError("--healthy: takes no --pair or --fn");
    const std::int64_t epochs = o.epochs.empty() ? 10'000'000
                                                 : parse_integer("--epochs", o.epochs, 1, kMaxTrials * 100);
    std::vector<HealthyRow> rows;
    for (fdi::DetectorKind k : detectors) {
      s.engine.detector = k;
      rows.push_back(run_online_healthy(s, epochs));
    }
    o.csv ? write_healthy_csv(text, rows) : write_healthy_text(text, rows);
    return;
  }
  if (o.pair.empty()) throw ArgumentError("--pair: required (or --healthy)");
  if (o.fn.empty()) throw ArgumentError("--fn: required with --pair");
  if (!o.epochs.empty()) throw ArgumentError("--epochs: only with --healthy");
  const fdi::SensorSet faulty = parse_faulty_set("--pair", o.pair, kSensorCount);
  const double fn = parse_number("--fn", o.fn);
  if (fn < 0.0) throw ArgumentError("--fn '" + o.fn + "': F/N must not be negative");
  const std::int64_t trials = o.trials.empty() ? 1000 : parse_integer("--trials", o.trials, 1, kMaxTrials);
  std::vector<OnlineRow> rows;
  for (fdi::DetectorKind k : detectors) {
    s.engine.detector = k;
    rows.push_back(run_online(s, faulty, fn, signs, trials));
  }
  if (o.csv) {
    write_online_csv_header(text);
    for (const OnlineRow& r : rows) write_online_csv_row(text, r);
  } else {
    write_online_text(text, rows);
  }
}

int fail_usage(std::ostream& err, const std::string& message, std::string_view command) {
  err << "rimu-mc: error: " << message << "\n" << usage_text(command);
  return kExitUsage;
}

}  // namespace

int run_command_line(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (args.size() < 2) return fail_usage(err, "no command given", "");
  const std::string& first = args[1];
  const bool known = std::any_of(kCommands.begin(), kCommands.end(), [&](const Command& c) { return c.name == first; });
  if (!known && !first.starts_with("-")) return fail_usage(err, "unknown command '" + first + "'", "");

  CLI::App app("rimu-mc: the Monte Carlo reproduction of Lee, Park, Lee & Kim (2009), EPSA vs Modified-EPSA",
               "rimu-mc");
  app.require_subcommand(1);
  OptionText o;
  std::array<OptionHandles, kCommands.size()> handles{};
  std::array<CLI::App*, kCommands.size()> subs{};
  for (std::size_t i = 0; i < kCommands.size(); ++i) {
    const Command& c = kCommands[i];
    subs[i] = app.add_subcommand(std::string(c.name), std::string(c.summary));
    if (c.name == "report") {
      subs[i]->add_option("--template", o.template_path, "markdown template with {{placeholders}}")->required();
      subs[i]->add_option("--threads", o.threads, "worker threads (default: every core)");
      continue;
    }
    if (c.name == "paper-quotes") continue;
    if (c.name == "online") {
      add_online_options(*subs[i], o);
      continue;
    }
    add_settings(*subs[i], o, handles[i], c.name != "false-alarm", true);
    if (c.name == "sweep") {
      subs[i]
          ->add_option("--pair", o.pair, "the faulty sensors, 1-based: I-J for a double fault, I for a single one")
          ->required();
    }
  }

  std::vector<std::string> reversed(args.rbegin(), args.rend() - 1);
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) {
      out << app.help();  // the selected command's help when there is one
      return kExitOk;
    }
    return fail_usage(err, e.what(), known ? std::string_view(first) : std::string_view());
  }

  std::size_t active = 0;
  while (active < subs.size() && !subs[active]->parsed()) ++active;
  const std::string_view command = kCommands[active].name;
  const OptionHandles& h = handles[active];
  std::ostringstream text;
  try {
    if (command == "paper-quotes") {
      write_paper_quotes_csv(text);
    } else if (command == "online") {
      run_online_command(o, text);
    } else if (command == "report") {
      write_reproduction_report(text, o.template_path, thread_count(o));
    } else if (command == "table2" || command == "table3") {
      const Resolved r = resolve_settings(o, h, paper::kTableTrials);
      const fdi::Method method = resolve_methods(o, h, {fdi::Method::epsa}).front();
      const double fn = single_fn(o, h);
      const MonteCarlo mc(r.settings);
      const auto rows = run_pair_table(mc, fn, r.signs, r.trials, method == fdi::Method::psa);
      const bool with_paper = o.paper && fn == paper::kTableFaultToNoise && method == fdi::Method::epsa;
      if (o.csv) {
        command == "table2" ? write_table2_csv(text, rows, method) : write_table3_csv(text, rows, method);
      } else {
        write_run_description(text, {std::string(command), r.settings, r.signs, o.paper});
        command == "table2" ? write_table2_text(text, rows, method, with_paper)
                            : write_table3_text(text, rows, method, with_paper);
      }
    } else if (command == "sweep") {
      const Resolved r = resolve_settings(o, h, paper::kSweepTrials);
      const auto methods = resolve_methods(o, h, {fdi::Method::epsa, fdi::Method::modified_epsa});
      const fdi::SensorSet faulty = parse_faulty_set("--pair", o.pair, kSensorCount);
      const std::vector<double> fns = parse_fn_range("--fn", h.fn->count() > 0 ? o.fn : "1:10");
      const MonteCarlo mc(r.settings);
      const auto rows = run_sweep(mc, faulty, fns, r.signs, r.trials, needs_psa(methods));
      if (o.csv) {
        write_sweep_csv(text, rows, methods);
      } else {
        write_run_description(text, {"sweep", r.settings, r.signs, o.paper});
        write_sweep_text(text, rows, methods);
      }
    } else {
      const Resolved r = resolve_settings(o, h, paper::kTableTrials);
      const auto methods = resolve_methods(o, h, {fdi::Method::psa, fdi::Method::epsa, fdi::Method::modified_epsa});
      const MonteCarlo mc(r.settings);
      const ScenarioRow row = run_false_alarm(mc, r.trials);
      if (o.csv) {
        write_false_alarm_csv(text, row, methods);
      } else {
        write_run_description(text, {"false-alarm", r.settings, r.signs, o.paper});
        write_false_alarm_text(text, row, methods);
      }
    }
  } catch (const ArgumentError& e) {
    return fail_usage(err, e.what(), command);
  } catch (const fdi::ConfigurationError& e) {
    return fail_usage(err, e.what(), command);
  } catch (const std::exception& e) {
    err << "rimu-mc " << command << ": " << e.what() << "\n";
    return kExitFailure;
  }
  out << text.str();
  out.flush();
  return kExitOk;
}

}  // namespace rimu::mc
