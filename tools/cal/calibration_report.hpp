#pragma once
// A static record's noise, per channel, and what rimu-cal prints and writes of it: the table,
// the `[[node]]` sigma lines of rimud.toml, the Allan curves as a data table and the gnuplot
// script that draws them.

#include <optional>
#include <string>
#include <vector>

#include "tools/cal/allan_deviation.hpp"
#include "tools/cal/static_record.hpp"

namespace rimu::cal {

struct ChannelCalibration {
  std::string name;
  int number = 0;
  std::optional<std::uint32_t> can_id;
  std::size_t samples = 0;
  double mean_mps2 = 0.0;
  double rate_hz = 0.0;
  bool rate_measured = true;  // false when given (--rate)
  std::vector<AllanPoint> curve;
  NoiseParameters noise;
};

// Throws RecordError (65) naming the channel when it has fewer than kMinSamples samples or
// no noise at all, or when no rate is given and the channel's cannot be measured.
std::vector<ChannelCalibration> calibrate(const StaticRecord& record, std::optional<double> rate_hz);

std::string render_calibration_table(const StaticRecord& record, const std::vector<ChannelCalibration>& channels);
// `[[node]]` / `id = k` / `sigma_mps2 = ...` for each channel, with a comment saying where
// the numbers come from; paste into rimud.toml.
std::string render_node_sigma_lines(const StaticRecord& record, const std::vector<ChannelCalibration>& channels);
// One row per tau: tau_s, then each channel's deviation and its one-sigma error ('-' where a
// channel's curve is shorter).
std::string render_allan_table(const std::vector<ChannelCalibration>& channels);
std::string render_gnuplot_script(const std::string& data_path, const std::string& png_path, const std::string& title,
                                  const std::vector<ChannelCalibration>& channels);

}  // namespace rimu::cal
