#pragma once
// One table of a scenario file, read strictly (daemon/config/strict_toml.hpp, in the
// scenario files' wording): every key must be one the format knows, every value must have the
// right type and lie in its range, and the first complaint is thrown as a ScenarioError naming
// the file, the line, the table and the key.

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <toml++/toml.h>

#include "daemon/config/strict_toml.hpp"
#include "tools/sim/scenario_error.hpp"

namespace rimu::sim {

using strict_toml::NumberRange;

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
  // Throws the first complaint: a scenario file is fixed one mistake at a time.
  class ThrowFirst final : public strict_toml::ComplaintSink {
   public:
    explicit ThrowFirst(const std::string* file) : file_(file) {}
    [[noreturn]] void complain(std::uint32_t line, std::string_view table_name, std::string_view key,
                               std::string message) override;

   private:
    const std::string* file_;
  };

  strict_toml::StrictTable strict() const;

  mutable ThrowFirst sink_;
  const toml::table* table_;
  std::string label_;
  const std::string* file_;
};

// A number as the messages print it: the shortest text that reads back to the same double.
std::string format_number(double v);

}  // namespace rimu::sim
