#pragma once
// How the configuration loader reads its TOML: the strict reader (strict_toml.hpp) in the
// configuration's wording ("expected a number, got a string", numbers to 17 digits), tables
// named by dotted key ("fdi.sequential", "node[2]"), and every problem of a file collected
// (up to a limit) so that one run of `rimud --check-config` lists them all.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "daemon/config/config_error.hpp"
#include "daemon/config/strict_toml.hpp"

namespace rimu::daemon {

using strict_toml::NumberRange;
using strict_toml::StrictTable;

// [lo, hi] and (lo, hi].
inline NumberRange closed(double lo, double hi) { return {lo, hi, true, true}; }
inline NumberRange above(double lo, double hi) { return {lo, hi, false, true}; }

// "fdi" + "sequential" -> "fdi.sequential"; either part may be empty.
std::string key_path(std::string_view prefix, std::string_view key);
// "source" + 1 -> "source[1]".
std::string indexed(std::string_view array, std::size_t i);
std::string format_number(double v);  // as the configuration's messages print numbers

// A file's problems, in the order found.
class ProblemList final : public strict_toml::ComplaintSink {
 public:
  explicit ProblemList(std::string file) : file_(std::move(file)) {}

  // `key` is the dotted path, "source[1].port".
  void add(std::uint32_t line, std::string key, std::string message);
  void complain(std::uint32_t line, std::string_view table_name, std::string_view key, std::string message) override;

  bool failed() const { return !problems_.empty(); }
  std::vector<ConfigProblem> take() { return std::move(problems_); }
  const std::string& file() const { return file_; }

  StrictTable root(const toml::table& document);

 private:
  std::string file_;
  std::vector<ConfigProblem> problems_;
};

// [key] of `parent`, named "parent.key"; nullopt when absent or not a table (a problem).
std::optional<StrictTable> child_table(const StrictTable& parent, std::string_view key);
// The tables of [[key]] of `parent`, named "key[0]", "key[1]"...
std::vector<StrictTable> child_tables(const StrictTable& parent, std::string_view key);

// Sets `out` from a value that was read (and is in range); false when there was none.
template <class T, class V>
bool assign_if(T& out, const std::optional<V>& value) {
  if (!value) return false;
  out = static_cast<T>(*value);
  return true;
}

}  // namespace rimu::daemon
