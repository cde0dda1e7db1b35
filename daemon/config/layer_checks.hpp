#pragma once
// What the layers rimud composes would refuse once the Pipeline is built, asked while the
// configuration is loaded, so that the loader can name the key and its line (the Pipeline can
// name only the layer). Plus what no layer refuses but must not run: a sensor that no parity
// relation involves, which FDI could never check (its confidence was 0/0).

#include <string>
#include <string_view>
#include <vector>

#include "daemon/config/daemon_config.hpp"
#include "drivers/alignment/configuration_error.hpp"
#include "fdi/configuration_error.hpp"
#include "fdi/geometry.hpp"

namespace rimu::daemon {

struct LayerProblem {
  std::string key;         // the setting, "fdi.flat_line_epochs"; empty when about node axes
  std::vector<int> nodes;  // 1-based, the nodes whose axes the problem is about
  std::string message;
};

// fdi::check_parity_coverage's findings (every sensor in some parity relation, no two nodes
// on one axis or opposite ones), told in nodes.
std::vector<LayerProblem> check_parity_coverage(const fdi::Geometry& geometry);

// The TOML key of the setting an fdi::ConfigurationError is about ("fdi.flat_line_epochs").
std::string_view toml_key_of(fdi::Setting setting);

// The TOML key of the setting a drivers::alignment::ConfigurationError is about
// ("alignment.latency_budget_us"); "alignment" for the settings the TOML does not expose.
std::string_view toml_key_of(drivers::alignment::Setting setting);

// check_parity_coverage, then the health engine and the aligner built exactly as the
// Pipeline builds them; their refusals, each with the key it is about.
std::vector<LayerProblem> check_layers(const DaemonConfig& config);

}  // namespace rimu::daemon
