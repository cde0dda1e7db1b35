// rimu-cal: the noise of a static recording, per sensor node (or CSV axis), from the
// overlapping Allan deviation: white-noise sigma, bias instability, rate random walk, the
// `[[node]]` sigma lines of rimud.toml, and the curves as a table and a PNG (docs/calibration.md).
// Exit status: 0 done; 2 usage; 65 bad data (the message names file, line, node or column);
// 66 input cannot be opened; 69 gnuplot cannot be run; 73 an output cannot be written.

#include <CLI/CLI.hpp>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "drivers/transport/node_id_map.hpp"
#include "tools/cal/calibration_report.hpp"

extern char** environ;

namespace {

constexpr int kExitUsage = 2;
constexpr int kExitUnavailable = 69;
constexpr int kExitCantCreate = 73;

class OutputError : public std::runtime_error {
 public:
  OutputError(const std::string& message, int status) : std::runtime_error(message), status_(status) {}
  int status() const { return status_; }

 private:
  int status_;
};

void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw OutputError("cannot write " + path + ": " + std::strerror(errno), kExitCantCreate);
}

// gnuplot on the script; its stderr is rimu-cal's.
void run_gnuplot(const std::string& gnuplot, const std::string& script) {
  std::vector<char*> args{const_cast<char*>(gnuplot.c_str()), const_cast<char*>(script.c_str()), nullptr};
  pid_t pid = 0;
  const int spawned = ::posix_spawnp(&pid, args[0], nullptr, nullptr, args.data(), environ);
  if (spawned != 0) throw OutputError("cannot run " + gnuplot + ": " + std::strerror(spawned), kExitUnavailable);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw OutputError("waiting for " + gnuplot + ": " + std::strerror(errno), kExitUnavailable);
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw OutputError(gnuplot + " failed on " + script + " (status " + std::to_string(status) + ")",
                      WIFEXITED(status) && WEXITSTATUS(status) == 127 ? kExitUnavailable : kExitCantCreate);
  }
}

void write_plot(const std::string& png, const std::string& gnuplot, const std::string& title,
                const std::vector<rimu::cal::ChannelCalibration>& channels) {
  std::string dir = (std::filesystem::temp_directory_path() / "rimu-cal-XXXXXX").string();
  if (::mkdtemp(dir.data()) == nullptr) throw OutputError("cannot create a temporary directory", kExitCantCreate);
  const std::string data = dir + "/allan.tsv";
  const std::string script = dir + "/allan.gp";
  try {
    write_file(data, rimu::cal::render_allan_table(channels));
    write_file(script, rimu::cal::render_gnuplot_script(data, png, title, channels));
    run_gnuplot(gnuplot, script);
  } catch (...) {
    std::filesystem::remove_all(dir);
    throw;
  }
  std::filesystem::remove_all(dir);
  if (!std::filesystem::exists(png)) throw OutputError("gnuplot wrote no image at " + png, kExitCantCreate);
}

}  // namespace

int main(int argc, char** argv) {  // NOLINT(bugprone-exception-escape): CLI11's set-up only
  CLI::App app{
      "rimu-cal: white noise, bias instability and rate random walk of each sensor node of a static "
      "recording, from the overlapping Allan deviation (docs/calibration.md)",
      "rimu-cal"};
  app.footer(
      "Exit status: 0 done; 2 a usage error; 65 the record cannot be used (the message names file, line, node or "
      "column); 66 it cannot be opened; 69 gnuplot cannot be run; 73 an output cannot be written.");
  std::string input;
  std::string format = "auto";
  std::string base_id_text = "0x100";
  int node_count = rimu::drivers::NodeIdMap::kDefaultNodeCount;
  double rate_hz = 0.0;
  rimu::cal::RecordWindow window;
  double duration_s = 0.0;
  std::string toml_path, allan_path, plot_path, gnuplot = "gnuplot";
  app.add_option("RECORD", input, "candump -l log of the nodes at rest, or a time_s,fx,fy,... CSV")->required();
  app.add_option("--format", format, "input format")
      ->check(CLI::IsMember({"auto", "candump", "csv"}))
      ->capture_default_str();
  app.add_option("--base-id", base_id_text, "CAN identifier base: node k is base + k (rimud.toml [can] base_id)")
      ->capture_default_str();
  app.add_option("--nodes", node_count, "number of nodes (rimud.toml [imu] node_count)")
      ->check(CLI::Range(rimu::drivers::NodeIdMap::kMinNodes, rimu::drivers::kMaxNodes))
      ->capture_default_str();
  app.add_option("--rate", rate_hz, "the samples' rate, Hz (default: measured from the record's timestamps)")
      ->check(CLI::Range(1.0, 100000.0));
  app.add_option("--start-s", window.start_s, "skip this many seconds of the record")->check(CLI::NonNegativeNumber);
  app.add_option("--duration-s", duration_s, "use this many seconds from --start-s (default: to the end)")
      ->check(CLI::Range(1e-3, 1e9));
  app.add_option("--toml", toml_path, "write the [[node]] sigma_mps2 lines for rimud.toml to FILE");
  app.add_option("--allan", allan_path, "write the Allan curves (tau, deviation and error per channel) to FILE");
  app.add_option("--plot", plot_path, "draw the Allan curves into this PNG (gnuplot)");
  app.add_option("--gnuplot", gnuplot, "the gnuplot program")->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kExitUsage;
  }
  rimu::cal::NodeSelection nodes;
  nodes.node_count = node_count;
  try {
    std::size_t used = 0;
    const unsigned long base = std::stoul(base_id_text, &used, 0);
    if (used != base_id_text.size() || base > rimu::drivers::NodeIdMap::kMaxStandardId) throw std::out_of_range("");
    nodes.base_id = static_cast<std::uint32_t>(base);
  } catch (const std::logic_error&) {
    std::cerr << "rimu-cal: --base-id: '" << base_id_text << "' is not an 11-bit identifier (0 .. 0x7FF, e.g. 0x100)\n";
    return kExitUsage;
  }
  if (duration_s > 0.0) window.duration_s = duration_s;

  try {
    const bool candump = format == "candump" || (format == "auto" && rimu::cal::looks_like_candump(input));
    const rimu::cal::StaticRecord record = candump ? rimu::cal::read_candump_record(input, nodes, window)
                                                   : rimu::cal::read_csv_record(input, window);
    const auto channels = rimu::cal::calibrate(record, rate_hz > 0.0 ? std::optional(rate_hz) : std::nullopt);
    const std::string sigma_lines = rimu::cal::render_node_sigma_lines(record, channels);
    std::cout << rimu::cal::render_calibration_table(record, channels) << "\n" << sigma_lines;
    if (!toml_path.empty()) write_file(toml_path, sigma_lines);
    if (!allan_path.empty()) write_file(allan_path, rimu::cal::render_allan_table(channels));
    if (!plot_path.empty()) {
      write_plot(plot_path, gnuplot, "rimu-cal: " + std::filesystem::path(input).filename().string(), channels);
    }
  } catch (const rimu::cal::RecordError& e) {
    std::cerr << "rimu-cal: " << e.what() << "\n";
    return e.exit_status();
  } catch (const rimu::drivers::NodeIdMapError& e) {
    std::cerr << "rimu-cal: --base-id/--nodes: " << e.what() << "\n";
    return kExitUsage;
  } catch (const OutputError& e) {
    std::cerr << "rimu-cal: " << e.what() << "\n";
    return e.status();
  }
  return 0;
}
