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

// fuzz_request_line: a JSON parse error quotes the token read so far, and nlohmann-json
// spells each control character in it as "<U+0001>": the ERROR for a 4 KiB line was 32 KB.
TEST(FuzzFindings, AJsonErrorEchoesABoundedPrintableExcerpt) {
  // The shape of the fuzzer's input (newlines after a number, then a control character),
  // a long string cut by a control character, and one never closed.
  const std::string newlines(2000, '\n');
  for (const std::string& line :
       {"?RESET={\"tensor\":421.967" + newlines + "\x11" + newlines, "?WATCH=\"" + std::string(4000, 'A') + "\x01",
        "?WATCH={\"" + std::string(4000, 'A')}) {
    ParsedRequest parsed;
    ASSERT_NO_THROW(parsed = parse_request_line(line));
    const auto* error = std::get_if<RequestError>(&parsed);
    ASSERT_NE(error, nullptr);
    EXPECT_NE(error->message.find("not valid JSON"), std::string::npos) << error->message;
    EXPECT_LE(error->message.size(), 300U) << error->message.substr(0, 400);
    EXPECT_NE(error->message.find("...)"), std::string::npos) << error->message.substr(0, 400);
    for (char c : error->message) {
      ASSERT_TRUE(static_cast<unsigned char>(c) >= 0x20 && static_cast<unsigned char>(c) < 0x7f)
          << "unprintable byte " << static_cast<int>(static_cast<unsigned char>(c)) << " in the ERROR";
    }
  }
  // A short one keeps nlohmann-json's whole explanation.
  const ParsedRequest short_parsed = parse_request_line("?WATCH={]");
  const auto* short_error = std::get_if<RequestError>(&short_parsed);
  ASSERT_NE(short_error, nullptr);
  EXPECT_EQ(short_error->message.find("..."), std::string::npos) << short_error->message;
  EXPECT_NE(short_error->message.find("parse error"), std::string::npos) << short_error->message;
}

TEST_F(FuzzFindingsServer, ALongJsonErrorIsABoundedReplyAndTheConnectionStaysUp) {
  start_server();
  LineClient client = connect();
  client.send("?RESET={\"tensor\":421.967" + std::string(2000, '\r') + "\x11" + std::string(1000, '\t') + "\n");
  const nlohmann::json reply = client.read_json();
  EXPECT_EQ(reply["class"], "ERROR") << reply.dump().substr(0, 400);
  EXPECT_LE(reply.dump().size(), 400U);
  client.send("?HEALTH;\n");
  EXPECT_EQ(client.read_json()["class"], "HEALTH");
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
