// Black-box: single candump lines, as can-utils 2020.11 writes and reads them.
#include "replay/candump/candump_line.hpp"

#include <gtest/gtest.h>

#include <string>

namespace rimu::replay {
namespace {

CanFrame data_frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  CanFrame f;
  f.id = id;
  f.length = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (const std::uint8_t b : bytes) f.data[i++] = b;
  return f;
}

// Views into the literal: the parsed interface name points into the text.
CandumpLine parse(std::string_view s) { return parse_candump_line(s); }

TEST(CandumpLine, TheDatasheetExample) {
  const std::string text = "(1700000000.123456) can0 101#0A1B2C3D4E5F6001";
  const CandumpLine l = parse(text);
  ASSERT_EQ(l.kind, CandumpLineKind::frame) << l.error;
  EXPECT_EQ(l.time_ns, 1'700'000'000'123'456'000);
  EXPECT_EQ(l.interface, "can0");
  EXPECT_EQ(l.frame, data_frame(0x101, {0x0A, 0x1B, 0x2C, 0x3D, 0x4E, 0x5F, 0x60, 0x01}));
}

TEST(CandumpLine, NanosecondTimestamps) {
  const CandumpLine l = parse("(1700000000.123456789) vcan0 101#00");
  ASSERT_EQ(l.kind, CandumpLineKind::frame);
  EXPECT_EQ(l.time_ns, 1'700'000'000'123'456'789);
}

TEST(CandumpLine, EveryFrameKindCandumpWrites) {
  CandumpLine l = parse("(0000000001.000000) can0 12345678#DEADBEEF");
  ASSERT_EQ(l.kind, CandumpLineKind::frame);
  EXPECT_TRUE(l.frame.extended);
  EXPECT_EQ(l.frame.id, 0x12345678U);
  EXPECT_EQ(l.frame.length, 4);

  l = parse("(0000000001.000000) can0 00000101#00");
  EXPECT_TRUE(l.frame.extended);  // 8 digits without CAN_ERR_FLAG: extended, even if small
  EXPECT_EQ(l.frame.id, 0x101U);

  l = parse("(0000000001.000000) can0 123#R");
  ASSERT_EQ(l.kind, CandumpLineKind::frame);
  EXPECT_TRUE(l.frame.remote);
  EXPECT_EQ(l.frame.length, 0);

  l = parse("(0000000001.000000) can0 123#R5");
  EXPECT_TRUE(l.frame.remote);
  EXPECT_EQ(l.frame.length, 5);

  l = parse("(0000000001.000000) can0 1ABCDEF0#r");
  EXPECT_TRUE(l.frame.remote);
  EXPECT_TRUE(l.frame.extended);

  l = parse("(0000000001.000000) can0 20000004#0004000000000000");
  ASSERT_EQ(l.kind, CandumpLineKind::frame);
  EXPECT_TRUE(l.frame.error);
  EXPECT_FALSE(l.frame.extended);
  EXPECT_EQ(l.frame.id, 0x4U);  // CAN_ERR_CRTL
  EXPECT_EQ(l.frame.data[1], 0x04);

  l = parse("(0000000001.000000) can0 123##1112233445566778899AABB");
  ASSERT_EQ(l.kind, CandumpLineKind::frame);
  EXPECT_TRUE(l.frame.fd);
  EXPECT_EQ(l.frame.fd_flags, 1);
  EXPECT_EQ(l.frame.length, 11);
  EXPECT_EQ(l.frame.data[10], 0xBB);

  l = parse("(0000000001.000000) can0 123##0");
  EXPECT_TRUE(l.frame.fd);
  EXPECT_EQ(l.frame.length, 0);

  l = parse("(0000000001.000000) can0 7FF#");
  ASSERT_EQ(l.kind, CandumpLineKind::frame);
  EXPECT_EQ(l.frame.length, 0);
}

TEST(CandumpLine, WhatOtherWritersAddIsAccepted) {
  // candump pads interface names to the longest one given; asc2log and python-can append the
  // direction; Windows editors add \r; parse_canframe skips '.' between bytes.
  CandumpLine l = parse("(1700000000.000001)  can0 101#11 R");
  ASSERT_EQ(l.kind, CandumpLineKind::frame) << l.error;
  EXPECT_EQ(l.interface, "can0");
  l = parse("(1700000000.000001) can0 101#11.22.33 T\r");
  ASSERT_EQ(l.kind, CandumpLineKind::frame) << l.error;
  EXPECT_EQ(l.frame, data_frame(0x101, {0x11, 0x22, 0x33}));
  l = parse("(1700000000.000001) can0 101#aabb");
  EXPECT_EQ(l.frame, data_frame(0x101, {0xAA, 0xBB}));
}

TEST(CandumpLine, SkippedLines) {
  EXPECT_EQ(parse("").kind, CandumpLineKind::blank);
  EXPECT_EQ(parse("   \t").kind, CandumpLineKind::blank);
  EXPECT_EQ(parse("# recorded on the bench").kind, CandumpLineKind::comment);
  const CandumpLine d = parse("DROPCOUNT: dropped 3 CAN frames on 'can0' socket (total drops 7)");
  EXPECT_EQ(d.kind, CandumpLineKind::dropcount);
  EXPECT_EQ(d.dropped_frames, 3U);
  EXPECT_EQ(parse("DROPCOUNT: dropped 1 CAN frame on 'can0,101:7FF' socket (total drops 1)").dropped_frames, 1U);
}

TEST(CandumpLine, GarbageSaysWhatIsWrong) {
  struct Case {
    const char* line;
    const char* error;
  };
  const Case cases[] = {
      {"hello", "does not start with '(' timestamp, '#' comment or DROPCOUNT"},
      {"(abc) can0 101#00", "timestamp has no seconds"},
      {"(1700000000) can0 101#00", "timestamp has no '.'"},
      {"(1700000000.123) can0 101#00", "timestamp needs 6 or 9 decimals"},
      {"(1700000000.1234567) can0 101#00", "timestamp needs 6 or 9 decimals"},
      {"(1700000000.123456 can0 101#00", "timestamp is not closed by ')'"},
      {"(1700000000.123456)can0 101#00", "no blank after the timestamp"},
      {"(1700000000.123456) ", "no interface name"},
      {"(1700000000.123456) can0", "no frame after the interface name"},
      {"(1700000000.123456) can0 10100", "no '#' between identifier and data"},
      {"(1700000000.123456) can0 1010#00", "identifier must have 3 or 8 hex digits"},
      {"(1700000000.123456) can0 10G#00", "identifier is not hexadecimal"},
      {"(1700000000.123456) can0 800#00", "standard identifier above 0x7FF"},
      {"(1700000000.123456) can0 40000000#00", "extended identifier above 0x1FFFFFFF"},
      {"(1700000000.123456) can0 60000004#00", "error frame identifier has EFF or RTR bits set"},
      {"(1700000000.123456) can0 101#0", "odd number of data digits"},
      {"(1700000000.123456) can0 101#0Z", "data is not hexadecimal"},
      {"(1700000000.123456) can0 101#000102030405060708", "more than 8 data bytes (CAN FD needs '##')"},
      {"(1700000000.123456) can0 101#R9", "RTR length must be one digit 0..8"},
      {"(1700000000.123456) can0 101#R12", "text after the RTR length"},
      {"(1700000000.123456) can0 20000004#R", "error frames cannot be remote requests"},
      {"(1700000000.123456) can0 101##", "CAN FD frame without its flags digit"},
      {"(1700000000.123456) can0 101##X00", "CAN FD flags digit is not hexadecimal"},
      {"(1700000000.123456) can0 101#00 X", "unexpected text after the frame"},
      {"(1700000000.123456) can0 101#00 R R", "unexpected text after the frame"},
      {"(99999999999999999999.123456) can0 101#00", "timestamp seconds overflow"},
      {"(9999999999999.123456) can0 101#00", "timestamp seconds out of range"},
  };
  for (const Case& c : cases) {
    const CandumpLine l = parse(c.line);
    EXPECT_EQ(l.kind, CandumpLineKind::invalid) << c.line;
    ASSERT_NE(l.error, nullptr) << c.line;
    EXPECT_STREQ(l.error, c.error) << c.line;
  }
  std::string fd_too_long = "(1700000000.123456) can0 101##0";
  fd_too_long += std::string(130, 'A');
  EXPECT_STREQ(parse(fd_too_long).error, "more than 64 data bytes");
}

TEST(CandumpFormat, AsSprintCanframePrintsIt) {
  EXPECT_EQ(format_candump_frame(data_frame(0x101, {0x0A, 0x1B, 0x2C, 0x3D, 0x4E, 0x5F, 0x60, 0x01})),
            "101#0A1B2C3D4E5F6001");
  EXPECT_EQ(format_candump_frame(data_frame(0x7, {})), "007#");
  CanFrame f = data_frame(0x1ABCD, {0xFF});
  f.extended = true;
  EXPECT_EQ(format_candump_frame(f), "0001ABCD#FF");
  f = data_frame(0x123, {});
  f.remote = true;
  EXPECT_EQ(format_candump_frame(f), "123#R");
  f.length = 5;
  EXPECT_EQ(format_candump_frame(f), "123#R5");
  f = data_frame(0x40, {0, 0, 0, 0, 0, 0, 0, 0});
  f.error = true;
  EXPECT_EQ(format_candump_frame(f), "20000040#0000000000000000");
  f = data_frame(0x123, {0x11, 0x22});
  f.fd = true;
  f.fd_flags = 3;
  EXPECT_EQ(format_candump_frame(f), "123##31122");
  f.remote = true;  // no RTR in CAN FD: printed as data
  EXPECT_EQ(format_candump_frame(f), "123##31122");
}

TEST(CandumpFormat, WholeLinesWithSixOrNineDecimals) {
  std::string out;
  const CanFrame f = data_frame(0x101, {0x01});
  append_candump_line(out, 1'700'000'000'123'456'789, "can0", f);
  EXPECT_EQ(out, "(1700000000.123456) can0 101#01\n");
  out.clear();
  append_candump_line(out, 1'700'000'000'123'456'789, "can0", f, CandumpTimestamp::nanoseconds);
  EXPECT_EQ(out, "(1700000000.123456789) can0 101#01\n");
  out.clear();
  append_candump_line(out, 5'000'001'000, "vcan0", f);
  EXPECT_EQ(out, "(0000000005.000001) vcan0 101#01\n");  // %010ld.%06ld
  EXPECT_THROW(append_candump_line(out, 0, "", f), std::invalid_argument);
  EXPECT_THROW(append_candump_line(out, 0, "can 0", f), std::invalid_argument);
}

TEST(CandumpFormat, FormatThenParseIsIdentity) {
  for (int kind = 0; kind < 6; ++kind) {
    for (int len = 0; len <= (kind == 4 ? 64 : 8); ++len) {
      CanFrame f;
      f.length = static_cast<std::uint8_t>(len);
      for (int i = 0; i < len; ++i) f.data[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(i * 37 + kind);
      switch (kind) {
        case 0: f.id = 0x7FF; break;
        case 1:
          f.id = 0x1FFFFFFF;
          f.extended = true;
          break;
        case 2:
          f.id = 0x100;
          f.remote = true;
          f.data = {};
          break;
        case 3:
          f.id = 0x1FF;
          f.error = true;
          break;
        case 4:
          f.id = 0x101;
          f.fd = true;
          f.fd_flags = static_cast<std::uint8_t>(len % 4);
          break;
        case 5:
          f.id = 0x0AB;
          f.extended = true;
          f.remote = true;
          f.data = {};
          break;
      }
      std::string line;
      append_candump_line(line, 1'234'567'890'000'001'000 + len, "can0", f);
      line.pop_back();
      const CandumpLine back = parse_candump_line(line);
      ASSERT_EQ(back.kind, CandumpLineKind::frame) << line << ": " << back.error;
      EXPECT_EQ(back.frame, f) << line;
      EXPECT_EQ(back.time_ns, 1'234'567'890'000'001'000) << line;
    }
  }
}

}  // namespace
}  // namespace rimu::replay

namespace rimu::replay {
namespace {

TEST(CandumpLine, MutatedLinesNeverCrashAndAlwaysSayWhy) {
  const std::string seeds[] = {"(1700000000.123456) can0 101#0A1B2C3D4E5F6001",
                               "(1700000000.123456789) vcan0 123##1112233445566778899AABB R",
                               "(1700000000.123456) can0 20000004#0004000000000000",
                               "DROPCOUNT: dropped 3 CAN frames on 'can0' socket (total drops 3)"};
  const char alphabet[] = "0123456789ABCDEFabcdef#.()R T\r\t-xz\x01\xff";
  std::uint32_t state = 7;
  auto next = [&] { return state = state * 1103515245U + 12345U; };
  for (int i = 0; i < 50000; ++i) {
    std::string line = seeds[next() % 4];
    const int edits = 1 + static_cast<int>(next() % 4);
    for (int e = 0; e < edits && !line.empty(); ++e) {
      const std::size_t at = next() % line.size();
      switch (next() % 3) {
        case 0: line[at] = alphabet[next() % (sizeof alphabet - 1)]; break;
        case 1: line.erase(at, 1 + next() % 3); break;
        default: line.insert(at, 1, alphabet[next() % (sizeof alphabet - 1)]); break;
      }
    }
    const CandumpLine l = parse_candump_line(line);
    if (l.kind == CandumpLineKind::invalid) {
      ASSERT_NE(l.error, nullptr) << line;
    } else if (l.kind == CandumpLineKind::frame) {
      ASSERT_LE(l.frame.length, l.frame.fd ? 64 : 8) << line;
      ASSERT_FALSE(l.interface.empty()) << line;
    }
  }
}

}  // namespace
}  // namespace rimu::replay
