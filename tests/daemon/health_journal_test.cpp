// The journald entries of health transitions (daemon/service/health_journal.hpp): which
// fields, with which values, for which changes, and that each MESSAGE_ID is in the catalog.
#include "daemon/service/health_journal.hpp"

#include <sys/stat.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace rimu::daemon {
namespace {

using fdi::HealthReason;
using fdi::SensorState;

std::map<std::string, std::string> as_map(const std::vector<std::string>& fields) {
  std::map<std::string, std::string> m;
  for (const std::string& f : fields) {
    const auto eq = f.find('=');
    EXPECT_NE(eq, std::string::npos) << f;
    EXPECT_TRUE(m.emplace(f.substr(0, eq), f.substr(eq + 1)).second) << "field twice: " << f;
  }
  return m;
}

TEST(HealthJournalFields, FaultyTransitionCarriesEveryField) {
  fdi::SensorHealth now;
  now.state = SensorState::faulty;
  now.reason = HealthReason::parity_single;
  now.fault_estimate_mps2 = 0.0812;
  now.bias_estimate_mps2 = -0.0015;
  now.confidence = 0.0;
  now.isolations = 1;
  const auto fields = transition_fields(3, JournalNode{0x103, "can0"}, SensorState::ok, HealthReason::none, now);
  ASSERT_FALSE(fields.empty());
  EXPECT_EQ(fields.front().rfind("MESSAGE=", 0), 0U) << "MESSAGE first";
  const auto m = as_map(fields);
  EXPECT_EQ(m.at("MESSAGE"),
            "sensor 3 (node 0x103 on can0): faulty (parity_single), was ok; fault estimate 0.0812 m/s^2");
  EXPECT_EQ(m.at("MESSAGE_ID"), "ada6f6e9335143f58cf4fc0c5f6b32c6");
  EXPECT_EQ(m.at("PRIORITY"), "3");
  EXPECT_EQ(m.at("RIMU_SENSOR"), "3");
  EXPECT_EQ(m.at("RIMU_NODE"), "0x103");
  EXPECT_EQ(m.at("RIMU_SOURCE"), "can0");
  EXPECT_EQ(m.at("RIMU_STATE"), "faulty");
  EXPECT_EQ(m.at("RIMU_REASON"), "parity_single");
  EXPECT_EQ(m.at("RIMU_PREVIOUS_STATE"), "ok");
  EXPECT_EQ(m.at("RIMU_FAULT_ESTIMATE"), "0.0812");
  EXPECT_EQ(m.at("RIMU_BIAS_ESTIMATE"), "-0.0015");
  EXPECT_EQ(m.at("RIMU_CONFIDENCE"), "0");
  EXPECT_EQ(m.at("RIMU_ISOLATIONS"), "1");
}

TEST(HealthJournalFields, PriorityAndIdFollowTheState) {
  const std::map<SensorState, int> want{{SensorState::ok, 6},    {SensorState::suspect, 5}, {SensorState::faulty, 3},
                                        {SensorState::stale, 4}, {SensorState::invalid, 4}, {SensorState::settling, 6}};
  std::set<std::string> ids;
  for (const auto& [state, priority] : want) {
    EXPECT_EQ(journal_priority(state), priority) << fdi::to_string(state);
    const std::string id(journal_message_id(state));
    EXPECT_EQ(id.size(), 32U);
    EXPECT_EQ(id.find_first_not_of("0123456789abcdef"), std::string::npos) << id;
    ids.insert(id);
  }
  EXPECT_EQ(ids.size(), want.size()) << "one MESSAGE_ID per state";
}

TEST(HealthJournalFields, OkMessageNamesNoReason) {
  fdi::SensorHealth now;
  now.state = SensorState::ok;
  now.reason = HealthReason::none;
  const auto m =
      as_map(transition_fields(7, JournalNode{0x107, "vcan0"}, SensorState::stale, HealthReason::no_data, now));
  EXPECT_EQ(m.at("MESSAGE"), "sensor 7 (node 0x107 on vcan0): ok, was stale (no_data)");
  EXPECT_EQ(m.at("RIMU_REASON"), "none");
  EXPECT_EQ(m.at("PRIORITY"), "6");
}

TEST(HealthJournal, OneEntryPerSensorChange) {
  std::vector<std::map<std::string, std::string>> sent;
  HealthJournal journal({{0x101, "can0"}, {0x102, "can0"}, {0x103, "can1"}},
                        [&](const std::vector<std::string>& f) { sent.push_back(as_map(f)); });
  fdi::HealthStatus h;
  h.sensor_count = 3;
  journal.on_health(h);  // all settling, not judged: what the journal assumes before data
  EXPECT_TRUE(sent.empty());
  for (int k = 0; k < 3; ++k) {
    h.sensors[static_cast<std::size_t>(k)].state = SensorState::ok;
    h.sensors[static_cast<std::size_t>(k)].reason = HealthReason::none;
  }
  journal.on_health(h);  // all ok: each leaves the before-data settling state
  ASSERT_EQ(sent.size(), 3U);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(sent[static_cast<std::size_t>(k)].at("RIMU_SENSOR"), std::to_string(k + 1));
    EXPECT_EQ(sent[static_cast<std::size_t>(k)].at("RIMU_PREVIOUS_STATE"), "settling");
  }
  EXPECT_EQ(sent[2].at("RIMU_SOURCE"), "can1");

  sent.clear();
  journal.on_health(h);
  EXPECT_TRUE(sent.empty()) << "no change, no entry";

  h.sensors[1].state = SensorState::faulty;
  h.sensors[1].reason = HealthReason::parity_double;
  h.sensors[1].fault_estimate_mps2 = -0.5;
  journal.on_health(h);
  ASSERT_EQ(sent.size(), 1U);
  EXPECT_EQ(sent[0].at("RIMU_SENSOR"), "2");
  EXPECT_EQ(sent[0].at("RIMU_STATE"), "faulty");
  EXPECT_EQ(sent[0].at("RIMU_FAULT_ESTIMATE"), "-0.5");

  // A new reason in the same state is a transition too.
  sent.clear();
  h.sensors[0].state = SensorState::invalid;
  h.sensors[0].reason = HealthReason::node_saturated;
  journal.on_health(h);
  h.sensors[0].reason = HealthReason::node_over_temperature;
  journal.on_health(h);
  ASSERT_EQ(sent.size(), 2U);
  EXPECT_EQ(sent[1].at("RIMU_REASON"), "node_over_temperature");
  EXPECT_EQ(sent[1].at("RIMU_PREVIOUS_STATE"), "invalid");
  EXPECT_EQ(journal.entries_sent(), 6U);
}

TEST(HealthJournal, StderrIsJournalOnlyForItsOwnStream) {
  struct stat st {};
  ASSERT_EQ(::fstat(2, &st), 0);
  const std::string mine = std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino);
  ::unsetenv("JOURNAL_STREAM");
  EXPECT_FALSE(stderr_is_journal());
  ::setenv("JOURNAL_STREAM", mine.c_str(), 1);
  EXPECT_TRUE(stderr_is_journal());
  // Inherited from a parent whose stderr was the journal, while ours is elsewhere.
  ::setenv("JOURNAL_STREAM", (std::to_string(st.st_dev) + ":" + std::to_string(st.st_ino + 1)).c_str(), 1);
  EXPECT_FALSE(stderr_is_journal());
  ::setenv("JOURNAL_STREAM", "garbage", 1);
  EXPECT_FALSE(stderr_is_journal());
  ::unsetenv("JOURNAL_STREAM");
}

TEST(HealthJournal, EveryMessageIdIsInTheCatalog) {
  std::ifstream in(RIMUD_CATALOG);
  ASSERT_TRUE(in) << RIMUD_CATALOG;
  std::set<std::string> headers;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("-- ", 0) == 0) headers.insert(line.substr(3));
  }
  for (SensorState s : {SensorState::ok, SensorState::suspect, SensorState::faulty, SensorState::stale,
                        SensorState::invalid, SensorState::settling}) {
    EXPECT_EQ(headers.count(std::string(journal_message_id(s))), 1U) << fdi::to_string(s);
  }
  EXPECT_EQ(headers.size(), 6U);
}

}  // namespace
}  // namespace rimu::daemon
