#include "daemon/server/request_line.hpp"

#include <gtest/gtest.h>

#include <utility>

#include "daemon/protocol/health_protocol.hpp"

namespace rimu::daemon {
namespace {

Request expect_request(std::string_view line) {
  const auto parsed = parse_request_line(line);
  const auto* request = std::get_if<Request>(&parsed);
  if (request == nullptr) {
    const auto* e = std::get_if<RequestError>(&parsed);
    ADD_FAILURE() << "'" << line << "' did not parse: " << (e ? e->message : "empty line");
    return Request{RequestKind::version, std::monostate{}};
  }
  return *request;
}

std::string expect_error(std::string_view line) {
  const auto parsed = parse_request_line(line);
  const auto* e = std::get_if<RequestError>(&parsed);
  if (e == nullptr) {
    ADD_FAILURE() << "'" << line << "' was accepted";
    return {};
  }
  return e->message;
}

TEST(RequestLine, PlainRequestsWithAndWithoutSemicolon) {
  EXPECT_EQ(expect_request("?HEALTH;").kind, RequestKind::health);
  EXPECT_EQ(expect_request("?HEALTH").kind, RequestKind::health);
  EXPECT_EQ(expect_request("  ?STATS;\r").kind, RequestKind::stats);
  EXPECT_EQ(expect_request("?CONFIG;").kind, RequestKind::config);
  EXPECT_EQ(expect_request("?VERSION;").kind, RequestKind::version);
  EXPECT_EQ(expect_request("?WATCH;").kind, RequestKind::watch);
}

// What rimuctl sends (protocol::request_line of the shared words) is what the server parses.
TEST(RequestLine, EachKindsWordIsTheProtocolsAndParsesBack) {
  const std::pair<RequestKind, const char*> kinds[] = {
      {RequestKind::version, protocol::kRequestVersion}, {RequestKind::health, protocol::kRequestHealth},
      {RequestKind::watch, protocol::kRequestWatch},     {RequestKind::stats, protocol::kRequestStats},
      {RequestKind::config, protocol::kRequestConfig},
  };
  for (const auto& [kind, word] : kinds) {
    EXPECT_EQ(request_word(kind), word);
    EXPECT_EQ(expect_request(protocol::request_line(word)).kind, kind) << word;
  }
  EXPECT_EQ(request_word(RequestKind::reset), protocol::kRequestReset);
  EXPECT_EQ(protocol::request_line(protocol::kRequestReset, R"({"sensor":3})"), R"(?RESET={"sensor":3};)");
  EXPECT_EQ(expect_request(protocol::request_line(protocol::kRequestReset, R"({"sensor":3})")).kind,
            RequestKind::reset);
}

TEST(RequestLine, EmptyAndBlankLinesAreIgnored) {
  EXPECT_TRUE(std::holds_alternative<EmptyLine>(parse_request_line("")));
  EXPECT_TRUE(std::holds_alternative<EmptyLine>(parse_request_line(" \t\r")));
}

TEST(RequestLine, WatchArguments) {
  const auto r = expect_request(R"(?WATCH={"enable":true,"epochs":10};)");
  ASSERT_EQ(r.kind, RequestKind::watch);
  const auto& args = std::get<WatchArguments>(r.arguments);
  EXPECT_EQ(args.enable, true);
  EXPECT_EQ(args.epochs, 10u);

  const auto off = std::get<WatchArguments>(expect_request(R"(?WATCH={"enable":false})").arguments);
  EXPECT_EQ(off.enable, false);
  EXPECT_FALSE(off.epochs.has_value());

  const auto only_epochs = std::get<WatchArguments>(expect_request(R"(?WATCH={"epochs":0};)").arguments);
  EXPECT_FALSE(only_epochs.enable.has_value());
  EXPECT_EQ(only_epochs.epochs, 0u);
  EXPECT_EQ(std::get<WatchArguments>(expect_request(R"(?WATCH={"epochs":4294967295})").arguments).epochs, 4294967295u);
}

TEST(RequestLine, ResetArguments) {
  const auto r = expect_request(R"(?RESET={"sensor":3};)");
  ASSERT_EQ(r.kind, RequestKind::reset);
  EXPECT_EQ(std::get<ResetArguments>(r.arguments).sensor, 3);
  EXPECT_EQ(std::get<ResetArguments>(expect_request(R"( ?RESET = {"sensor" : 7} ; )").arguments).sensor, 7);
}

TEST(RequestLine, ErrorsNameWhatWasWrong) {
  EXPECT_NE(expect_error("HEALTH;").find("requests start with '?'"), std::string::npos);
  EXPECT_NE(expect_error("?POLL;").find("unknown request \"?POLL\""), std::string::npos);
  EXPECT_NE(expect_error("?health;").find("unknown request \"?health\""), std::string::npos);
  EXPECT_NE(expect_error("?HEALTH={}").find("?HEALTH takes no argument"), std::string::npos);
  EXPECT_NE(expect_error("?HEALTH;?STATS;").find("one request per line"), std::string::npos);
  EXPECT_NE(expect_error("?WATCH={\"enable\":tru}").find("not valid JSON"), std::string::npos);
  EXPECT_NE(expect_error("?WATCH=[true]").find("must be a JSON object"), std::string::npos);
  EXPECT_NE(expect_error("?WATCH={\"enable\":1}").find("\"enable\" must be true or false"), std::string::npos);
  EXPECT_NE(expect_error("?WATCH={\"epochs\":-1}").find("\"epochs\" must not be negative"), std::string::npos);
  EXPECT_NE(expect_error("?WATCH={\"epochs\":1.5}").find("\"epochs\" must be an integer"), std::string::npos);
  EXPECT_NE(expect_error("?WATCH={\"epochs\":4294967296}").find("at most 4294967295"), std::string::npos);
  EXPECT_NE(expect_error("?WATCH={\"enabel\":true}").find("unknown key \"enabel\""), std::string::npos);
  EXPECT_NE(expect_error("?RESET;").find("?RESET needs {\"sensor\":N}"), std::string::npos);
  EXPECT_NE(expect_error("?RESET={}").find("?RESET needs {\"sensor\":N}"), std::string::npos);
  EXPECT_NE(expect_error("?RESET={\"sensor\":0}").find("0 is not a sensor number"), std::string::npos);
  EXPECT_NE(expect_error("?RESET={\"sensor\":-2}").find("-2 is not a sensor number"), std::string::npos);
  EXPECT_NE(expect_error("?RESET={\"sensor\":99999999999}").find("is not a sensor number"), std::string::npos);
  EXPECT_NE(expect_error("?RESET={\"sensor\":\"3\"}").find("\"sensor\" must be an integer"), std::string::npos);
  EXPECT_NE(expect_error("?RESET={\"sensor\":3,\"all\":true}").find("unknown key \"all\""), std::string::npos);
}

TEST(RequestLine, EchoedClientTextIsShortAndPrintable) {
  const std::string hostile = "?\x1b[2J" + std::string(500, 'A');
  const std::string message = expect_error(hostile);
  EXPECT_EQ(message.find('\x1b'), std::string::npos);
  EXPECT_LT(message.size(), 120u);
  EXPECT_NE(message.find("..."), std::string::npos);
}

TEST(RequestLine, DeeplyNestedJsonIsAnErrorNotACrash) {
  const std::string nested = "?WATCH=" + std::string(2000, '[') + std::string(2000, ']');
  EXPECT_NE(expect_error(nested).find("must be a JSON object"), std::string::npos);
}

}  // namespace
}  // namespace rimu::daemon
