// The setup check live (issue 18 item 3: "in replay and live"): the real rimud on a FIFO bus
// (tests/daemon/live_rimud_rig.hpp) with the default configuration, fed the sample's nodes on
// other CAN IDs at their own pace, must say so on stderr and as a HEALTH warning with the base
// ID to set, while it serves on.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <ctime>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "live_rimud_rig.hpp"
#include "replay/candump/candump_reader.hpp"
#include "replay/virtual_source.hpp"
#include "rimud_process.hpp"

namespace {

using nlohmann::json;

// The sample's nodes are 0x101-0x107 (base 0x100); moved up by this they are 0x201-0x207.
constexpr std::uint32_t kIdShift = 0x100;

std::int64_t realtime_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// The sample's frames, their IDs shifted, at the log's own pace until `stop`.
void play_shifted_sample(int writer, const std::atomic<bool>& stop) {
  rimu::replay::CandumpReader reader(RIMUD_SAMPLE_LOG);
  rimu::replay::CandumpRecord rec;
  std::int64_t first_ns = -1;
  const auto start = std::chrono::steady_clock::now();
  while (!stop && reader.next(rec)) {
    if (first_ns < 0) first_ns = rec.time_ns;
    std::this_thread::sleep_until(start + std::chrono::nanoseconds(rec.time_ns - first_ns));
    rimu::drivers::CanFrame frame = rec.frame;
    frame.id += kIdShift;
    const rimu::replay::VirtualRecord r = rimu::replay::to_virtual_record(frame, realtime_ns());
    if (::write(writer, r.data(), r.size()) != static_cast<ssize_t>(r.size())) return;
  }
}

json warning_of(const json& health, const std::string& code) {
  for (const json& w : health.value("warnings", json::array())) {
    if (w.value("code", "") == code) return w;
  }
  return json();
}

TEST(SetupLive, NodesOnOtherIdsAreNamedWithTheBaseIdToSetWhileRimudServesOn) {
  rimu::test::LiveRimud rig("rimud-setup-live");
  rimu::test::LineClient client(rig.socket_path(), 5000);
  ASSERT_TRUE(client.connected()) << rig.daemon().err();
  rig.start_feeding(play_shifted_sample);

  json found;
  ASSERT_TRUE(rimu::test::wait_until(
      [&] {
        found = warning_of(rimu::test::LiveRimud::ask(client, "?HEALTH;\n", "HEALTH"), "unknown_node_ids");
        return !found.is_null();
      },
      std::chrono::seconds(20)))
      << "no unknown_node_ids warning in HEALTH within 20 s of frames on 0x201-0x207\n"
      << rig.daemon().err();
  EXPECT_EQ(found.value("key", ""), "can.base_id");
  EXPECT_EQ(found.value("suggestion", ""), "0x200") << found.dump();
  EXPECT_NE(found.value("message", "").find("0x201-0x207"), std::string::npos) << found.dump();
  rig.stop_feeding();
  // HEALTH may have the warning before its log line is on stderr (seen on a loaded host): the
  // line is the event waited for.
  EXPECT_TRUE(rig.daemon().stderr_shows("rimud: setup: "))
      << "the warning is not on stderr (the journal, under systemd) 10 s after HEALTH had it\n"
      << rig.daemon().err();
  EXPECT_FALSE(rimu::test::LiveRimud::ask(client, "?HEALTH;\n", "HEALTH").empty()) << "rimud stopped serving";
}

}  // namespace
