#include "daemon/config/strict_toml.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>

namespace rimu::strict_toml {
namespace {

std::string_view type_name(toml::node_type t, const Dialect& d) {
  switch (t) {
    case toml::node_type::none: return "nothing";
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return d.floating_point_name;
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
  }
  return "something";
}

std::uint32_t line_of_node(const toml::node& n) { return n.source().begin.line; }

}  // namespace

std::string format_shortest(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string format_max_digits10(double v) {
  std::ostringstream s;
  s.precision(std::numeric_limits<double>::max_digits10);
  s << v;
  return s.str();
}

std::string Dialect::wrong_type(std::string_view what, toml::node_type got_type) const {
  std::string text(expected);
  text.append(what).append(got).append(type_name(got_type, *this));
  return text;
}

std::string Dialect::describe(const NumberRange& r) const {
  if (std::isinf(r.max)) return std::string(r.min_inclusive ? ">= " : "> ") + format_number(r.min);
  if (std::isinf(r.min)) return std::string(r.max_inclusive ? "<= " : "< ") + format_number(r.max);
  std::string text(r.min_inclusive ? "[" : "(");
  text.append(format_number(r.min)).append(", ").append(format_number(r.max));
  text.append(r.max_inclusive ? "]" : ")");
  return text;
}

StrictTable::StrictTable(const toml::table& table, std::string name, const Dialect& dialect, ComplaintSink& sink)
    : table_(&table), name_(std::move(name)), dialect_(&dialect), sink_(&sink) {}

std::uint32_t StrictTable::line() const { return table_->source().begin.line; }

std::uint32_t StrictTable::line_of(std::string_view key) const {
  for (auto&& [k, v] : *table_) {
    if (k.str() != key) continue;
    const std::uint32_t key_line = k.source().begin.line;
    return dialect_->lines_from_keys && key_line > 0 ? key_line : line_of_node(v);
  }
  return line();
}

std::uint32_t StrictTable::line_of_value(const toml::node& value, std::string_view key) const {
  if (dialect_->lines_from_keys && has(key)) return line_of(key);
  return line_of_node(value);
}

void StrictTable::complain(std::string_view key, std::string message) const {
  complain_at(line_of(key), key, std::move(message));
}

void StrictTable::complain_at(std::uint32_t at_line, std::string_view key, std::string message) const {
  sink_->complain(at_line, name_, key, std::move(message));
}

void StrictTable::complain_about(const toml::node& value, std::string_view key, std::string message) const {
  complain_at(line_of_value(value, key), key, std::move(message));
}

// Unknown keys are refused: a misspelt key silently falling back to its default is the
// configuration bug that is hardest to see.
void StrictTable::allow_only(std::initializer_list<std::string_view> known,
                             std::initializer_list<std::pair<std::string_view, std::string_view>> removed) const {
  for (auto&& [k, v] : *table_) {
    if (std::find(known.begin(), known.end(), k.str()) != known.end()) continue;
    // A copy, not the binding: clang 14 cannot capture a structured binding in a lambda.
    const std::string_view key = k.str();
    const auto gone = std::find_if(removed.begin(), removed.end(), [key](const auto& r) { return r.first == key; });
    if (gone != removed.end()) {
      complain(k.str(), "removed: " + std::string(gone->second));
      continue;
    }
    std::string list;
    for (const std::string_view name : known) {
      if (!list.empty()) list += ", ";
      list += name;
    }
    const std::uint32_t key_line = k.source().begin.line;
    complain_at(key_line != 0 ? key_line : line_of_node(v), k.str(), "unknown key (known here: " + list + ")");
  }
}

std::optional<double> StrictTable::number(std::string_view key, const NumberRange& range) const {
  const toml::node* n = get(key);
  if (n == nullptr) return std::nullopt;
  double v = 0.0;
  if (const auto* f = n->as_floating_point()) {
    v = f->get();
  } else if (const auto* i = n->as_integer()) {
    v = static_cast<double>(i->get());
  } else {
    complain_about(*n, key, dialect_->wrong_type("a number", n->type()));
    return std::nullopt;
  }
  if (!std::isfinite(v) && !dialect_->not_finite.empty()) {
    complain_about(*n, key, std::string(dialect_->not_finite));
    return std::nullopt;
  }
  if (!std::isfinite(v) || !range.contains(v)) {
    complain_about(*n, key, dialect_->format_number(v) + std::string(dialect_->outside) + dialect_->describe(range));
    return std::nullopt;
  }
  return v;
}

std::optional<std::int64_t> StrictTable::integer(std::string_view key, std::int64_t min, std::int64_t max) const {
  const toml::node* n = get(key);
  if (n == nullptr) return std::nullopt;
  return integer_value(*n, key, min, max);
}

std::optional<std::int64_t> StrictTable::integer_value(const toml::node& value, std::string_view key, std::int64_t min,
                                                       std::int64_t max) const {
  const auto* i = value.as_integer();
  if (i == nullptr) {
    complain_about(value, key, dialect_->wrong_type("an integer", value.type()));
    return std::nullopt;
  }
  const std::int64_t v = i->get();
  if (v < min || v > max) {
    complain_about(value, key,
                   std::to_string(v) + std::string(dialect_->outside) + "[" + std::to_string(min) + ", " +
                       std::to_string(max) + "]");
    return std::nullopt;
  }
  return v;
}

std::optional<bool> StrictTable::boolean(std::string_view key) const {
  const toml::node* n = get(key);
  if (n == nullptr) return std::nullopt;
  if (const auto* b = n->as_boolean()) return b->get();
  complain_about(*n, key, dialect_->wrong_type("a boolean", n->type()));
  return std::nullopt;
}

std::optional<std::string> StrictTable::string(std::string_view key) const {
  const toml::node* n = get(key);
  if (n == nullptr) return std::nullopt;
  if (const auto* s = n->as_string()) return s->get();
  complain_about(*n, key, dialect_->wrong_type("a string", n->type()));
  return std::nullopt;
}

std::optional<std::vector<std::string>> StrictTable::string_list(std::string_view key) const {
  const toml::node* n = get(key);
  if (n == nullptr) return std::nullopt;
  const auto* a = n->as_array();
  if (a == nullptr) {
    complain_about(*n, key, dialect_->wrong_type("an array of strings", n->type()));
    return std::nullopt;
  }
  std::vector<std::string> values;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node& e = *a->get(i);
    const auto* s = e.as_string();
    if (s == nullptr) {
      complain_at(line_of_node(e), std::string(key) + '[' + std::to_string(i) + ']',
                  dialect_->wrong_type("a string", e.type()));
      return std::nullopt;
    }
    values.push_back(s->get());
  }
  return values;
}

const toml::table* StrictTable::subtable(std::string_view key) const {
  const toml::node* n = get(key);
  if (n == nullptr) return nullptr;
  if (!n->is_table()) {
    complain_about(*n, key, dialect_->wrong_type("a table", n->type()));
    return nullptr;
  }
  return n->as_table();
}

const toml::array* StrictTable::table_array(std::string_view key, std::string_view shown_as) const {
  const toml::node* n = get(key);
  if (n == nullptr) return nullptr;
  if (!n->is_array_of_tables()) {
    std::string what = "an array of tables ([[";
    what.append(shown_as).append("]])");
    complain_about(*n, key, dialect_->wrong_type(what, n->type()));
    return nullptr;
  }
  return n->as_array();
}

const toml::array* StrictTable::array(std::string_view key) const {
  const toml::node* n = get(key);
  if (n == nullptr) return nullptr;
  if (!n->is_array()) {
    complain_about(*n, key, dialect_->wrong_type("an array", n->type()));
    return nullptr;
  }
  return n->as_array();
}

}  // namespace rimu::strict_toml
