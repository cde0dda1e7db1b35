// The strict TOML reader both rimud's configuration and rimu-sim's scenarios read through:
// unknown keys, types and ranges refused, each complaint with its line and key, worded in the
// caller's dialect.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "daemon/config/strict_toml.hpp"

namespace rimu::strict_toml {
namespace {

struct Complaint {
  std::uint32_t line = 0;
  std::string table;
  std::string key;
  std::string message;
};

class RecordingSink final : public ComplaintSink {
 public:
  void complain(std::uint32_t line, std::string_view table_name, std::string_view key, std::string message) override {
    complaints.push_back({line, std::string(table_name), std::string(key), std::move(message)});
  }
  std::vector<Complaint> complaints;
};

constexpr Dialect kExpectedGot{
    .floating_point_name = "a floating-point number",
    .expected = "expected ",
    .got = ", got ",
    .outside = " is out of range ",
    .not_finite = "",
    .lines_from_keys = false,
    .format_number = format_max_digits10,
};

constexpr Dialect kMustBe{
    .floating_point_name = "a float",
    .expected = "must be ",
    .got = ", not ",
    .outside = " is outside ",
    .not_finite = "must be finite",
    .lines_from_keys = true,
    .format_number = format_shortest,
};

constexpr double kInf = std::numeric_limits<double>::infinity();

class StrictTomlTest : public ::testing::Test {
 protected:
  StrictTable read(std::string_view text, const Dialect& dialect = kExpectedGot) {
    document_ = toml::parse(text, std::string_view("test.toml"));
    return StrictTable(document_, "t", dialect, sink_);
  }
  const std::vector<Complaint>& complaints() const { return sink_.complaints; }

 private:
  toml::table document_;
  RecordingSink sink_;
};

TEST_F(StrictTomlTest, EveryUnknownKeyIsAComplaintListingTheKnownOnes) {
  const StrictTable t = read("rate = 1\n\nname = \"x\"\ncolour = 3\n");
  t.allow_only({"rate", "name"});
  t.allow_only({"rate"});
  ASSERT_EQ(complaints().size(), 3U);
  EXPECT_EQ(complaints()[0].line, 4U);
  EXPECT_EQ(complaints()[0].table, "t");
  EXPECT_EQ(complaints()[0].key, "colour");
  EXPECT_EQ(complaints()[0].message, "unknown key (known here: rate, name)");
  // toml++ keeps a table's keys sorted: "colour" comes before "name".
  EXPECT_EQ(complaints()[1].key, "colour");
  EXPECT_EQ(complaints()[2].key, "name");
  EXPECT_EQ(complaints()[2].line, 3U);
  EXPECT_EQ(complaints()[2].message, "unknown key (known here: rate)");
}

TEST_F(StrictTomlTest, AcceptedValuesAreReturnedAndAbsentOnesAreNotComplaints) {
  const StrictTable t = read("n = 7\nx = 2\ny = 0.5\nb = true\ns = \"can0\"\nl = [\"a\", \"b\"]\n[sub]\n");
  EXPECT_EQ(t.integer("n", 4, 16), 7);
  EXPECT_EQ(t.number("x", {0.0, 10.0}), 2.0);  // an integer where a number is expected
  EXPECT_EQ(t.number("y", {0.0, 1.0, false, false}), 0.5);
  EXPECT_EQ(t.boolean("b"), true);
  EXPECT_EQ(t.string("s"), "can0");
  EXPECT_EQ(t.string_list("l"), (std::vector<std::string>{"a", "b"}));
  EXPECT_NE(t.subtable("sub"), nullptr);
  EXPECT_FALSE(t.integer("absent", 0, 1).has_value());
  EXPECT_FALSE(t.string("absent").has_value());
  EXPECT_EQ(t.subtable("absent"), nullptr);
  EXPECT_TRUE(complaints().empty());
}

TEST_F(StrictTomlTest, AWrongTypeIsWordedInTheCallersDialect) {
  const std::string text = "n = 7.5\nr = \"fast\"\n";
  const StrictTable a = read(text, kExpectedGot);
  EXPECT_FALSE(a.integer("n", 0, 10).has_value());
  EXPECT_FALSE(a.number("r", {0.0, 10.0}).has_value());
  const StrictTable b = read(text, kMustBe);
  (void)b.integer("n", 0, 10);
  (void)b.number("r", {0.0, 10.0});
  ASSERT_EQ(complaints().size(), 4U);
  EXPECT_EQ(complaints()[0].message, "expected an integer, got a floating-point number");
  EXPECT_EQ(complaints()[1].message, "expected a number, got a string");
  EXPECT_EQ(complaints()[2].message, "must be an integer, not a float");
  EXPECT_EQ(complaints()[3].message, "must be a number, not a string");
}

TEST_F(StrictTomlTest, ANumberOutOfRangeNamesTheRangeWithItsOpenEnds) {
  const StrictTable t = read("a = 0\nb = 1.5\nc = 1\nd = -1\ne = 0.1\n", kMustBe);
  (void)t.number("a", {0.0, 1.0, false, true});
  (void)t.number("b", {0.0, 1.0});
  (void)t.number("c", {0.0, 1.0, true, false});
  (void)t.number("d", {0.0, kInf});
  (void)t.number("e", {-kInf, 0.0, true, false});
  (void)t.integer("c", 2, 3);
  ASSERT_EQ(complaints().size(), 6U);
  EXPECT_EQ(complaints()[0].message, "0 is outside (0, 1]");
  EXPECT_EQ(complaints()[1].message, "1.5 is outside [0, 1]");
  EXPECT_EQ(complaints()[2].message, "1 is outside [0, 1)");
  EXPECT_EQ(complaints()[3].message, "-1 is outside >= 0");
  EXPECT_EQ(complaints()[4].message, "0.1 is outside < 0");
  EXPECT_EQ(complaints()[5].message, "1 is outside [2, 3]");
}

TEST_F(StrictTomlTest, NumbersArePrintedAsTheDialectPrintsThem) {
  const std::string text = "x = 0.1\n";
  (void)read(text, kExpectedGot).number("x", {1.0, 2.0});
  (void)read(text, kMustBe).number("x", {1.0, 2.0});
  ASSERT_EQ(complaints().size(), 2U);
  EXPECT_EQ(complaints()[0].message, "0.10000000000000001 is out of range [1, 2]");
  EXPECT_EQ(complaints()[1].message, "0.1 is outside [1, 2]");
}

TEST_F(StrictTomlTest, NanAndInfAreOutOfRangeUnlessTheDialectHasWordsForThem) {
  const std::string text = "x = nan\ny = inf\n";
  const StrictTable a = read(text, kExpectedGot);
  EXPECT_FALSE(a.number("x", {0.0, 1.0}).has_value());
  (void)a.number("y", {0.0, 1.0});
  (void)read(text, kMustBe).number("y", {0.0, kInf});
  ASSERT_EQ(complaints().size(), 3U);
  EXPECT_EQ(complaints()[0].message, "nan is out of range [0, 1]");
  EXPECT_EQ(complaints()[1].message, "inf is out of range [0, 1]");
  EXPECT_EQ(complaints()[2].message, "must be finite");
}

// [a] opened by the dotted header on line 1, defined on line 3: its key is on line 1, its value
// (the table) on line 3. The configuration has always pointed at the value, the scenarios at
// the key.
TEST_F(StrictTomlTest, AComplaintIsAtTheKeysLineOrTheValuesAsTheDialectSays) {
  const std::string text = "[a.b]\nx = 1\n[a]\ny = 2\n";
  EXPECT_EQ(read(text, kExpectedGot).table_array("a", "a"), nullptr);
  EXPECT_EQ(read(text, kMustBe).table_array("a", "a"), nullptr);
  ASSERT_EQ(complaints().size(), 2U);
  EXPECT_EQ(complaints()[0].line, 3U);
  EXPECT_EQ(complaints()[0].message, "expected an array of tables ([[a]]), got a table");
  EXPECT_EQ(complaints()[1].line, 1U);
  EXPECT_EQ(complaints()[1].message, "must be an array of tables ([[a]]), not a table");
}

TEST_F(StrictTomlTest, AnArrayElementIsNamedByItsIndexAtItsOwnLine) {
  const StrictTable t = read("l = [\n  \"a\",\n  3,\n]\nn = [1, 9]\n");
  EXPECT_FALSE(t.string_list("l").has_value());
  const toml::array* n = t.array("n");
  ASSERT_NE(n, nullptr);
  EXPECT_EQ(t.integer_value(*n->get(0), "n[0]", 1, 7), 1);
  EXPECT_FALSE(t.integer_value(*n->get(1), "n[1]", 1, 7).has_value());
  ASSERT_EQ(complaints().size(), 2U);
  EXPECT_EQ(complaints()[0].line, 3U);
  EXPECT_EQ(complaints()[0].key, "l[1]");
  EXPECT_EQ(complaints()[0].message, "expected a string, got an integer");
  EXPECT_EQ(complaints()[1].key, "n[1]");
  EXPECT_EQ(complaints()[1].message, "9 is out of range [1, 7]");
}

TEST_F(StrictTomlTest, LineOfAnAbsentKeyIsTheTables) {
  const StrictTable t = read("\n\n[sub]\nx = 1\n");
  const toml::table* sub = t.subtable("sub");
  ASSERT_NE(sub, nullptr);
  const StrictTable s(*sub, "sub", kExpectedGot, t.sink());
  EXPECT_EQ(s.line(), 3U);
  EXPECT_EQ(s.line_of("x"), 4U);
  EXPECT_EQ(s.line_of("absent"), 3U);
}

}  // namespace
}  // namespace rimu::strict_toml
