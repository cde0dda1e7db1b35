#include "tools/mc/argument_parsing.hpp"

#include <charconv>
#include <cmath>
#include <cstdlib>

namespace rimu::mc {
namespace {

std::string quoted(std::string_view option, std::string_view text) {
  return std::string(option) + " '" + std::string(text) + "'";
}

int parse_sensor(std::string_view option, std::string_view whole, std::string_view part, int sensor_count) {
  int value = 0;
  const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), value);
  if (part.empty() || ec != std::errc() || end != part.data() + part.size()) {
    throw ArgumentError(quoted(option, whole) + ": '" + std::string(part) +
                        "' is not a sensor number (expected I-J or I)");
  }
  if (value < 1 || value > sensor_count) {
    throw ArgumentError(quoted(option, whole) + ": sensor " + std::to_string(value) + " is not one of 1.." +
                        std::to_string(sensor_count));
  }
  return value - 1;
}

}  // namespace

double parse_number(std::string_view option, std::string_view text) {
  const std::string owned(text);
  char* end = nullptr;
  const double value = std::strtod(owned.c_str(), &end);
  if (owned.empty() || end != owned.c_str() + owned.size() || !std::isfinite(value)) {
    throw ArgumentError(quoted(option, text) + ": not a finite number");
  }
  return value;
}

fdi::SensorSet parse_faulty_set(std::string_view option, std::string_view text, int sensor_count) {
  const std::size_t dash = text.find('-');
  if (dash == std::string_view::npos) return fdi::SensorSet{parse_sensor(option, text, text, sensor_count)};
  const int i = parse_sensor(option, text, text.substr(0, dash), sensor_count);
  const int j = parse_sensor(option, text, text.substr(dash + 1), sensor_count);
  if (i == j) throw ArgumentError(quoted(option, text) + ": a double fault needs two different sensors");
  return fdi::SensorSet{i, j};
}

std::vector<double> parse_fn_range(std::string_view option, std::string_view text) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t colon = text.find(':', start);
    parts.push_back(text.substr(start, colon == std::string_view::npos ? std::string_view::npos : colon - start));
    if (colon == std::string_view::npos) break;
    start = colon + 1;
  }
  if (parts.size() > 3) throw ArgumentError(quoted(option, text) + ": expected A, A:B or A:B:STEP");
  auto value = [&](std::string_view part, const char* what) {
    try {
      return parse_number(option, part);
    } catch (const ArgumentError&) {
      throw ArgumentError(quoted(option, text) + ": " + what + " '" + std::string(part) + "' is not a finite number");
    }
  };
  const double first = value(parts[0], "start");
  const double last = parts.size() >= 2 ? value(parts[1], "end") : first;
  const double step = parts.size() == 3 ? value(parts[2], "step") : 1.0;
  if (first < 0.0) throw ArgumentError(quoted(option, text) + ": F/N must not be negative");
  if (last < first) {
    throw ArgumentError(quoted(option, text) + ": the end " + std::string(parts[1]) + " is below the start " +
                        std::string(parts[0]));
  }
  if (!(step > 0.0)) throw ArgumentError(quoted(option, text) + ": the step must be positive");
  // The tolerance keeps "1:10:0.1" ending at 10 although 0.1 has no exact binary form.
  const double count = std::floor((last - first) / step + 1e-9) + 1.0;
  if (count > kMaxRangePoints) {
    throw ArgumentError(quoted(option, text) + ": more than " + std::to_string(kMaxRangePoints) + " F/N values");
  }
  std::vector<double> values;
  values.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < static_cast<int>(count); ++i) values.push_back(first + i * step);
  return values;
}

}  // namespace rimu::mc
