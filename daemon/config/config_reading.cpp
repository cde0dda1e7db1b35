#include "daemon/config/config_reading.hpp"

namespace rimu::daemon {
namespace {

constexpr std::size_t kMaxProblems = 50;  // past this, a file is hopeless; stop listing

// The configuration's wording, older than the shared reader: "expected a number, got a string".
constexpr strict_toml::Dialect kConfigDialect{
    .floating_point_name = "a floating-point number",
    .expected = "expected ",
    .got = ", got ",
    .outside = " is out of range ",
    .not_finite = "",
    .lines_from_keys = false,
    .format_number = strict_toml::format_max_digits10,
};

}  // namespace

std::string key_path(std::string_view prefix, std::string_view key) {
  if (prefix.empty()) return std::string(key);
  std::string path(prefix);
  if (key.empty()) return path;
  path += '.';
  path += key;
  return path;
}

std::string indexed(std::string_view array, std::size_t i) {
  return std::string(array) + '[' + std::to_string(i) + ']';
}

std::string format_number(double v) { return kConfigDialect.format_number(v); }

void ProblemList::add(std::uint32_t line, std::string key, std::string message) {
  if (problems_.size() < kMaxProblems) {
    problems_.push_back(ConfigProblem{file_, line, std::move(key), std::move(message)});
  }
}

void ProblemList::complain(std::uint32_t line, std::string_view table_name, std::string_view key, std::string message) {
  add(line, key_path(table_name, key), std::move(message));
}

StrictTable ProblemList::root(const toml::table& document) { return StrictTable(document, "", kConfigDialect, *this); }

std::optional<StrictTable> child_table(const StrictTable& parent, std::string_view key) {
  const toml::table* t = parent.subtable(key);
  if (t == nullptr) return std::nullopt;
  return StrictTable(*t, key_path(parent.name(), key), parent.dialect(), parent.sink());
}

std::vector<StrictTable> child_tables(const StrictTable& parent, std::string_view key) {
  std::vector<StrictTable> tables;
  const toml::array* a = parent.table_array(key, key);
  if (a == nullptr) return tables;
  for (std::size_t i = 0; i < a->size(); ++i) {
    tables.emplace_back(*a->get(i)->as_table(), indexed(key_path(parent.name(), key), i), parent.dialect(),
                        parent.sink());
  }
  return tables;
}

}  // namespace rimu::daemon
