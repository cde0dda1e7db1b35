#include "tools/cal/static_record.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "drivers/transport/sample_codec.hpp"
#include "replay/candump/candump_reader.hpp"

namespace rimu::cal {
namespace {

std::string hex_id(std::uint32_t id) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%03X", id);
  return text;
}

bool in_window(double t_s, const RecordWindow& w) {
  return t_s >= w.start_s && (!w.duration_s || t_s < w.start_s + *w.duration_s);
}

void keep(Channel& c, double value, double t_s) {
  if (c.samples.empty()) c.first_time_s = t_s;
  c.last_time_s = t_s;
  c.samples.push_back(value);
}

// "no sample of node 3 (0x303)": and, when frames came on identifiers that are no node's,
// which ones, since a wrong base ID is the usual cause.
std::string missing_node_message(const StaticRecord& r, const Channel& c, const RecordWindow& w) {
  std::string text =
      r.source + ": no sample of node " + std::to_string(c.number) + " (CAN ID " + hex_id(*c.can_id) + ")";
  if (w.start_s > 0.0 || w.duration_s) text += " in the chosen window";
  if (!r.unknown_ids.empty()) {
    text += "; frames came on other identifiers:";
    int shown = 0;
    for (const auto& [id, count] : r.unknown_ids) {
      if (++shown > 8) {
        text += " ...";
        break;
      }
      text += " " + hex_id(id) + " (" + std::to_string(count) + ")";
    }
    text += " (is --base-id right? node k is base + k)";
  }
  return text;
}

double parse_number(std::string_view field, const std::string& where) {
  while (!field.empty() && (field.front() == ' ' || field.front() == '\t')) field.remove_prefix(1);
  while (!field.empty() && (field.back() == ' ' || field.back() == '\t' || field.back() == '\r'))
    field.remove_suffix(1);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), v);
  if (ec != std::errc() || end != field.data() + field.size() || !std::isfinite(v)) {
    throw RecordError(where + ": '" + std::string(field) + "' is not a finite number", kExitDataError);
  }
  return v;
}

std::vector<std::string_view> split_commas(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t from = 0;
  for (std::size_t i = 0; i <= line.size(); ++i) {
    if (i == line.size() || line[i] == ',') {
      fields.push_back(line.substr(from, i - from));
      from = i + 1;
    }
  }
  return fields;
}

}  // namespace

double Channel::measured_rate_hz() const {
  if (samples.size() < 2 || !(last_time_s > first_time_s)) return 0.0;
  return static_cast<double>(samples.size() - 1) / (last_time_s - first_time_s);
}

bool looks_like_candump(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    return line[first] == '(';
  }
  return false;
}

StaticRecord read_candump_record(const std::string& path, const NodeSelection& nodes, const RecordWindow& window) {
  std::unique_ptr<replay::CandumpReader> reader;
  try {
    reader = std::make_unique<replay::CandumpReader>(path);
  } catch (const std::runtime_error& e) {
    throw RecordError(e.what(), kExitNoInput);
  }
  const drivers::NodeIdMap map(nodes.base_id, nodes.node_count);  // NodeIdMapError names the base
  drivers::SampleDecoder decoder(map);
  StaticRecord r;
  r.source = path;
  for (int k = 1; k <= nodes.node_count; ++k) {
    Channel c;
    c.name = "node " + std::to_string(k);
    c.number = k;
    c.can_id = map.id_of(k);
    r.channels.push_back(std::move(c));
  }
  replay::CandumpRecord record;
  std::optional<std::int64_t> first_ns;
  while (reader->next(record)) {
    if (!first_ns) first_ns = record.time_ns;
    ++r.frames;
    const double t_s = static_cast<double>(record.time_ns - *first_ns) * 1e-9;
    const auto sample = decoder.decode({record.frame, record.time_ns, 0});
    if (!sample) {
      if (!record.frame.extended && !record.frame.error && !map.node_of(record.frame.id))
        ++r.unknown_ids[record.frame.id];
      continue;
    }
    if (!in_window(t_s, window)) continue;
    Channel& c = r.channels[static_cast<std::size_t>(sample->node - 1)];
    if (!sample->has_value) {
      ++c.no_value;
      continue;
    }
    if (sample->status & drivers::kNodeSaturated) ++c.saturated;
    keep(c, sample->specific_force_mps2, t_s);
  }
  r.invalid_lines = reader->counts().invalid;
  if (r.frames == 0) {
    std::string text = path + ": no CAN frame in the file";
    if (!reader->problems().empty()) text += " (first problem: " + reader->problem_report().substr(0, 200) + ")";
    throw RecordError(text, kExitDataError);
  }
  for (const Channel& c : r.channels) {
    if (c.samples.empty()) throw RecordError(missing_node_message(r, c, window), kExitDataError);
  }
  return r;
}

StaticRecord read_csv_record(const std::string& path, const RecordWindow& window) {
  std::ifstream in(path);
  if (!in) throw RecordError(path + ": cannot open", kExitNoInput);
  StaticRecord r;
  r.source = path;
  std::string line;
  std::uint64_t line_number = 0;
  std::optional<double> first_time;
  while (std::getline(in, line)) {
    ++line_number;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const auto fields = split_commas(line);
    const std::string where = path + ":" + std::to_string(line_number);
    if (r.channels.empty()) {
      if (fields.size() < 2)
        throw RecordError(where + ": need a time column and at least one data column", kExitDataError);
      const bool header = !std::isdigit(static_cast<unsigned char>(line[first])) && line[first] != '-' &&
                          line[first] != '.';
      for (std::size_t i = 1; i < fields.size(); ++i) {
        Channel c;
        c.number = static_cast<int>(i);
        c.name = header ? std::string(fields[i]) : "column " + std::to_string(i + 1);
        r.channels.push_back(std::move(c));
      }
      if (header) continue;
    }
    if (fields.size() != r.channels.size() + 1) {
      throw RecordError(where + ": " + std::to_string(fields.size()) + " columns, the first row has " +
                            std::to_string(r.channels.size() + 1),
                        kExitDataError);
    }
    const double time = parse_number(fields[0], where + ": column 1 (time_s)");
    if (!first_time) first_time = time;
    ++r.frames;
    const double t_s = time - *first_time;
    if (!in_window(t_s, window)) continue;
    for (std::size_t i = 0; i < r.channels.size(); ++i) {
      keep(r.channels[i], parse_number(fields[i + 1], where + ": column " + std::to_string(i + 2)), t_s);
    }
  }
  if (r.channels.empty() || r.frames == 0) throw RecordError(path + ": no data rows", kExitDataError);
  if (r.channels.front().samples.empty()) throw RecordError(path + ": no row in the chosen window", kExitDataError);
  return r;
}

}  // namespace rimu::cal
