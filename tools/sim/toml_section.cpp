#include "tools/sim/toml_section.hpp"

namespace rimu::sim {
namespace {

// The scenario files' wording, older than the shared reader: "must be a number, not a float".
constexpr strict_toml::Dialect kScenarioDialect{
    .floating_point_name = "a float",
    .expected = "must be ",
    .got = ", not ",
    .outside = " is outside ",
    .not_finite = "must be finite",
    .lines_from_keys = true,
    .format_number = strict_toml::format_shortest,
};

std::string where(const std::string& label, std::string_view key) {
  std::string text = label;
  if (!key.empty()) text += ", key '" + std::string(key) + "'";
  return text;
}

}  // namespace

std::string format_number(double v) { return strict_toml::format_shortest(v); }

void TomlSection::ThrowFirst::complain(std::uint32_t line, std::string_view table_name, std::string_view key,
                                       std::string message) {
  throw ScenarioError(*file_, static_cast<int>(line), where(std::string(table_name), key), message);
}

TomlSection::TomlSection(const toml::table& table, std::string label, const std::string* file)
    : sink_(file), table_(&table), label_(std::move(label)), file_(file) {}

strict_toml::StrictTable TomlSection::strict() const {
  return strict_toml::StrictTable(*table_, label_, kScenarioDialect, sink_);
}

int TomlSection::line() const { return static_cast<int>(table_->source().begin.line); }

int TomlSection::line_of(std::string_view key) const { return static_cast<int>(strict().line_of(key)); }

void TomlSection::fail(std::string_view key, const std::string& message) const { fail_at(line_of(key), key, message); }

void TomlSection::fail_at(int at_line, std::string_view key, const std::string& message) const {
  throw ScenarioError(*file_, at_line, where(label_, key), message);
}

void TomlSection::allow_only(std::initializer_list<std::string_view> known) const { strict().allow_only(known); }

std::optional<double> TomlSection::optional_number(std::string_view key, const NumberRange& range) const {
  return strict().number(key, range);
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
  return strict().integer(key, min, max);
}

std::int64_t TomlSection::required_integer(std::string_view key, std::int64_t min, std::int64_t max) const {
  const std::optional<std::int64_t> v = optional_integer(key, min, max);
  if (!v) fail(key, "is required");
  return *v;
}

std::optional<std::string> TomlSection::optional_string(std::string_view key) const { return strict().string(key); }

std::string TomlSection::required_string(std::string_view key) const {
  std::optional<std::string> v = optional_string(key);
  if (!v) fail(key, "is required");
  return *v;
}

std::optional<TomlSection> TomlSection::subtable(std::string_view key) const {
  const toml::table* t = strict().subtable(key);
  if (t == nullptr) return std::nullopt;
  // "[bus]" + "background" -> "[bus.background]". Appends: GCC 12 warns falsely on "[" + string.
  std::string label = "[";
  if (!label_.empty()) label.append(label_, 1, label_.size() - 2).append(".");
  label.append(key).append("]");
  return TomlSection(*t, label, file_);
}

std::vector<TomlSection> TomlSection::table_array(std::string_view key, std::string_view prefix) const {
  std::vector<TomlSection> out;
  const toml::array* a = strict().table_array(key, prefix);
  if (a == nullptr) return out;
  int index = 0;
  for (const toml::node& element : *a) {
    ++index;
    out.emplace_back(*element.as_table(), "[[" + std::string(prefix) + "]] #" + std::to_string(index), file_);
  }
  return out;
}

const toml::array* TomlSection::array(std::string_view key) const { return strict().array(key); }

}  // namespace rimu::sim
