#pragma once
#include <stdexcept>
#include <string>

namespace rimu::fdi {

// Thrown at construction only (geometry, noise model, thresholds): a configuration the
// method cannot run on. The message names the offending sensor, value or property.
class ConfigurationError : public std::invalid_argument {
 public:
  explicit ConfigurationError(const std::string& what) : std::invalid_argument(what) {}
};

}  // namespace rimu::fdi
