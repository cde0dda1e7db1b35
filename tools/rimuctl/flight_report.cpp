#include "tools/rimuctl/flight_report.hpp"

#include <spawn.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "tools/gnuplot_quoted.hpp"

extern char** environ;

namespace rimu::rimuctl {
namespace {

using tools::gnuplot_quoted;

// Exit statuses, as rimuctl's others: 1 the work was refused or failed, 2 a program could not
// be run at all.
constexpr int kFailed = 1;
constexpr int kCannotRun = 2;

// The states' colours, in SensorState order (the epoch CSV's numbers; gnuplot linetypes 101..106).
// `settling` (not judged yet: a start, a node reboot, a ?RESET) is pale: no verdict, no alarm.
struct StateStyle {
  const char* name;
  const char* colour;
};
constexpr std::array<StateStyle, 6> kStates = {{{"ok", "#2ca02c"},
                                                {"suspect", "#ff7f0e"},
                                                {"faulty", "#d62728"},
                                                {"stale", "#7f7f7f"},
                                                {"invalid", "#9467bd"},
                                                {"settling", "#aec7e8"}}};
constexpr int kStateLinetype = 101;

std::string sensor_column(int k, const char* what) {
  // Appended piece by piece: GCC 12 warns (-Wrestrict, a false positive) on "s" + to_string(k).
  std::string name(1, 's');
  name += std::to_string(k);
  name += '_';
  name += what;
  return name;
}

// Runs argv to its end; stdout to /dev/null when quiet_stdout. The exit status, or throws
// ReportError when it cannot be started or dies of a signal.
int run_child(const std::vector<std::string>& argv, bool quiet_stdout) {
  std::vector<char*> args;
  args.reserve(argv.size() + 1);
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (quiet_stdout) posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int spawned = ::posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) {
    throw ReportError("cannot run " + argv[0] + ": " + std::generic_category().message(spawned), kCannotRun);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw ReportError("waiting for " + argv[0] + " failed: " + std::strerror(errno), kFailed);
  }
  if (WIFSIGNALED(status)) {
    throw ReportError(argv[0] + " was killed by signal " + std::to_string(WTERMSIG(status)), kFailed);
  }
  // posix_spawnp reports a missing program as the child's exit 127.
  if (WEXITSTATUS(status) == 127) throw ReportError("cannot run " + argv[0] + " (exit 127: not found?)", kCannotRun);
  return WEXITSTATUS(status);
}

struct ReportFiles {
  std::filesystem::path dir;  // the temporary directory to remove; empty when kept
  std::string csv;
  std::string script;
};

ReportFiles report_files(const FlightReportOptions& o) {
  ReportFiles f;
  if (o.keep) {
    std::filesystem::path base(o.output_png);
    base.replace_extension();
    f.csv = base.string() + ".csv";
    f.script = base.string() + ".gp";
    return f;
  }
  std::string pattern = (std::filesystem::temp_directory_path() / "rimuctl-report-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    throw ReportError("cannot create a temporary directory: " + std::generic_category().message(errno), kFailed);
  }
  f.dir = pattern;
  f.csv = (f.dir / "epochs.csv").string();
  f.script = (f.dir / "report.gp").string();
  return f;
}

// The header line and the number of data rows.
std::pair<std::string, std::size_t> read_csv_shape(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ReportError("rimud wrote no epoch CSV at " + path, kFailed);
  std::string line;
  std::string header;
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line.front() == '#') continue;
    if (header.empty()) {
      header = line;
    } else {
      ++rows;
    }
  }
  return {header, rows};
}

}  // namespace

int EpochCsvLayout::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name) return static_cast<int>(i) + 1;
  }
  return 0;
}

EpochCsvLayout parse_epoch_csv_header(const std::string& header_line) {
  EpochCsvLayout layout;
  std::stringstream in(header_line);
  std::string name;
  while (std::getline(in, name, ',')) {
    if (!name.empty() && name.back() == '\r') name.pop_back();
    layout.columns.push_back(name);
  }
  for (const char* required : {"t_s", "parity_d", "parity_threshold", "sequential_evidence"}) {
    if (layout.column(required) == 0) {
      throw ReportError(std::string("the epoch CSV has no column ") + required + " (is rimud older than rimuctl?)",
                        kFailed);
    }
  }
  while (layout.column(sensor_column(layout.sensor_count + 1, "state")) != 0) ++layout.sensor_count;
  if (layout.sensor_count == 0) throw ReportError("the epoch CSV has no sensor columns (s1_state ...)", kFailed);
  for (int k = 1; k <= layout.sensor_count; ++k) {
    for (const char* what : {"fault_mps2", "bias_mps2"}) {
      if (layout.column(sensor_column(k, what)) == 0) {
        throw ReportError("the epoch CSV has no column " + sensor_column(k, what), kFailed);
      }
    }
  }
  return layout;
}

std::string flight_report_script(const EpochCsvLayout& layout, const std::string& csv_path, const std::string& png_path,
                                 const std::string& title, int width_px, int height_px) {
  const int n = layout.sensor_count;
  const std::string data = gnuplot_quoted(csv_path);
  std::ostringstream s;
  s << "# rimuctl report: the post-flight report of a replayed log, from rimud's epoch CSV.\n"
    << "set terminal pngcairo size " << width_px << "," << height_px << " font 'sans,10'\n"
    << "set output " << gnuplot_quoted(png_path) << "\n"
    << "set datafile separator comma\n"
    << "set datafile columnheaders\n";
  for (std::size_t i = 0; i < kStates.size(); ++i) {
    s << "set linetype " << kStateLinetype + static_cast<int>(i) << " lc rgb '" << kStates[i].colour << "' lw 1\n";
  }
  s << "set multiplot layout 4,1 title " << gnuplot_quoted(title) << "\n"
    << "set lmargin 12\nset rmargin 30\nset key outside right top\nset grid\n"
    << "set xlabel 'time since the first epoch (s)'\n";

  // 1. States: one bar per sensor, its colour the state of each epoch.
  s << "\n# panel 1: per-sensor state timeline\n"
    << "set title 'sensor states'\nset yrange [0.5:" << n << ".5]\nset ytics (";
  for (int k = 1; k <= n; ++k) s << (k > 1 ? ", " : "") << "'sensor " << k << "' " << k;
  s << ")\nunset ylabel\nplot \\\n";
  for (int k = 1; k <= n; ++k) {
    s << "  " << data << " using 't_s':(" << k << "):(column('" << sensor_column(k, "state") << "')+" << kStateLinetype
      << ") with lines lw 10 lc variable notitle, \\\n";
  }
  for (std::size_t i = 0; i < kStates.size(); ++i) {
    s << "  keyentry with lines lw 10 lc " << kStateLinetype + static_cast<int>(i) << " title '" << kStates[i].name
      << "'" << (i + 1 < kStates.size() ? ", \\\n" : "\n");
  }
  s << "set autoscale y\nset ytics auto\n";

  // 2 and 3. The estimates, one line per sensor.
  const auto estimates = [&](const char* panel, const char* what, const char* label) {
    s << "\n# " << panel << "\nset title '" << label << "'\nset ylabel 'm/s^2'\nplot \\\n";
    for (int k = 1; k <= n; ++k) {
      s << "  " << data << " using 't_s':'" << sensor_column(k, what) << "' with lines lw 1.5 title 'sensor " << k
        << "'" << (k < n ? ", \\\n" : "\n");
    }
  };
  estimates("panel 2: fault estimates", "fault_mps2", "fault estimates (least squares, at isolation)");
  estimates("panel 3: bias estimates", "bias_mps2", "bias estimates (tracked, subtracted before FDI)");

  // 4. Detection: each statistic over its threshold, so both meet the same line at 1.
  s << "\n# panel 4: detection statistics against their thresholds\n"
    << "set title 'detection: statistic / threshold (a fault is detected above 1)'\n"
    << "set ylabel 'ratio'\nset logscale y\nplot \\\n"
    << "  " << data
    << " using 't_s':(column('parity_d')/column('parity_threshold')) with lines lw 1 lc rgb '#1f77b4' "
       "title 'parity D, per epoch', \\\n"
    << "  " << data
    << " using 't_s':(column('sequential_evidence') > 0 ? column('sequential_evidence') : NaN) with lines lw 1.5 "
       "lc rgb '#d62728' title 'sequential evidence', \\\n"
    << "  1 with lines lw 2 dt 2 lc rgb 'black' title 'threshold'\n"
    << "unset logscale y\n\nunset multiplot\n";
  return s.str();
}

std::string find_rimud() {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::filesystem::path dir = self.parent_path();
    for (const std::filesystem::path& candidate :
         {dir / "rimud", dir / ".." / ".." / "daemon" / "rimud", dir / ".." / "sbin" / "rimud"}) {
      if (::access(candidate.c_str(), X_OK) == 0) return candidate.lexically_normal().string();
    }
  }
  return "rimud";
}

void make_flight_report(const FlightReportOptions& o, std::ostream& err) {
  const ReportFiles files = report_files(o);
  struct RemoveDir {
    std::filesystem::path dir;
    ~RemoveDir() {
      std::error_code ignored;
      if (!dir.empty()) std::filesystem::remove_all(dir, ignored);
    }
  } cleanup{files.dir};

  const std::string rimud = o.rimud.empty() ? find_rimud() : o.rimud;
  std::vector<std::string> replay{rimud, "--replay", o.log, "--speed", "max", "--epoch-csv", files.csv};
  if (o.config) {
    replay.emplace_back("--config");
    replay.push_back(*o.config);
  }
  // rimud's own summary (or its refusal of the log) goes to the user's stderr as it is.
  if (const int status = run_child(replay, true); status != 0) {
    throw ReportError("rimud --replay " + o.log + " failed (exit " + std::to_string(status) + "): no report", kFailed);
  }
  const auto [header, rows] = read_csv_shape(files.csv);
  const EpochCsvLayout layout = parse_epoch_csv_header(header);
  if (rows == 0) {
    throw ReportError(o.log + " gave no epochs (no frame of a configured node in it): nothing to draw", kFailed);
  }
  const std::string title = "rimud post-flight report: " + std::filesystem::path(o.log).filename().string() + " (" +
                            std::to_string(rows) + " epochs, " + std::to_string(layout.sensor_count) + " sensors)";
  {
    std::ofstream script(files.script);
    script << flight_report_script(layout, files.csv, o.output_png, title, o.width_px, o.height_px);
    if (!script) throw ReportError("cannot write the gnuplot script " + files.script, kFailed);
  }
  std::error_code stale;
  std::filesystem::remove(o.output_png, stale);  // so a stale image never passes for this one
  if (const int status = run_child({o.gnuplot, files.script}, false); status != 0) {
    throw ReportError("gnuplot failed on " + files.script + " (exit " + std::to_string(status) + ")", kFailed);
  }
  struct stat st {};
  if (::stat(o.output_png.c_str(), &st) != 0 || st.st_size == 0) {
    throw ReportError("gnuplot wrote no image at " + o.output_png, kFailed);
  }
  err << "rimuctl: report of " << o.log << " (" << rows << " epochs) in " << o.output_png;
  if (o.keep) err << "; its data in " << files.csv << ", its gnuplot script in " << files.script;
  err << "\n";
}

}  // namespace rimu::rimuctl
