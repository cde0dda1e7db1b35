#pragma once
// The textual forms rimu-mc accepts for a faulty set ("1-2", "1") and an F/N range
// ("1:10", "1:10:0.5", "6"). Errors name the argument and say what is wrong with it.

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "fdi/sensor_set.hpp"

namespace rimu::mc {

class ArgumentError : public std::invalid_argument {
 public:
  explicit ArgumentError(const std::string& what) : std::invalid_argument(what) {}
};

// 1-based "I-J" (a double fault, I != J) or "I" (a single fault), each in 1..sensor_count.
// `option` is the argument's name for the message.
fdi::SensorSet parse_faulty_set(std::string_view option, std::string_view text, int sensor_count);

// "A" or "A:B" (step 1) or "A:B:STEP"; 0 <= A <= B, STEP > 0, at most kMaxRangePoints values.
// Values are A + i * STEP (no accumulated rounding), and B itself when it lies on the grid.
inline constexpr int kMaxRangePoints = 10000;
std::vector<double> parse_fn_range(std::string_view option, std::string_view text);

// A finite number, the whole of `text`.
double parse_number(std::string_view option, std::string_view text);

}  // namespace rimu::mc
