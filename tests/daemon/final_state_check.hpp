#pragma once
// A scenario's truth against a final HEALTH object: each node's final state must be the
// truth's (marginal nodes, which the truth itself cannot call, excepted). One rule shared
// by the host replay regression (scenario_replay_check) and the QEMU system test's verdict
// inside the guest (tests/system/daemon/health_verdict.cpp), so the offline and the online
// paths are judged the same way.

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rimu::test {

// One message per node whose final state differs from the truth's; empty when all agree.
// A HEALTH object without the node's sensor entry is a mismatch, not an exception.
inline std::vector<std::string> final_state_mismatches(const nlohmann::json& truth,
                                                       const nlohmann::json& final_health) {
  std::vector<std::string> out;
  const nlohmann::json& sensors = final_health.contains("sensors") ? final_health["sensors"] : nlohmann::json::array();
  for (const nlohmann::json& node : truth.at("nodes")) {
    const int k = node.at("node").get<int>();
    const nlohmann::json& expected = node.at("expected");
    if (expected.at("marginal").get<bool>()) continue;
    const auto i = static_cast<std::size_t>(k - 1);
    if (!sensors.is_array() || i >= sensors.size()) {
      out.push_back("node " + std::to_string(k) + " is missing from the HEALTH object's sensors");
      continue;
    }
    const nlohmann::json& got = sensors[i];
    if (got.value("state", "") != expected.at("state").get<std::string>()) {
      const std::string note = expected.value("note", "");
      out.push_back("node " + std::to_string(k) + " ends " + got.value("state", "?") + " (" + got.value("reason", "?") +
                    "), truth says " + expected.at("state").get<std::string>() + " (" + expected.value("reason", "?") +
                    ")" + (note.empty() ? "" : ": " + note));
    }
  }
  return out;
}

}  // namespace rimu::test
