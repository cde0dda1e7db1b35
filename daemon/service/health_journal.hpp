// Each sensor health transition as one structured journald entry, so an operator finds a
// sensor's history with `journalctl RIMU_SENSOR=3` and a fleet tool matches on MESSAGE_ID
// (the catalog, systemd/rimud.catalog, explains each id). docs/daemon.md, "journald".
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "fdi/health/health_status.hpp"

namespace rimu::daemon {

// Where a sensor comes from, for RIMU_NODE and RIMU_SOURCE.
struct JournalNode {
  std::uint32_t can_id = 0;
  std::string source;
};

// The fixed MESSAGE_ID of a transition into `state` (32 hex digits, sd-id128 style).
std::string_view journal_message_id(fdi::SensorState state);
// syslog priority of a transition into `state`: faulty LOG_ERR, stale and invalid
// LOG_WARNING, suspect LOG_NOTICE, ok LOG_INFO.
int journal_priority(fdi::SensorState state);

// The entry for sensor `sensor_1based` moving from (was_state, was_reason) to `now`: every
// field as "NAME=value", in a fixed order (MESSAGE first).
std::vector<std::string> transition_fields(int sensor_1based, const JournalNode& node, fdi::SensorState was_state,
                                           fdi::HealthReason was_reason, const fdi::SensorHealth& now);

// Whether stderr is the journal's stream (systemd.exec(5): JOURNAL_STREAM holds the
// "device:inode" of the stream it connected stdout/stderr to).
bool stderr_is_journal();

class HealthJournal {
 public:
  using Sink = std::function<void(const std::vector<std::string>& fields)>;

  // `sink` receives each entry; the default sends it with sd_journal_sendv.
  explicit HealthJournal(std::vector<JournalNode> nodes, Sink sink = {});

  // One entry per sensor whose state or reason differs from the last one seen. Before the
  // first, every sensor is what HEALTH says before data: settling, not_judged.
  void on_health(const fdi::HealthStatus& health);

  std::uint64_t entries_sent() const { return entries_; }

 private:
  struct Seen {
    fdi::SensorState state = fdi::SensorState::settling;
    fdi::HealthReason reason = fdi::HealthReason::not_judged;
  };

  std::vector<JournalNode> nodes_;
  std::vector<Seen> seen_;
  Sink sink_;
  std::uint64_t entries_ = 0;
};

}  // namespace rimu::daemon
