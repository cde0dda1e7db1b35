#pragma once
// What is wrong with a configuration file, each problem with its file, line and key, in the
// "file:line: key: message" form compilers use, so editors can jump to it.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace rimu::daemon {

// sysexits.h EX_CONFIG: "something was found in an unconfigured or misconfigured state".
inline constexpr int kExitConfigError = 78;

struct ConfigProblem {
  std::string file;
  std::uint32_t line = 0;  // 1-based; 0 when the problem has no single line (a missing file)
  std::string key;         // dotted path, "fdi.persistence_k", "source[1].port"; may be empty
  std::string message;

  std::string to_string() const;
};

class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(std::vector<ConfigProblem> problems);
  const std::vector<ConfigProblem>& problems() const { return problems_; }

 private:
  std::vector<ConfigProblem> problems_;
};

}  // namespace rimu::daemon
