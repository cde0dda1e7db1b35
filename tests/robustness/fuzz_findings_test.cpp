// The bugs tests/fuzz found and that were fixed here, each as a plain test that names the
// behaviour (the fuzz inputs themselves are in tests/fuzz/corpus/, regress_*).

#include <gtest/gtest.h>

#include <string>
#include <variant>

#include "daemon/server/request_line.hpp"
#include "drivers/transport/node_id_map.hpp"
#include "tests/server/health_server_fixture.hpp"

namespace rimu::daemon::testing {
namespace {

// fuzz_request_line: a number JSON cannot hold in a double made nlohmann-json throw
// out_of_range, which parse_request_line did not catch; one client line then ended rimud
// (exit 70). Now it is an ERROR like any other bad argument.
TEST(FuzzFindings, ANumberTooLargeForADoubleIsAnErrorNotAnException) {
  for (const std::string line : {"?RESET={\"sensor\":1e999}", "?WATCH={\"epochs\":-1e400};"}) {
    ParsedRequest parsed;
    ASSERT_NO_THROW(parsed = parse_request_line(line)) << line;
    const auto* error = std::get_if<RequestError>(&parsed);
    ASSERT_NE(error, nullptr) << line;
    EXPECT_NE(error->message.find("not valid JSON"), std::string::npos) << error->message;
    EXPECT_NE(error->message.find("number overflow"), std::string::npos) << error->message;
  }
}

class FuzzFindingsServer : public HealthServerFixture {};

TEST_F(FuzzFindingsServer, ANumberTooLargeForADoubleLeavesTheServerAndTheConnectionUp) {
  start_server();
  LineClient client = connect();
  client.send("?RESET={\"sensor\":1e999}\n");
  const nlohmann::json reply = client.read_json();
  EXPECT_EQ(reply["class"], "ERROR") << reply.dump();
  client.send("?HEALTH;\n");
  EXPECT_EQ(client.read_json()["class"], "HEALTH");
  EXPECT_EQ(counters().malformed_requests, 1U);
}

// fuzz_sample_codec: base + k wrapped in 32 bits, so a base near 2^32 put node 1 on CAN ID
// 0x000 without a word (rimu-align --id-base 4294967295 read frames of ID 0 as node 1).
TEST(FuzzFindings, ACanIdBaseThatWouldWrapIsRefusedNamingTheBase) {
  try {
    const drivers::NodeIdMap map(0xFFFFFFFFU, 4);
    FAIL() << "accepted; node 1 is at 0x" << std::hex << map.id_of(1);
  } catch (const drivers::NodeIdMapError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("node 1"), std::string::npos) << what;
    EXPECT_NE(what.find("0xFFFFFFFF"), std::string::npos) << what;
    EXPECT_NE(what.find("11-bit"), std::string::npos) << what;
  }
  // The largest base that fits is still fine: 0x7FB + 4 = 0x7FF.
  EXPECT_EQ(drivers::NodeIdMap(0x7FB, 4).id_of(4), 0x7FFU);
  EXPECT_THROW(drivers::NodeIdMap(0x7FC, 4), drivers::NodeIdMapError);
}

}  // namespace
}  // namespace rimu::daemon::testing
