#pragma once
// `rimuctl report LOG -o flight.png`: the post-flight report of a candump log. rimud itself
// replays the log (`rimud --replay LOG --speed max --epoch-csv FILE`, a child process: tools/
// may not link the daemon, and so the report is exactly what rimud computes), then gnuplot
// (pngcairo) draws one panel per concern from the epoch CSV:
//   1. each sensor's state over time (ok, suspect, faulty, stale, invalid, settling),
//   2. the fault estimates, 3. the tracked bias estimates,
//   4. the detection statistics over their thresholds (parity D per epoch, the sequential
//      detector's evidence) against the threshold line at 1.

#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace rimu::rimuctl {

struct FlightReportOptions {
  std::string log;
  std::string output_png;
  std::optional<std::string> config;  // rimud --config
  std::string rimud;                  // the rimud binary; empty: find_rimud()
  std::string gnuplot = "gnuplot";
  int width_px = 1200;
  int height_px = 1400;
  bool keep = false;  // keep the epoch CSV and the gnuplot script beside the PNG (.csv, .gp)
};

// What went wrong, already worded for the user.
class ReportError : public std::runtime_error {
 public:
  ReportError(const std::string& message, int exit_status) : std::runtime_error(message), status_(exit_status) {}
  int exit_status() const { return status_; }

 private:
  int status_;
};

// The epoch CSV's columns (daemon/app/epoch_csv.hpp): names in order, and the sensor count
// they describe. Throws ReportError when a column the report draws is missing.
struct EpochCsvLayout {
  std::vector<std::string> columns;
  int sensor_count = 0;
  int column(const std::string& name) const;  // 1-based, as gnuplot counts; 0 if absent
};
EpochCsvLayout parse_epoch_csv_header(const std::string& header_line);

// The gnuplot script for the report. Pure.
std::string flight_report_script(const EpochCsvLayout& layout, const std::string& csv_path, const std::string& png_path,
                                 const std::string& title, int width_px, int height_px);

// rimud beside this rimuctl (the build tree's daemon/rimud, an install's bindir), else "rimud"
// from PATH.
std::string find_rimud();

// The whole report; progress and child diagnostics go to err. Throws ReportError.
void make_flight_report(const FlightReportOptions& options, std::ostream& err);

}  // namespace rimu::rimuctl
