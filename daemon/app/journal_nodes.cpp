#include "daemon/app/journal_nodes.hpp"

namespace rimu::daemon {

std::vector<JournalNode> journal_nodes(const DaemonConfig& config) {
  std::vector<JournalNode> nodes;
  nodes.reserve(config.nodes.size());
  for (const NodeConfig& n : config.nodes) nodes.push_back(JournalNode{n.can_id, n.source});
  return nodes;
}

}  // namespace rimu::daemon
