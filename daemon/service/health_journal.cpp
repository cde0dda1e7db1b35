#include "daemon/service/health_journal.hpp"

#include <sys/stat.h>
#include <sys/uio.h>
#include <syslog.h>
#include <systemd/sd-journal.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

namespace rimu::daemon {
namespace {

std::string hex_id(std::uint32_t id) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%03X", static_cast<unsigned>(id));
  return buf;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

void send_to_journald(const std::vector<std::string>& fields) {
  std::vector<iovec> iov;
  iov.reserve(fields.size());
  for (const std::string& f : fields) iov.push_back(iovec{const_cast<char*>(f.data()), f.size()});
  // A journal that is gone (journald restarting) costs this entry, never the daemon.
  (void)sd_journal_sendv(iov.data(), static_cast<int>(iov.size()));
}

}  // namespace

std::string_view journal_message_id(fdi::SensorState state) {
  switch (state) {
    case fdi::SensorState::ok: return "8190f742191642bb82df6243e4a245e8";
    case fdi::SensorState::suspect: return "4361e2c9aa2143a6906d01d945875eae";
    case fdi::SensorState::faulty: return "ada6f6e9335143f58cf4fc0c5f6b32c6";
    case fdi::SensorState::stale: return "44ca101850934e74bbe6ee826838ac1b";
    case fdi::SensorState::invalid: return "0d4027f035c5453c953d459096b1bfdd";
    case fdi::SensorState::settling: return "d869d44baaa748a59e21a460013f5d09";
  }
  return "00000000000000000000000000000000";
}

int journal_priority(fdi::SensorState state) {
  switch (state) {
    case fdi::SensorState::ok:
    case fdi::SensorState::settling: return LOG_INFO;  // not judged yet: a start, not a failure
    case fdi::SensorState::suspect: return LOG_NOTICE;
    // Latched out of FDI until a reset: the hardware needs attention.
    case fdi::SensorState::faulty: return LOG_ERR;
    case fdi::SensorState::stale:
    case fdi::SensorState::invalid: return LOG_WARNING;
  }
  return LOG_WARNING;
}

std::vector<std::string> transition_fields(int sensor_1based, const JournalNode& node, fdi::SensorState was_state,
                                           fdi::HealthReason was_reason, const fdi::SensorHealth& now) {
  const std::string state(fdi::to_string(now.state));
  const std::string reason(fdi::to_string(now.reason));
  std::string message = "sensor " + std::to_string(sensor_1based) + " (node " + hex_id(node.can_id) + " on " +
                        node.source + "): " + state;
  if (now.reason != fdi::HealthReason::none) message += " (" + reason + ")";
  message += ", was " + std::string(fdi::to_string(was_state));
  if (was_reason != fdi::HealthReason::none) message += " (" + std::string(fdi::to_string(was_reason)) + ")";
  if (now.state == fdi::SensorState::faulty)
    message += "; fault estimate " + number(now.fault_estimate_mps2) + " m/s^2";
  return {
      "MESSAGE=" + message,
      "MESSAGE_ID=" + std::string(journal_message_id(now.state)),
      "PRIORITY=" + std::to_string(journal_priority(now.state)),
      "RIMU_SENSOR=" + std::to_string(sensor_1based),
      "RIMU_NODE=" + hex_id(node.can_id),
      "RIMU_SOURCE=" + node.source,
      "RIMU_STATE=" + state,
      "RIMU_REASON=" + reason,
      "RIMU_PREVIOUS_STATE=" + std::string(fdi::to_string(was_state)),
      "RIMU_FAULT_ESTIMATE=" + number(now.fault_estimate_mps2),
      "RIMU_BIAS_ESTIMATE=" + number(now.bias_estimate_mps2),
      "RIMU_CONFIDENCE=" + number(now.confidence),
      "RIMU_ISOLATIONS=" + std::to_string(now.isolations),
  };
}

bool stderr_is_journal() {
  const char* stream = std::getenv("JOURNAL_STREAM");
  if (stream == nullptr) return false;
  unsigned long long dev = 0;
  unsigned long long ino = 0;
  if (std::sscanf(stream, "%llu:%llu", &dev, &ino) != 2) return false;
  struct stat st {};
  if (::fstat(2, &st) != 0) return false;
  return static_cast<unsigned long long>(st.st_dev) == dev && static_cast<unsigned long long>(st.st_ino) == ino;
}

HealthJournal::HealthJournal(std::vector<JournalNode> nodes, Sink sink)
    : nodes_(std::move(nodes)), seen_(nodes_.size()), sink_(sink ? std::move(sink) : Sink(send_to_journald)) {}

void HealthJournal::on_health(const fdi::HealthStatus& health) {
  const auto n = std::min(seen_.size(), static_cast<std::size_t>(health.sensor_count));
  for (std::size_t i = 0; i < n; ++i) {
    const fdi::SensorHealth& now = health.sensors[i];
    Seen& was = seen_[i];
    if (now.state == was.state && now.reason == was.reason) continue;
    sink_(transition_fields(static_cast<int>(i) + 1, nodes_[i], was.state, was.reason, now));
    was = Seen{now.state, now.reason};
    ++entries_;
  }
}

}  // namespace rimu::daemon
