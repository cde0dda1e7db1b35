#include "tools/sim/toml_section.hpp"

#include <charconv>
#include <cmath>

namespace rimu::sim {
namespace {

std::string_view type_name(toml::node_type t) {
  switch (t) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    case toml::node_type::none: break;
  }
  return "nothing";
}

int line_of_node(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

}  // namespace

std::string format_number(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string NumberRange::describe() const {
  if (std::isinf(max)) {
    return std::string(min_inclusive ? ">= " : "> ") + format_number(min);
  }
  if (std::isinf(min)) {
    return std::string(max_inclusive ? "<= " : "< ") + format_number(max);
  }
  return std::string(min_inclusive ? "[" : "(") + format_number(min) + ", " + format_number(max) +
         (max_inclusive ? "]" : ")");
}

TomlSection::TomlSection(const toml::table& table, std::string label, const std::string* file)
    : table_(&table), label_(std::move(label)), file_(file) {}

int TomlSection::line() const { return static_cast<int>(table_->source().begin.line); }

const toml::node* TomlSection::find(std::string_view key) const { return table_->get(key); }

int TomlSection::line_of(std::string_view key) const {
  for (auto&& [k, v] : *table_) {
    if (k.str() == key) {
      const int l = static_cast<int>(k.source().begin.line);
      return l > 0 ? l : line_of_node(v);
    }
  }
  return line();
}

void TomlSection::fail(std::string_view key, const std::string& message) const {
  fail_at(line_of(key), key, message);
}

void TomlSection::fail_at(int at_line, std::string_view key, const std::string& message) const {
  std::string where = label_;
  if (!key.empty()) where += ", key '" + std::string(key) + "'";
  throw ScenarioError(*file_, at_line, where, message);
}

void TomlSection::allow_only(std::initializer_list<std::string_view> known) const {
  for (auto&& [k, v] : *table_) {
    bool found = false;
    for (const std::string_view name : known) found = found || k.str() == name;
    if (found) continue;
    std::string list;
    for (const std::string_view name : known) {
      if (!list.empty()) list += ", ";
      list += name;
    }
    const int l = static_cast<int>(k.source().begin.line);
    fail_at(l > 0 ? l : line_of_node(v), k.str(), "unknown key (known here: " + list + ")");
  }
}

std::optional<double> TomlSection::optional_number(std::string_view key, const NumberRange& range) const {
  const toml::node* n = find(key);
  if (n == nullptr) return std::nullopt;
  if (!n->is_number()) fail(key, "must be a number, not " + std::string(type_name(n->type())));
  const double v = n->is_integer() ? static_cast<double>(n->as_integer()->get()) : n->as_floating_point()->get();
  if (!std::isfinite(v)) fail(key, "must be finite");
  if (!range.contains(v)) fail(key, format_number(v) + " is outside " + range.describe());
  return v;
}

double TomlSection::number(std::string_view key, double fallback, const NumberRange& range) const {
  return optional_number(key, range).value_or(fallback);
}

double TomlSection::required_number(std::string_view key, const NumberRange& range) const {
  const std::optional<double> v = optional_number(key, range);
  if (!v) fail(key, "is required");
  return *v;
}

std::optional<std::int64_t> TomlSection::optional_integer(std::string_view key, std::int64_t min,
                                                          std::int64_t max) const {
  const toml::node* n = find(key);
  if (n == nullptr) return std::nullopt;
  if (!n->is_integer()) fail(key, "must be an integer, not " + std::string(type_name(n->type())));
  const std::int64_t v = n->as_integer()->get();
  if (v < min || v > max) {
    fail(key, std::to_string(v) + " is outside [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  }
  return v;
}

std::int64_t TomlSection::required_integer(std::string_view key, std::int64_t min, std::int64_t max) const {
  const std::optional<std::int64_t> v = optional_integer(key, min, max);
  if (!v) fail(key, "is required");
  return *v;
}

std::optional<std::string> TomlSection::optional_string(std::string_view key) const {
  const toml::node* n = find(key);
  if (n == nullptr) return std::nullopt;
  if (!n->is_string()) fail(key, "must be a string, not " + std::string(type_name(n->type())));
  return n->as_string()->get();
}

std::string TomlSection::required_string(std::string_view key) const {
  std::optional<std::string> v = optional_string(key);
  if (!v) fail(key, "is required");
  return *v;
}

std::optional<TomlSection> TomlSection::subtable(std::string_view key) const {
  const toml::node* n = find(key);
  if (n == nullptr) return std::nullopt;
  if (!n->is_table()) fail(key, "must be a table, not " + std::string(type_name(n->type())));
  // "[bus]" + "background" -> "[bus.background]". Appends: GCC 12 warns falsely on "[" + string.
  std::string label = "[";
  if (!label_.empty()) label.append(label_, 1, label_.size() - 2).append(".");
  label.append(key).append("]");
  return TomlSection(*n->as_table(), label, file_);
}

std::vector<TomlSection> TomlSection::table_array(std::string_view key, std::string_view prefix) const {
  std::vector<TomlSection> out;
  const toml::node* n = find(key);
  if (n == nullptr) return out;
  const toml::array* a = n->as_array();
  if (a == nullptr || !a->is_array_of_tables()) {
    fail(key, "must be an array of tables ([[" + std::string(prefix) + "]]), not " +
                  std::string(type_name(n->type())));
  }
  int index = 0;
  for (const toml::node& element : *a) {
    ++index;
    out.emplace_back(*element.as_table(), "[[" + std::string(prefix) + "]] #" + std::to_string(index), file_);
  }
  return out;
}

const toml::array* TomlSection::array(std::string_view key) const {
  const toml::node* n = find(key);
  if (n == nullptr) return nullptr;
  if (!n->is_array()) fail(key, "must be an array, not " + std::string(type_name(n->type())));
  return n->as_array();
}

}  // namespace rimu::sim
