#include "tools/sim/command_line.hpp"

#include <CLI/CLI.hpp>

#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iterator>
#include <memory>

#include "replay/candump/candump_writer.hpp"
#include "tools/sim/output_file.hpp"
#include "tools/sim/recorder.hpp"
#include "tools/sim/scenario_error.hpp"
#include "tools/sim/scenario_file.hpp"
#include "tools/sim/simulation.hpp"
#include "tools/sim/truth_file.hpp"

namespace rimu::sim {
namespace {

constexpr std::uint64_t kDefaultSeed = 1;

// Two outputs on one path would interleave in one temporary file; an output on the scenario
// would destroy it. Returns what clashes, or "" when nothing does.
std::string same_file_twice(const SimOptions& o) {
  struct Named {
    const char* what;
    const std::string* path;
  };
  const Named files[] = {
      {"the scenario", &o.scenario_path}, {"-o", &o.log_path}, {"--truth", &o.truth_path}, {"--slcan", &o.slcan_path}};
  auto canonical = [](const std::string& p) {
    std::error_code ec;
    const std::filesystem::path c = std::filesystem::weakly_canonical(p, ec);
    return ec ? p : c.string();
  };
  for (std::size_t i = 0; i < std::size(files); ++i) {
    for (std::size_t j = i + 1; j < std::size(files); ++j) {
      const std::string& a = *files[i].path;
      const std::string& b = *files[j].path;
      if (a.empty() || b.empty()) continue;
      if (a == "-" || b == "-" ? a == b : canonical(a) == canonical(b)) {
        return std::string(files[i].what) + " and " + files[j].what + " are the same file: " + b;
      }
    }
  }
  return "";
}

// The real-data folder for [motion] real_data_csv, from the environment as the tests set it.
std::optional<std::string> real_data_dir() {
  const char* dir = std::getenv("RIMU_REAL_DATA_DIR");
  if (dir == nullptr) return std::nullopt;
  return std::string(dir);
}

}  // namespace

int run_rimu_sim(int argc, char** argv, std::ostream& out, std::ostream& err) {
  SimOptions o;
  CLI::App app(
      "rimu-sim: writes what the RIMU sensor nodes of protocol.md would put on the bus, from a "
      "scenario file (docs/sim.md)",
      "rimu-sim");
  app.add_option("scenario", o.scenario_path, "scenario TOML file")->required();
  app.add_option("-o,--output", o.log_path, "candump log to write ('-' for standard output)");
  app.add_option("--truth", o.truth_path, "truth JSON file to write");
  app.add_option("--slcan", o.slcan_path, "slcan (Lawicel) byte stream of the same frames to write");
  app.add_flag("--slcan-timestamps", o.slcan_timestamps, "append the adapter's 4-digit ms timestamp to slcan frames");
  app.add_option("--seed", o.seed, "seed of every random draw (default: the scenario's seed, else 1)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--duration-s", o.duration_s, "replace the scenario's duration_s")
      ->check(CLI::Range(1e-3, kMaxDuration_s));
  app.add_option("--rate-hz", o.rate_hz, "replace the scenario's rate_hz")->check(CLI::Range(kMinRate_hz, kMaxRate_hz));
  app.add_flag("--check", o.check_only, "only read and check the scenario");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e, out, err);
    return code == 0 ? kExitOk : kExitUsage;
  }
  if (!o.check_only && o.log_path.empty()) {
    err << "rimu-sim: -o LOG is required (or --check)\n" << app.help();
    return kExitUsage;
  }
  if (const std::string clash = same_file_twice(o); !clash.empty()) {
    err << "rimu-sim: " << clash << '\n';
    return kExitUsage;
  }
  return run_rimu_sim(o, out, err);
}

int run_rimu_sim(const SimOptions& o, std::ostream& out, std::ostream& err) {
  try {
    // The whole scenario, trajectory included, is read and checked before any output exists.
    const Scenario scenario = load_scenario(o.scenario_path, {o.duration_s, o.rate_hz, real_data_dir()});
    const std::uint64_t seed = o.seed.value_or(scenario.seed.value_or(kDefaultSeed));
    if (o.check_only) {
      out << scenario.source_path << ": ok: " << scenario.name << ", " << scenario.node_count << " nodes, "
          << scenario.rate_hz << " Hz, " << scenario.duration_s << " s, " << scenario.faults.size() << " faults\n";
      return kExitOk;
    }
    OutputFile log(o.log_path);
    std::unique_ptr<OutputFile> slcan;
    std::unique_ptr<OutputFile> truth;
    if (!o.slcan_path.empty()) slcan = std::make_unique<OutputFile>(o.slcan_path);
    if (!o.truth_path.empty()) truth = std::make_unique<OutputFile>(o.truth_path);

    Simulation simulation(scenario, seed);
    replay::CandumpWriter candump(log.stream());
    RecorderSinks sinks;
    sinks.candump = &candump;
    sinks.slcan = slcan ? &slcan->stream() : nullptr;
    sinks.slcan_timestamps = o.slcan_timestamps;
    const RecorderTotals totals = record(simulation, sinks);
    if (truth) {
      OutputTotals outputs;
      if (slcan) {
        outputs.slcan_frames = totals.slcan_frames;
        outputs.slcan_skipped = totals.slcan_skipped;
      }
      truth->stream() << build_truth(simulation, outputs).dump(2) << '\n';
    }
    log.commit();
    if (slcan) slcan->commit();
    if (truth) truth->commit();
    return kExitOk;
  } catch (const ScenarioError& e) {
    err << "rimu-sim: " << e.what() << '\n';
    return kExitDataError;
  } catch (const ScenarioUnreadable& e) {
    err << "rimu-sim: " << e.what() << '\n';
    return kExitNoInput;
  } catch (const OutputError& e) {
    err << "rimu-sim: " << e.what() << '\n';
    return e.stage() == OutputError::Stage::create ? kExitCantCreate : kExitIoError;
  } catch (const std::exception& e) {
    err << "rimu-sim: internal error: " << e.what() << '\n';
    return kExitSoftware;
  }
}

}  // namespace rimu::sim
