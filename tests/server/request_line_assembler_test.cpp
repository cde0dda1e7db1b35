#include "daemon/server/request_line_assembler.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace rimu::daemon {
namespace {

struct Collected {
  std::vector<std::string> lines;
  RequestLineAssembler::Outcome outcome;
};

Collected feed(RequestLineAssembler& assembler, std::string_view bytes) {
  Collected c;
  c.outcome = assembler.feed(bytes, [&](std::string_view line) {
    c.lines.emplace_back(line);
    return true;
  });
  return c;
}

TEST(RequestLineAssembler, SplitsLinesAndKeepsThePartialOne) {
  RequestLineAssembler a(4096);
  auto c = feed(a, "?HEALTH;\n?STATS;\n?CON");
  EXPECT_EQ(c.outcome, RequestLineAssembler::Outcome::more);
  EXPECT_EQ(c.lines, (std::vector<std::string>{"?HEALTH;", "?STATS;"}));
  EXPECT_TRUE(a.has_partial_line());
  c = feed(a, "FIG;\n");
  EXPECT_EQ(c.lines, (std::vector<std::string>{"?CONFIG;"}));
  EXPECT_FALSE(a.has_partial_line());
}

TEST(RequestLineAssembler, ByteAtATime) {
  RequestLineAssembler a(64);
  std::vector<std::string> lines;
  for (char ch : std::string("?WATCH={\"enable\":true}\n\n?HEALTH;\n")) {
    a.feed(std::string_view(&ch, 1), [&](std::string_view line) {
      lines.emplace_back(line);
      return true;
    });
  }
  EXPECT_EQ(lines, (std::vector<std::string>{"?WATCH={\"enable\":true}", "", "?HEALTH;"}));
}

TEST(RequestLineAssembler, BoundIsInclusiveOfExactlyMaxBytes) {
  RequestLineAssembler a(8);
  auto c = feed(a, "12345678\n");
  EXPECT_EQ(c.outcome, RequestLineAssembler::Outcome::more);
  ASSERT_EQ(c.lines.size(), 1u);
  c = feed(a, "123456789\n");
  EXPECT_EQ(c.outcome, RequestLineAssembler::Outcome::oversized);
  EXPECT_TRUE(c.lines.empty());
}

TEST(RequestLineAssembler, OversizedAcrossReadsWithoutNewline) {
  RequestLineAssembler a(8);
  EXPECT_EQ(feed(a, "12345").outcome, RequestLineAssembler::Outcome::more);
  EXPECT_EQ(feed(a, "6789").outcome, RequestLineAssembler::Outcome::oversized);
  EXPECT_FALSE(a.has_partial_line());  // nothing of the bad line is kept
}

TEST(RequestLineAssembler, StopsWhenAsked) {
  RequestLineAssembler a(64);
  int seen = 0;
  const auto outcome = a.feed("a\nb\nc\n", [&](std::string_view) { return ++seen < 2; });
  EXPECT_EQ(outcome, RequestLineAssembler::Outcome::stopped);
  EXPECT_EQ(seen, 2);
}

}  // namespace
}  // namespace rimu::daemon
