#include "tools/cal/calibration_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <sstream>

#include "tools/gnuplot_quoted.hpp"

namespace rimu::cal {
namespace {

using tools::gnuplot_quoted;

std::string format(const char* pattern, double v) {
  char text[64];
  std::snprintf(text, sizeof text, pattern, v);
  return text;
}

std::string term_text(const NoiseTerm& t) {
  // Appended, not "<" + ...: GCC 12 warns (-Wrestrict, a false positive) on the concatenation.
  std::string text = t.resolved ? "" : "<";
  text += format("%.3g", t.value);
  return text;
}

std::string id_text(const ChannelCalibration& c) {
  if (!c.can_id) return "-";
  char text[16];
  std::snprintf(text, sizeof text, "0x%03X", *c.can_id);
  return text;
}

}  // namespace

std::vector<ChannelCalibration> calibrate(const StaticRecord& record, std::optional<double> rate_hz) {
  std::vector<ChannelCalibration> out;
  for (const Channel& c : record.channels) {
    const std::string who = record.source + ": " + c.name;
    if (c.samples.size() < kMinSamples) {
      throw RecordError(who + ": " + std::to_string(c.samples.size()) +
                            " samples, the Allan deviation needs at least " + std::to_string(kMinSamples) +
                            " (a longer window?)",
                        kExitDataError);
    }
    ChannelCalibration cal;
    cal.name = c.name;
    cal.number = c.number;
    cal.can_id = c.can_id;
    cal.samples = c.samples.size();
    cal.mean_mps2 = std::accumulate(c.samples.begin(), c.samples.end(), 0.0) / static_cast<double>(c.samples.size());
    cal.rate_measured = !rate_hz;
    cal.rate_hz = rate_hz.value_or(c.measured_rate_hz());
    if (!(cal.rate_hz > 0.0)) throw RecordError(who + ": its samples span no time; give --rate", kExitDataError);
    cal.curve = overlapping_allan_deviation(c.samples, 1.0 / cal.rate_hz);
    try {
      cal.noise = fit_noise_parameters(cal.curve, 1.0 / cal.rate_hz);
    } catch (const std::invalid_argument& e) {
      throw RecordError(who + ": " + e.what(), kExitDataError);
    }
    out.push_back(std::move(cal));
  }
  return out;
}

std::string render_calibration_table(const StaticRecord& record, const std::vector<ChannelCalibration>& channels) {
  std::ostringstream out;
  out << "rimu-cal: " << record.source << ": " << channels.size() << " channels";
  if (!channels.empty()) {
    const auto& c = channels.front();
    out << ", " << format("%.3f", c.rate_hz) << " Hz (" << (c.rate_measured ? "measured" : "given") << "), "
        << format("%.1f", static_cast<double>(c.samples) / c.rate_hz) << " s, tau "
        << format("%.3g", c.curve.front().tau_s) << " .. " << format("%.3g", c.curve.back().tau_s) << " s";
  }
  out << "\n";
  char row[256];
  std::snprintf(row, sizeof row, "%-8s %-6s %8s %10s %11s %11s %11s %9s %11s\n", "channel", "can_id", "samples", "mean",
                "sigma", "N", "bias_inst", "at_tau", "rate_rw");
  out << row;
  std::snprintf(row, sizeof row, "%-8s %-6s %8s %10s %11s %11s %11s %9s %11s\n", "", "", "", "m/s^2", "m/s^2",
                "m/s/sqrt(s)", "m/s^2", "s", "m/s^2/rt(s)");
  out << row;
  for (const auto& c : channels) {
    std::snprintf(row, sizeof row, "%-8s %-6s %8zu %10.4f %11.4g %11.4g %11s %9.3g %11s\n", c.name.c_str(),
                  id_text(c).c_str(), c.samples, c.mean_mps2, c.noise.white_sigma, c.noise.white_density,
                  term_text(c.noise.bias_instability).c_str(), c.noise.bias_instability_tau_s,
                  term_text(c.noise.random_walk).c_str());
    out << row;
  }
  out << "sigma: one sample's white noise at the rate (the -1/2 line); N: that line at tau 1 s; bias_inst: the\n"
         "curve's minimum / 0.664 at at_tau; rate_rw: the +1/2 line at tau 3 s. '<': not resolved by this record\n"
         "(the curve has not turned up, or shows no +1/2 slope): the most its last point shows, not an estimate.\n";
  for (const auto& c : channels) {
    if (c.noise.steepest_slope < kNotAtRestSlope) {
      out << "WARNING: " << c.name << ": the curve falls with slope " << format("%.2f", c.noise.steepest_slope)
          << ", steeper than any noise (-1/2): vibration or motion, the record is not at rest; its sigma is not\n"
             "the sensor's noise\n";
    }
    if (c.noise.white_points == 0) {
      out << c.name << ": no -1/2 slope on the curve (filtered or correlated noise): sigma is the first point's\n";
    }
  }
  for (const Channel& c : record.channels) {
    if (c.saturated > 0) out << c.name << ": " << c.saturated << " saturated samples (kept): is the record static?\n";
    if (c.no_value > 0) out << c.name << ": " << c.no_value << " frames without a measurement, skipped\n";
  }
  if (record.invalid_lines > 0) out << record.invalid_lines << " unreadable lines skipped\n";
  return out.str();
}

std::string render_node_sigma_lines(const StaticRecord& record, const std::vector<ChannelCalibration>& channels) {
  std::ostringstream out;
  out << "# rimud.toml: white-noise sigma per node, measured by rimu-cal from " << record.source << "\n";
  for (const auto& c : channels) {
    out << "[[node]]\nid = " << c.number << "\nsigma_mps2 = " << format("%.3g", c.noise.white_sigma) << "\n";
  }
  return out.str();
}

std::string render_allan_table(const std::vector<ChannelCalibration>& channels) {
  std::map<std::size_t, double> taus;  // by cluster size, shared by channels at one rate
  for (const auto& c : channels) {
    for (const auto& p : c.curve) taus.emplace(p.cluster, p.tau_s);
  }
  std::ostringstream out;
  out << "# tau_s";
  for (const auto& c : channels) out << "\t" << c.name << "\t" << c.name << " error";
  out << "\n";
  for (const auto& [m, tau] : taus) {
    out << format("%.6g", tau);
    for (const auto& c : channels) {
      const auto p =
          std::find_if(c.curve.begin(), c.curve.end(), [m = m](const AllanPoint& a) { return a.cluster == m; });
      if (p == c.curve.end()) {
        out << "\t-\t-";
      } else {
        out << "\t" << format("%.6g", p->deviation) << "\t" << format("%.6g", p->deviation * p->relative_error);
      }
    }
    out << "\n";
  }
  return out.str();
}

std::string render_gnuplot_script(const std::string& data_path, const std::string& png_path, const std::string& title,
                                  const std::vector<ChannelCalibration>& channels) {
  std::ostringstream out;
  out << "set terminal pngcairo size 1000,700 noenhanced\n"
      << "set output " << gnuplot_quoted(png_path) << "\n"
      << "set title " << gnuplot_quoted(title) << "\n"
      << "set logscale xy\nset format y '%.0e'\nset format x '%g'\nset grid xtics ytics mxtics mytics\nset datafile "
         "missing '-'\nset key outside right\n"
      << "set xlabel 'tau (s)'\nset ylabel 'overlapping Allan deviation (m/s^2)'\n"
      << "plot ";
  for (std::size_t i = 0; i < channels.size(); ++i) {
    const std::size_t column = 2 + 2 * i;
    out << (i ? ", \\\n     " : "") << gnuplot_quoted(data_path) << " using 1:" << column << ":" << column + 1
        << " with yerrorlines lc " << i + 1 << " pt 7 ps 0.5 title " << gnuplot_quoted(channels[i].name);
  }
  out << "\n";
  return out.str();
}

}  // namespace rimu::cal
