// Black-box: the slcan (Lawicel) parser on byte streams cut at every position, and the
// encoder it must agree with.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "drivers/transport/slcan_encoder.hpp"
#include "drivers/transport/slcan_parser.hpp"

namespace rimu::drivers {
namespace {

std::span<const std::byte> bytes_of(const std::string& s) {
  return std::as_bytes(std::span<const char>(s.data(), s.size()));
}

CanFrame standard(std::uint32_t id, std::vector<std::uint8_t> data) {
  CanFrame f;
  f.id = id;
  f.length = static_cast<std::uint8_t>(data.size());
  for (std::size_t i = 0; i < data.size(); ++i) f.data[i] = data[i];
  return f;
}

std::vector<SlcanFrame> parse_in_chunks(SlcanParser& parser, const std::string& stream,
                                        const std::vector<std::size_t>& cuts) {
  std::vector<SlcanFrame> out;
  std::size_t from = 0;
  auto collect = [&](const SlcanFrame& f) { out.push_back(f); };
  for (const std::size_t cut : cuts) {
    parser.feed(bytes_of(stream).subspan(from, cut - from), collect);
    from = cut;
  }
  parser.feed(bytes_of(stream).subspan(from), collect);
  return out;
}

// What an adapter sends after C/S8/O and a few frames, with the kinds of trouble a serial
// line brings: garbage, an overlong line, a bell inside a partial line, a binary byte.
struct Recording {
  std::string stream;
  std::vector<SlcanFrame> frames;
};

Recording adapter_recording() {
  Recording r;
  r.stream += "\r\r\r";  // OK replies to C, S8, O
  const CanFrame sample = standard(0x101, {0x0A, 0x1B, 0x2C, 0x3D, 0x4E, 0x5F, 0x60, 0x01});
  r.stream += "t10180A1B2C3D4E5F6001\r";
  r.frames.push_back({sample, std::nullopt});
  r.stream += "t10780000008001020305EA5F\r";  // with the adapter's timestamp 0xEA5F = 59999 ms
  r.frames.push_back({standard(0x107, {0x00, 0x00, 0x00, 0x80, 0x01, 0x02, 0x03, 0x05}), 59999});
  r.stream += "garbage\r";
  r.stream += std::string(45, 'A') + "\r";  // overlong
  r.stream += "t10";                        // cut short by the adapter's error bell
  r.stream += "\a";
  r.stream += "T1234567830102030000\r";  // extended, timestamp 0
  CanFrame ext = standard(0x12345678, {0x01, 0x02, 0x03});
  ext.extended = true;
  r.frames.push_back({ext, 0});
  r.stream += "r1238\r";
  CanFrame rtr = standard(0x123, {});
  rtr.remote = true;
  rtr.length = 8;
  r.frames.push_back({rtr, std::nullopt});
  r.stream += "R1FFFFFFF0\r";
  CanFrame ertr = standard(0x1FFFFFFF, {});
  ertr.extended = true;
  ertr.remote = true;
  r.frames.push_back({ertr, std::nullopt});
  r.stream += "z\rZ\r";
  r.stream += "t1019";  // length 9
  r.stream += "00\r";
  r.stream += "t10821\r";  // odd digit count
  r.stream += "t1020\r";   // zero-length frame
  r.frames.push_back({standard(0x102, {}), std::nullopt});
  r.stream +=
      "t10\x01"
      "5\r";                    // binary byte inside a line
  r.stream += "t1031AAFFFF\r";  // timestamp 0xFFFF > 59999
  r.stream += "t1031ab\r\n";    // lowercase hex, \r\n line end
  r.frames.push_back({standard(0x103, {0xAB}), std::nullopt});
  return r;
}

void expect_recording_counters(const SlcanCounters& c, std::size_t stream_size) {
  EXPECT_EQ(c.frames, 7U);
  EXPECT_EQ(c.acks, 3U);
  EXPECT_EQ(c.transmit_acks, 2U);
  EXPECT_EQ(c.bells, 1U);
  EXPECT_EQ(c.bytes, stream_size);
  EXPECT_EQ(c.dropped_for(SlcanDropReason::unknown_line), 1U);
  EXPECT_EQ(c.dropped_for(SlcanDropReason::overlong), 1U);
  EXPECT_EQ(c.dropped_for(SlcanDropReason::interrupted), 1U);
  EXPECT_EQ(c.dropped_for(SlcanDropReason::malformed), 2U);
  EXPECT_EQ(c.dropped_for(SlcanDropReason::non_printable), 1U);
  EXPECT_EQ(c.dropped_for(SlcanDropReason::bad_timestamp), 1U);
  EXPECT_EQ(c.dropped_total(), 7U);
}

TEST(SlcanParser, WholeRecordingInOneChunk) {
  const Recording r = adapter_recording();
  SlcanParser parser;
  EXPECT_EQ(parse_in_chunks(parser, r.stream, {}), r.frames);
  expect_recording_counters(parser.counters(), r.stream.size());
}

TEST(SlcanParser, SameFramesWhereverTheStreamIsCutOnce) {
  const Recording r = adapter_recording();
  for (std::size_t cut = 0; cut <= r.stream.size(); ++cut) {
    SlcanParser parser;
    ASSERT_EQ(parse_in_chunks(parser, r.stream, {cut}), r.frames) << "cut at " << cut;
    expect_recording_counters(parser.counters(), r.stream.size());
  }
}

TEST(SlcanParser, SameFramesWhereverTheStreamIsCutTwice) {
  const Recording r = adapter_recording();
  for (std::size_t a = 0; a <= r.stream.size(); a += 3) {
    for (std::size_t b = a; b <= r.stream.size(); ++b) {
      SlcanParser parser;
      ASSERT_EQ(parse_in_chunks(parser, r.stream, {a, b}), r.frames) << "cuts at " << a << ", " << b;
    }
  }
}

TEST(SlcanParser, ByteByByte) {
  const Recording r = adapter_recording();
  std::vector<std::size_t> cuts;
  for (std::size_t i = 1; i < r.stream.size(); ++i) cuts.push_back(i);
  SlcanParser parser;
  EXPECT_EQ(parse_in_chunks(parser, r.stream, cuts), r.frames);
  expect_recording_counters(parser.counters(), r.stream.size());
}

TEST(SlcanParser, ResynchronisesAfterAnEndlessLine) {
  SlcanParser parser;
  std::vector<SlcanFrame> got;
  const std::string noise(100000, '5');
  parser.feed(bytes_of(noise), [&](const SlcanFrame& f) { got.push_back(f); });
  parser.feed(bytes_of("\rt1011FF\r"), [&](const SlcanFrame& f) { got.push_back(f); });
  ASSERT_EQ(got.size(), 1U);
  EXPECT_EQ(got[0].frame, standard(0x101, {0xFF}));
  EXPECT_EQ(parser.counters().dropped_for(SlcanDropReason::overlong), 1U);
}

TEST(SlcanParser, ResetForgetsAPartialLine) {
  SlcanParser parser;
  std::vector<SlcanFrame> got;
  parser.feed(bytes_of("t1011"), [&](const SlcanFrame& f) { got.push_back(f); });
  parser.reset();
  parser.feed(bytes_of("t1021EE\r"), [&](const SlcanFrame& f) { got.push_back(f); });
  ASSERT_EQ(got.size(), 1U);
  EXPECT_EQ(got[0].frame.id, 0x102U);
  EXPECT_EQ(parser.counters().dropped_total(), 0U);
}

TEST(SlcanLine, RefusesIdentifiersOutOfRangeAndBadDigits) {
  SlcanDropReason why{};
  const std::string bad[] = {"t8001AA", "T2000000000", "tG011AA", "t101", "t1012AA", "t1011AAB", "x"};
  for (const std::string& line : bad) {
    EXPECT_FALSE(parse_slcan_frame_line(std::span<const char>(line.data(), line.size()), &why)) << line;
  }
}

TEST(SlcanEncoder, MatchesTheDatasheetLines) {
  const CanFrame f = standard(0x101, {0x0A, 0x1B, 0x2C, 0x3D, 0x4E, 0x5F, 0x60, 0x01});
  EXPECT_EQ(encode_slcan(f),
            "t1018"
            "0A1B2C3D4E5F6001\r");
  EXPECT_EQ(encode_slcan(f, 1234),
            "t1018"
            "0A1B2C3D4E5F6001"
            "04D2\r");
  EXPECT_EQ(encode_slcan(f, 60001),
            "t1018"
            "0A1B2C3D4E5F6001"
            "0001\r");  // adapter clock wraps
  CanFrame ext = standard(0xABCDE, {0xFF});
  ext.extended = true;
  EXPECT_EQ(encode_slcan(ext), "T000ABCDE1FF\r");
  CanFrame rtr = standard(0x7FF, {});
  rtr.remote = true;
  rtr.length = 2;
  EXPECT_EQ(encode_slcan(rtr), "r7FF2\r");
  rtr.extended = true;
  EXPECT_EQ(encode_slcan(rtr), "R000007FF2\r");
}

TEST(SlcanEncoder, RefusesWhatSlcanCannotCarry) {
  CanFrame fd = standard(0x101, {1});
  fd.fd = true;
  EXPECT_THROW((void)encode_slcan(fd), std::invalid_argument);
  CanFrame err = standard(0x040, {});
  err.error = true;
  EXPECT_THROW((void)encode_slcan(err), std::invalid_argument);
  EXPECT_THROW((void)encode_slcan(standard(0x800, {})), std::invalid_argument);
  CanFrame longer = standard(0x101, {});
  longer.length = 9;
  EXPECT_THROW((void)encode_slcan(longer), std::invalid_argument);
}

TEST(SlcanEncoder, SetupSequenceAndBitrates) {
  EXPECT_EQ(slcan_setup_sequence(), "C\rS8\rO\r");
  EXPECT_EQ(slcan_setup_sequence(SlcanBitrate::k10kbit), "C\rS0\rO\r");
  EXPECT_EQ(slcan_setup_sequence(SlcanBitrate::k500kbit), "C\rS6\rO\r");
  EXPECT_EQ(slcan_bitrate_from_bps(1'000'000), SlcanBitrate::k1Mbit);
  EXPECT_EQ(slcan_bitrate_from_bps(125'000), SlcanBitrate::k125kbit);
  EXPECT_EQ(slcan_bitrate_from_bps(83'333), std::nullopt);
}

TEST(SlcanRoundTrip, EncoderOutputParsesBackForEveryLengthAndKind) {
  SlcanParser parser;
  std::string stream;
  std::vector<SlcanFrame> expected;
  for (int len = 0; len <= 8; ++len) {
    for (int kind = 0; kind < 4; ++kind) {
      CanFrame f;
      f.extended = (kind & 1) != 0;
      f.remote = (kind & 2) != 0;
      f.id = f.extended ? 0x1ABCDEF0U + static_cast<unsigned>(len) : 0x700U + static_cast<unsigned>(len);
      f.length = static_cast<std::uint8_t>(len);
      if (!f.remote) {
        for (int i = 0; i < len; ++i) f.data[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(0x11 * i + kind);
      }
      const std::optional<std::uint16_t> stamp =
          (len % 2) ? std::optional<std::uint16_t>(static_cast<std::uint16_t>(len * 7000)) : std::nullopt;
      stream += encode_slcan(f, stamp);
      expected.push_back({f, stamp});
    }
  }
  std::vector<SlcanFrame> got;
  parser.feed(bytes_of(stream), [&](const SlcanFrame& f) { got.push_back(f); });
  EXPECT_EQ(got, expected);
  EXPECT_EQ(parser.counters().dropped_total(), 0U);
}

}  // namespace
}  // namespace rimu::drivers

namespace rimu::drivers {
namespace {

TEST(SlcanParser, RandomBytesNeverCrashAndEveryLineIsAccountedFor) {
  std::uint32_t state = 99;
  auto next = [&] { return state = state * 1103515245U + 12345U; };
  std::string noise;
  for (int i = 0; i < 200000; ++i) {
    // Mostly slcan-looking characters, so that some lines do parse.
    const char pick[] = "tTrRzZ0123456789ABCDEF\r\r\a\n\x01\xfe";
    noise += pick[(next() >> 8) % (sizeof pick - 1)];
  }
  SlcanParser parser;
  std::uint64_t frames = 0;
  parser.feed(bytes_of(noise), [&](const SlcanFrame& f) {
    ++frames;
    EXPECT_LE(f.frame.length, 8);
  });
  const SlcanCounters& c = parser.counters();
  EXPECT_EQ(c.frames, frames);
  EXPECT_EQ(c.bytes, noise.size());
  EXPECT_GT(c.dropped_total(), 0U);
}

}  // namespace
}  // namespace rimu::drivers
