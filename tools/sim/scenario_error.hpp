#pragma once
// A scenario (or a trajectory CSV it names) that cannot be simulated. The message names the
// file, the line and the key, so an integrator finds the mistake without reading the code.

#include <stdexcept>
#include <string>

namespace rimu::sim {

class ScenarioError : public std::runtime_error {
 public:
  // what(): "file:line: where: message" (": where" left out when empty, ":line" when 0).
  ScenarioError(const std::string& file, int line, const std::string& where, const std::string& message)
      : std::runtime_error(compose(file, line, where, message)), file_(file), line_(line), where_(where) {}

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& where() const { return where_; }

 private:
  static std::string compose(const std::string& file, int line, const std::string& where, const std::string& message) {
    // Appends rather than operator+: GCC 12 warns falsely (-Wrestrict) on "x" + std::string.
    std::string s = file;
    if (line > 0) s.append(":").append(std::to_string(line));
    s.append(": ");
    if (!where.empty()) s.append(where).append(": ");
    s.append(message);
    return s;
  }

  std::string file_;
  int line_ = 0;
  std::string where_;
};

// The scenario or CSV file could not be opened or read at all (not a mistake in its content).
class ScenarioUnreadable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace rimu::sim
