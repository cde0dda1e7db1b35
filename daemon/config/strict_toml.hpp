#pragma once
// Strict reading of TOML tables (toml++): every key must be one the format knows, every value
// must have the right type and lie in its range, and each complaint names the line and the
// key. rimud's configuration and rimu-sim's scenario files both read through this; a tool may
// link it, the daemon never links tool code.
//
// Two things stay with each caller, because users and tests already depend on them:
// - the wording (a Dialect): "expected a number, got a string" or "must be a number, not a
//   string", and how numbers are printed;
// - what happens to a complaint (a ComplaintSink): the daemon collects all of a file's
//   problems, the simulator stops at the first.

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <toml++/toml.h>

namespace rimu::strict_toml {

struct NumberRange {
  double min = 0.0;
  double max = 0.0;
  bool min_inclusive = true;
  bool max_inclusive = true;

  bool contains(double v) const { return (min_inclusive ? v >= min : v > min) && (max_inclusive ? v <= max : v < max); }
};

// The shortest text that reads back to the same double ("0.1").
std::string format_shortest(double v);
// Seventeen significant digits, as an ostream prints them ("0.10000000000000001").
std::string format_max_digits10(double v);

// How a caller's complaints are worded and placed.
struct Dialect {
  std::string_view floating_point_name;  // what a TOML float is called: "a float"
  std::string_view expected;             // before what was expected: "expected " / "must be "
  std::string_view got;                  // before what was found: ", got " / ", not "
  std::string_view outside;              // between a value and its range: " is outside "
  // Said of nan and inf; empty: they are out of range like any other number.
  std::string_view not_finite;
  // A complaint's line is its key's (`name = ...`) rather than its value's; the two differ
  // for a table opened by a dotted header before its own ([a.b] above [a]).
  bool lines_from_keys = false;
  std::string (*format_number)(double) = format_shortest;

  // "expected a table, got an integer" in this dialect.
  std::string wrong_type(std::string_view what, toml::node_type got_type) const;
  // "[0, 0.5]", "(0, 1)", ">= 0", "< 10": how a range is printed, numbers in this dialect.
  std::string describe(const NumberRange& range) const;
};

// Where complaints go. `table_name` is the name the caller gave the table, `key` the key in
// it (empty when the complaint is about the table itself).
class ComplaintSink {
 public:
  virtual ~ComplaintSink() = default;
  virtual void complain(std::uint32_t line, std::string_view table_name, std::string_view key, std::string message) = 0;
};

// One table, read strictly. A reader returns nothing both when the key is absent and when its
// value is refused (the complaint is then with the sink).
class StrictTable {
 public:
  StrictTable(const toml::table& table, std::string name, const Dialect& dialect, ComplaintSink& sink);

  const toml::table& table() const { return *table_; }
  const std::string& name() const { return name_; }
  const Dialect& dialect() const { return *dialect_; }
  ComplaintSink& sink() const { return *sink_; }

  std::uint32_t line() const;  // where the table starts (0 when unknown)
  // The line of `key` (of its name or value, as the dialect says), or the table's when absent.
  std::uint32_t line_of(std::string_view key) const;
  bool has(std::string_view key) const { return table_->contains(key); }
  const toml::node* get(std::string_view key) const { return table_->get(key); }

  // Complains of every key not in `known`, listing the known ones; a key in `removed` gets
  // its own message instead (what replaced it), and is not listed as known.
  void allow_only(std::initializer_list<std::string_view> known,
                  std::initializer_list<std::pair<std::string_view, std::string_view>> removed = {}) const;

  // Integers are accepted where a real number is expected.
  std::optional<double> number(std::string_view key, const NumberRange& range) const;
  std::optional<std::int64_t> integer(std::string_view key, std::int64_t min, std::int64_t max) const;
  std::optional<bool> boolean(std::string_view key) const;
  std::optional<std::string> string(std::string_view key) const;
  std::optional<std::vector<std::string>> string_list(std::string_view key) const;
  const toml::table* subtable(std::string_view key) const;
  // [[key]]; `shown_as` is how the complaint spells it: "[[shown_as]]".
  const toml::array* table_array(std::string_view key, std::string_view shown_as) const;
  const toml::array* array(std::string_view key) const;

  // An integer found elsewhere (an element of an array); `key` names it in the complaint.
  std::optional<std::int64_t> integer_value(const toml::node& value, std::string_view key, std::int64_t min,
                                            std::int64_t max) const;

  void complain(std::string_view key, std::string message) const;  // at line_of(key)
  void complain_at(std::uint32_t line, std::string_view key, std::string message) const;
  // At the line of `value` itself (or of its key, as the dialect says).
  void complain_about(const toml::node& value, std::string_view key, std::string message) const;

 private:
  std::uint32_t line_of_value(const toml::node& value, std::string_view key) const;

  const toml::table* table_;
  std::string name_;
  const Dialect* dialect_;
  ComplaintSink* sink_;
};

}  // namespace rimu::strict_toml
