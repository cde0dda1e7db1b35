// Black-box: golden frames of protocol.md through SampleDecoder / encode_sample.
#include "drivers/transport/sample_codec.hpp"

#include <gtest/gtest.h>

#include <initializer_list>
#include <limits>

namespace rimu::drivers {
namespace {

CanFrame frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  CanFrame f;
  f.id = id;
  f.length = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (const std::uint8_t b : bytes) f.data[i++] = b;
  return f;
}

ReceivedFrame received(const CanFrame& f, std::int64_t t_ns = 1'700'000'000'123'456'000) {
  return ReceivedFrame{f, t_ns, 0};
}

TEST(SampleCodec, DecodesTheDatasheetExample) {
  // protocol.md's log example: 101#0A1B2C3D4E5F6001.
  SampleDecoder decoder{NodeIdMap{}};
  const auto s = decoder.decode(received(frame(0x101, {0x0A, 0x1B, 0x2C, 0x3D, 0x4E, 0x5F, 0x60, 0x01})));
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->node, 1);
  EXPECT_EQ(s->host_time_ns, 1'700'000'000'123'456'000);
  EXPECT_TRUE(s->has_value);
  EXPECT_DOUBLE_EQ(s->specific_force_mps2, 0x3D2C1B0A * 1e-6);  // 1026.300682 m/s^2
  EXPECT_EQ(s->node_time_us, 0x605F4EU);
  EXPECT_EQ(s->counter, 1);
  EXPECT_EQ(s->status, 0);
  EXPECT_EQ(decoder.counts().samples, 1U);
}

TEST(SampleCodec, ValueIsSignedLittleEndianMicroMetresPerSecondSquared) {
  SampleDecoder decoder{NodeIdMap{}};
  struct Case {
    std::initializer_list<std::uint8_t> value_bytes;
    double expected_mps2;
  };
  const Case cases[] = {
      {{0xC0, 0xBD, 0xF0, 0xFF}, -1.0},  // -1000000
      {{0x40, 0x42, 0x0F, 0x00}, 1.0},   // 1000000
      {{0x01, 0x00, 0x00, 0x00}, 1e-6},         {{0xFF, 0xFF, 0xFF, 0xFF}, -1e-6},
      {{0xFF, 0xFF, 0xFF, 0x7F}, 2147.483647},   // INT32_MAX
      {{0x01, 0x00, 0x00, 0x80}, -2147.483647},  // INT32_MIN + 1: lowest real value
      {{0x00, 0x00, 0x00, 0x00}, 0.0},
  };
  for (const Case& c : cases) {
    CanFrame f = frame(0x104, {0, 0, 0, 0, 0, 0, 0, 0});
    std::size_t i = 0;
    for (const std::uint8_t b : c.value_bytes) f.data[i++] = b;
    const auto s = decoder.decode(received(f));
    ASSERT_TRUE(s.has_value());
    EXPECT_EQ(s->node, 4);
    EXPECT_TRUE(s->has_value);
    EXPECT_NEAR(s->specific_force_mps2, c.expected_mps2, 1e-12);
  }
}

TEST(SampleCodec, Int32MinMeansNoMeasurementNotAValue) {
  SampleDecoder decoder{NodeIdMap{}};
  const auto s = decoder.decode(received(frame(0x107, {0x00, 0x00, 0x00, 0x80, 1, 2, 3, 0x05})));
  ASSERT_TRUE(s.has_value());
  EXPECT_FALSE(s->has_value);
  EXPECT_EQ(s->specific_force_mps2, 0.0);
  EXPECT_EQ(s->node_time_us, 0x030201U);
  EXPECT_EQ(s->counter, 5);
  EXPECT_EQ(decoder.counts().no_value, 1U);
  EXPECT_EQ(decoder.counts().samples, 1U);
}

TEST(SampleCodec, NodeTimestampIsUint24LittleEndian) {
  SampleDecoder decoder{NodeIdMap{}};
  auto t = [&](std::uint8_t b4, std::uint8_t b5, std::uint8_t b6) {
    return decoder.decode(received(frame(0x102, {0, 0, 0, 0, b4, b5, b6, 0})))->node_time_us;
  };
  EXPECT_EQ(t(0x00, 0x00, 0x00), 0U);
  EXPECT_EQ(t(0x01, 0x00, 0x00), 1U);
  EXPECT_EQ(t(0x00, 0x01, 0x00), 256U);
  EXPECT_EQ(t(0x00, 0x00, 0x01), 65536U);
  EXPECT_EQ(t(0xFF, 0xFF, 0xFF), 16'777'215U);
}

TEST(SampleCodec, StatusByteCounterAndFlags) {
  SampleDecoder decoder{NodeIdMap{}};
  auto status = [&](std::uint8_t b7) { return *decoder.decode(received(frame(0x103, {0, 0, 0, 0, 0, 0, 0, b7}))); };
  EXPECT_EQ(status(0x0F).counter, 15);
  EXPECT_EQ(status(0x0F).status, 0);
  EXPECT_EQ(status(0x10).status, kNodeSaturated);
  EXPECT_EQ(status(0x20).status, kNodeSelfTestFailed);
  EXPECT_EQ(status(0x40).status, kNodeOverTemperature);
  const NodeSample all = status(0x7A);
  EXPECT_EQ(all.counter, 10);
  EXPECT_EQ(all.status, kNodeSaturated | kNodeSelfTestFailed | kNodeOverTemperature);
  EXPECT_EQ(decoder.counts().reserved_bit_set, 0U);
}

TEST(SampleCodec, ReservedBitIsCountedAndTheSampleStillDecoded) {
  SampleDecoder decoder{NodeIdMap{}};
  const auto s = decoder.decode(received(frame(0x101, {0x40, 0x42, 0x0F, 0x00, 9, 0, 0, 0x83})));
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->counter, 3);
  EXPECT_EQ(s->status, 0);  // bit 7 is not a status flag
  EXPECT_DOUBLE_EQ(s->specific_force_mps2, 1.0);
  EXPECT_EQ(decoder.counts().reserved_bit_set, 1U);
  EXPECT_EQ(decoder.counts().samples, 1U);
}

TEST(SampleCodec, NonSampleFramesAreCountedByKindAndNeverDecoded) {
  SampleDecoder decoder{NodeIdMap{}};
  const CanFrame good = frame(0x101, {1, 2, 3, 4, 5, 6, 7, 8});

  CanFrame unknown = good;
  unknown.id = 0x108;
  CanFrame short_frame = frame(0x101, {1, 2, 3, 4, 5, 6, 7});
  CanFrame empty = frame(0x101, {});
  CanFrame remote = good;
  remote.remote = true;
  CanFrame extended = good;
  extended.extended = true;  // 0x00000101 extended is not node 1
  CanFrame fd = good;
  fd.fd = true;
  CanFrame error = frame(can_error::kBusOff, {0, 0, 0, 0, 0, 0, 0, 0});
  error.error = true;
  CanFrame error_on_node_id = frame(0x101, {0, 0, 0, 0, 0, 0, 0, 0});
  error_on_node_id.error = true;  // class bits 0x101 — still an error frame, not node 1

  for (const CanFrame& f : {unknown, short_frame, empty, remote, extended, fd, error, error_on_node_id}) {
    EXPECT_FALSE(decoder.decode(received(f)).has_value());
  }
  const FrameCounts& c = decoder.counts();
  EXPECT_EQ(c.unknown_id, 1U);
  EXPECT_EQ(c.wrong_length, 2U);
  EXPECT_EQ(c.remote_frames, 1U);
  EXPECT_EQ(c.extended_frames, 1U);
  EXPECT_EQ(c.fd_frames, 1U);
  EXPECT_EQ(c.error_frames, 2U);
  EXPECT_EQ(c.samples, 0U);
  EXPECT_EQ(c.not_samples(), 8U);
  EXPECT_TRUE(decoder.decode(received(good)).has_value());
  EXPECT_EQ(decoder.counts().samples, 1U);
}

TEST(SampleCodec, ErrorFramesReachTheBusState) {
  SampleDecoder decoder{NodeIdMap{}};
  CanFrame error = frame(can_error::kBusOff, {0, 0, 0, 0, 0, 0, 0, 0});
  error.error = true;
  EXPECT_FALSE(decoder.decode(received(error, 42)).has_value());
  EXPECT_TRUE(decoder.bus_state().bus_off);
  EXPECT_EQ(decoder.bus_state().last_change_ns, 42);
}

TEST(SampleCodec, EncodeProducesTheDatasheetFrame) {
  NodeSample s;
  s.node = 1;
  s.has_value = true;
  s.specific_force_mps2 = 0x3D2C1B0A * 1e-6;
  s.node_time_us = 0x605F4E;
  s.counter = 1;
  const CanFrame f = encode_sample(s, NodeIdMap{});
  EXPECT_EQ(f, frame(0x101, {0x0A, 0x1B, 0x2C, 0x3D, 0x4E, 0x5F, 0x60, 0x01}));
}

TEST(SampleCodec, EncodeWrapsTimeAndCounterAndMapsFlags) {
  NodeSample s;
  s.node = 7;
  s.has_value = false;
  s.node_time_us = (1U << 24) + 5;  // a node clock past its first wrap
  s.counter = 17;
  s.status = kNodeSaturated | kNodeOverTemperature;
  const CanFrame f = encode_sample(s, NodeIdMap{});
  EXPECT_EQ(f, frame(0x107, {0x00, 0x00, 0x00, 0x80, 0x05, 0x00, 0x00, 0x51}));
}

TEST(SampleCodec, EncodeRefusesWhatTheFrameCannotCarry) {
  const NodeIdMap map;
  NodeSample s;
  s.node = 2;
  s.has_value = true;
  s.specific_force_mps2 = 2147.484;  // just above INT32_MAX LSBs
  EXPECT_THROW((void)encode_sample(s, map), std::invalid_argument);
  s.specific_force_mps2 = -2147.483648;  // INT32_MIN itself is "no measurement"
  EXPECT_THROW((void)encode_sample(s, map), std::invalid_argument);
  s.specific_force_mps2 = std::numeric_limits<double>::quiet_NaN();
  try {
    (void)encode_sample(s, map);
    ADD_FAILURE() << "NaN was encoded";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("node 2"), std::string::npos) << e.what();
  }
  s.specific_force_mps2 = 0.0;
  s.node = 8;
  EXPECT_THROW((void)encode_sample(s, map), NodeIdMapError);
}

TEST(SampleCodec, EncodeThenDecodeIsIdentityOverTheWholeRange) {
  const NodeIdMap map(0x300, 16);
  SampleDecoder decoder{map};
  std::uint32_t state = 12345;
  auto next = [&] { return state = state * 1664525U + 1013904223U; };
  for (int i = 0; i < 20000; ++i) {
    NodeSample s;
    s.node = 1 + static_cast<int>(next() % 16);
    s.host_time_ns = static_cast<std::int64_t>(next());
    s.node_time_us = next() % (1U << 24);
    s.counter = static_cast<std::uint8_t>(next() % 16);
    s.status = static_cast<std::uint8_t>(next() % 8);
    s.has_value = (next() % 10) != 0;
    std::int32_t raw = static_cast<std::int32_t>(next());
    if (raw == INT32_MIN) raw = 0;
    s.specific_force_mps2 = s.has_value ? raw * 1e-6 : 0.0;
    const auto back = decoder.decode(ReceivedFrame{encode_sample(s, map), s.host_time_ns, 0});
    ASSERT_TRUE(back.has_value());
    ASSERT_EQ(*back, s) << "raw " << raw;
  }
}

}  // namespace
}  // namespace rimu::drivers
