#pragma once
// One table of a scenario file, read strictly: every key must be one the format knows, every
// value must have the right type and lie in its range, and each complaint names the file, the
// line, the table and the key (ScenarioError).

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "tools/sim/scenario_error.hpp"

namespace rimu::sim {

struct NumberRange {
  double min = 0.0;
  double max = 0.0;
  bool min_inclusive = true;
  bool max_inclusive = true;

  bool contains(double v) const {
    return (min_inclusive ? v >= min : v > min) && (max_inclusive ? v <= max : v < max);
  }
  std::string describe() const;
};

class TomlSection {
 public:
  // `label` is how messages name the table: "[scenario]", "[[fault]] #2".
  TomlSection(const toml::table& table, std::string label, const std::string* file);

  const std::string& label() const { return label_; }
  const std::string& file() const { return *file_; }
  int line() const;  // where the table starts (0 when unknown)

  // Throws for the first key not in `known`, listing the known ones.
  void allow_only(std::initializer_list<std::string_view> known) const;

  bool has(std::string_view key) const { return table_->contains(key); }
  int line_of(std::string_view key) const;  // the key's line, or the table's when absent

  std::optional<double> optional_number(std::string_view key, const NumberRange& range) const;
  double number(std::string_view key, double fallback, const NumberRange& range) const;
  double required_number(std::string_view key, const NumberRange& range) const;
  std::optional<std::int64_t> optional_integer(std::string_view key, std::int64_t min, std::int64_t max) const;
  std::int64_t required_integer(std::string_view key, std::int64_t min, std::int64_t max) const;
  std::optional<std::string> optional_string(std::string_view key) const;
  std::string required_string(std::string_view key) const;

  // [name] below this table; nullopt when absent.
  std::optional<TomlSection> subtable(std::string_view key) const;
  // [[name]]: an array of tables, labelled "[[prefix]] #1", "#2"...
  std::vector<TomlSection> table_array(std::string_view key, std::string_view prefix) const;
  // An array value; nullptr when absent. Throws when present and not an array.
  const toml::array* array(std::string_view key) const;

  [[noreturn]] void fail(std::string_view key, const std::string& message) const;
  [[noreturn]] void fail_at(int line, std::string_view key, const std::string& message) const;

 private:
  const toml::node* find(std::string_view key) const;

  const toml::table* table_;
  std::string label_;
  const std::string* file_;
};

// A number as the messages print it: the shortest text that reads back to the same double.
std::string format_number(double v);

}  // namespace rimu::sim
