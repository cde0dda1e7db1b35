#include "tools/mc/argument_parsing.hpp"

#include <string>

#include <gtest/gtest.h>

namespace rimu::mc {
namespace {

std::string error_of(auto&& call) {
  try {
    call();
  } catch (const ArgumentError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ParseFaultySet, ReadsPairsAndSingleSensorsOneBased) {
  EXPECT_EQ(parse_faulty_set("--pair", "1-2", 7), (fdi::SensorSet{0, 1}));
  EXPECT_EQ(parse_faulty_set("--pair", "7-3", 7), (fdi::SensorSet{2, 6}));
  EXPECT_EQ(parse_faulty_set("--pair", "1", 7), (fdi::SensorSet{0}));
}

TEST(ParseFaultySet, RejectsWithTheOptionAndTheReason) {
  EXPECT_EQ(error_of([] { parse_faulty_set("--pair", "1-8", 7); }), "--pair '1-8': sensor 8 is not one of 1..7");
  EXPECT_EQ(error_of([] { parse_faulty_set("--pair", "0", 7); }), "--pair '0': sensor 0 is not one of 1..7");
  EXPECT_EQ(error_of([] { parse_faulty_set("--pair", "2-2", 7); }),
            "--pair '2-2': a double fault needs two different sensors");
  EXPECT_NE(error_of([] { parse_faulty_set("--pair", "1-", 7); }).find("--pair '1-'"), std::string::npos);
  EXPECT_NE(error_of([] { parse_faulty_set("--pair", "1-2-3", 7); }).find("--pair '1-2-3'"), std::string::npos);
  EXPECT_NE(error_of([] { parse_faulty_set("--pair", "a-b", 7); }).find("not a sensor number"), std::string::npos);
  EXPECT_NE(error_of([] { parse_faulty_set("--pair", "", 7); }).find("--pair ''"), std::string::npos);
}

TEST(ParseFnRange, ExpandsRangesWithTheirEndpoints) {
  EXPECT_EQ(parse_fn_range("--fn", "1:10"), (std::vector<double>{1, 2, 3, 4, 5, 6, 7, 8, 9, 10}));
  EXPECT_EQ(parse_fn_range("--fn", "6"), (std::vector<double>{6}));
  const auto fine = parse_fn_range("--fn", "1:10:0.1");
  ASSERT_EQ(fine.size(), 91U);
  EXPECT_NEAR(fine.back(), 10.0, 1e-12);
  EXPECT_EQ(parse_fn_range("--fn", "0:1:0.5"), (std::vector<double>{0, 0.5, 1}));
}

TEST(ParseFnRange, RejectsMalformedRanges) {
  EXPECT_EQ(error_of([] { parse_fn_range("--fn", "5:3"); }), "--fn '5:3': the end 3 is below the start 5");
  EXPECT_EQ(error_of([] { parse_fn_range("--fn", "1:2:0"); }), "--fn '1:2:0': the step must be positive");
  EXPECT_EQ(error_of([] { parse_fn_range("--fn", "-1:2"); }), "--fn '-1:2': F/N must not be negative");
  EXPECT_EQ(error_of([] { parse_fn_range("--fn", "1:x"); }), "--fn '1:x': end 'x' is not a finite number");
  EXPECT_EQ(error_of([] { parse_fn_range("--fn", "1:2:3:4"); }), "--fn '1:2:3:4': expected A, A:B or A:B:STEP");
  EXPECT_NE(error_of([] { parse_fn_range("--fn", "0:1e9:1e-9"); }).find("more than"), std::string::npos);
  EXPECT_NE(error_of([] { parse_fn_range("--fn", "nan"); }).find("not a finite number"), std::string::npos);
}

TEST(ParseNumber, AcceptsOnlyAWholeFiniteNumber) {
  EXPECT_DOUBLE_EQ(parse_number("--pfa", "0.05"), 0.05);
  EXPECT_EQ(error_of([] { parse_number("--pfa", "0.05x"); }), "--pfa '0.05x': not a finite number");
  EXPECT_EQ(error_of([] { parse_number("--pfa", "inf"); }), "--pfa 'inf': not a finite number");
}

}  // namespace
}  // namespace rimu::mc
