#pragma once
// What the layers rimud composes would refuse once the Pipeline is built, asked while the
// configuration is loaded, so that the loader can name the key and its line (the Pipeline can
// name only the layer). Plus what no layer refuses but must not run: a sensor that no parity
// relation involves, which FDI could never check (its confidence was 0/0).

#include <string>
#include <vector>

#include "daemon/config/daemon_config.hpp"
#include "fdi/geometry.hpp"

namespace rimu::daemon {

struct LayerProblem {
  std::string key;         // the setting, "fdi.flat_line_epochs"; empty when about node axes
  std::vector<int> nodes;  // 1-based, the nodes whose axes the problem is about
  std::string message;
};

// Every sensor in some parity relation of the full set (W = I - H (H^T H)^-1 H^T has a
// non-zero diagonal entry for it) and no two nodes on one axis (or opposite ones): a fault of
// one of them cannot be told from the other's, and with other nodes out the pair is all that
// is left to monitor them.
std::vector<LayerProblem> check_parity_coverage(const fdi::Geometry& geometry);

// check_parity_coverage, then the health engine and the aligner built exactly as the
// Pipeline builds them; their refusals, each with the key it is about.
std::vector<LayerProblem> check_layers(const DaemonConfig& config);

}  // namespace rimu::daemon
