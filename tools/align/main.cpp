// rimu-align: a candump log in, the aligned-epoch stream out (one line per epoch, see
// epoch_line.hpp), per-node counters and log problems on stderr. Exit status: 0 aligned, 1 the
// log cannot be read or a setting is bad, 2 a usage error (as rimu-sim; not CLI11's 105-114).

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <iostream>

#include "tools/align/log_alignment.hpp"

namespace {
constexpr int kExitUsage = 2;
}  // namespace

// Outside the try below only CLI11's set-up can throw (a name given twice: this fixed list has none).
int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape)
  CLI::App app{"Align a candump log of RIMU sensor nodes onto a common epoch grid"};
  app.footer("Exit status: 0 aligned; 1 the log cannot be read or a setting is bad; 2 a usage error.");
  std::string path;
  rimu::align::LogAlignmentOptions options;
  double budget_ms = static_cast<double>(options.aligner.latency_budget_ns) * 1e-6;
  double epoch_rate_hz = 0.0;
  std::string interface;
  bool no_summary = false;
  app.add_option("log", path, "candump -l log file")->required();
  app.add_option("--nodes", options.aligner.node_count, "number of nodes (1..16)")->capture_default_str();
  app.add_option("--sample-rate", options.aligner.sample_rate_hz, "the nodes' nominal rate, Hz")->capture_default_str();
  app.add_option("--epoch-rate", epoch_rate_hz, "output rate, Hz (default: the sample rate)");
  app.add_option("--latency-budget-ms", budget_ms, "how long an epoch waits for late nodes")->capture_default_str();
  app.add_option("--id-base", options.id_base, "CAN identifier base: node k is base + k")->capture_default_str();
  app.add_option("--interface", interface, "only frames from this interface (e.g. can0)");
  app.add_flag("--no-summary", no_summary, "do not print per-node counters on stderr");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kExitUsage;
  }

  options.aligner.epoch_rate_hz = epoch_rate_hz > 0.0 ? epoch_rate_hz : options.aligner.sample_rate_hz;
  options.aligner.latency_budget_ns = static_cast<std::int64_t>(budget_ms * 1e6);
  if (!interface.empty()) options.interface = interface;
  try {
    rimu::replay::CandumpReader reader(path);
    rimu::align::LogAlignment alignment(options);
    std::ios::sync_with_stdio(false);
    const rimu::align::LogAlignmentResult r = alignment.run(reader, std::cout);
    std::cout.flush();
    if (!no_summary) {
      std::cerr << alignment.summary();
      std::cerr << "epochs " << r.epochs << ", frames " << reader.counts().frames << ", samples " << r.frames.samples
                << ", not samples " << r.frames.not_samples() << ", other interfaces " << r.frames_other_interfaces
                << ", out of time order " << r.frames_out_of_time_order << ", invalid lines " << reader.counts().invalid
                << "\n";
    }
    if (!reader.problems().empty()) std::cerr << reader.problem_report();
  } catch (const std::exception& e) {
    std::cerr << "rimu-align: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
