#pragma once
// Which node and source each sensor is, as the journal's entries name them.

#include <vector>

#include "daemon/config/daemon_config.hpp"
#include "daemon/service/health_journal.hpp"

namespace rimu::daemon {

std::vector<JournalNode> journal_nodes(const DaemonConfig& config);

}  // namespace rimu::daemon
