// Fuzz target: arbitrary CAN frames, error frames included, through the sample codec and
// the bus state (drivers/transport/sample_codec, bus_state), on an arbitrary node map.
// Every frame must land in exactly the kind the header promises, counters only grow, every
// decoded sample is in range and encodes back to its own frame, and the bus levels stay
// consistent (error-passive is past warning).

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <vector>

#include "drivers/transport/node_id_map.hpp"
#include "drivers/transport/sample_codec.hpp"
#include "tests/fuzz/fuzz_check.hpp"
#include "tests/fuzz/fuzz_input.hpp"

namespace {

using namespace rimu::drivers;
using rimu::fuzz::FuzzInput;

std::optional<NodeIdMap> make_map(FuzzInput& in) {
  if (!in.flag()) return NodeIdMap();  // the protocol's default, most of the time
  // Bases reach past 0x7FF and to the top of uint32, where base + k would wrap.
  const std::uint32_t base = in.flag() ? in.in_range<std::uint32_t>(0, 0x800) : in.take<std::uint32_t>();
  const int count = in.in_range(0, kMaxNodes + 1);
  std::vector<NodeIdOverride> overrides(in.in_range<std::size_t>(0, 3));
  for (auto& o : overrides) {
    o.node = in.in_range(-1, kMaxNodes + 1);
    o.can_id = in.flag() ? in.in_range<std::uint32_t>(0, 0x7FF) : in.take<std::uint32_t>();
  }
  try {
    NodeIdMap map(base, count, overrides);
    // What the map accepted must be what it was asked for, with no arithmetic wrap.
    RIMU_FUZZ_CHECK(map.node_count() == count, "node count");
    for (int k = 1; k <= count; ++k) {
      std::optional<std::uint32_t> wanted;
      for (const auto& o : overrides) {
        if (o.node == k) wanted = o.can_id;
      }
      const std::uint64_t expected = wanted ? *wanted : std::uint64_t{base} + static_cast<std::uint64_t>(k);
      RIMU_FUZZ_CHECK(map.id_of(k) == expected, "node %d: map says 0x%X, base 0x%X + k is 0x%llX", k, map.id_of(k),
                      base, static_cast<unsigned long long>(expected));
      RIMU_FUZZ_CHECK(map.node_of(map.id_of(k)) == k, "node_of(id_of(%d))", k);
    }
    return map;
  } catch (const NodeIdMapError& e) {
    RIMU_FUZZ_CHECK(e.what()[0] != '\0', "map error without a message");
    return std::nullopt;
  }
}

CanFrame make_frame(FuzzInput& in, const NodeIdMap& map) {
  CanFrame f;
  const std::uint8_t kind = in.take<std::uint8_t>();
  const std::uint8_t shape = kind & 0x7;
  if (shape < 4) {
    // A node's identifier, usually with a sample's length: the path to a decoded sample.
    f.id = map.id_of(in.in_range(1, map.node_count()));
    f.length = (kind & 0x8) ? in.in_range<std::uint8_t>(0, 64) : kSampleLength;
  } else {
    f.id = in.take<std::uint32_t>() & 0x1FFFFFFFU;
    f.length = in.in_range<std::uint8_t>(0, 64);
  }
  const std::uint8_t flags = in.take<std::uint8_t>();
  if (shape >= 4 || (kind & 0x10)) {
    f.extended = flags & 1;
    f.remote = flags & 2;
    f.error = flags & 4;
    f.fd = flags & 8;
    if (f.fd) f.fd_flags = static_cast<std::uint8_t>(flags >> 4);  // BRS/ESI exist on FD frames only
  }
  if (!f.extended && !f.error) f.id &= 0x7FF;
  if (!f.fd && f.length > 8) f.length = 8;
  if (f.error) f.id = in.take<std::uint16_t>() & 0x3FF;  // the error class bits
  const auto payload = in.bytes(f.length);
  for (std::size_t i = 0; i < payload.size(); ++i) f.data[i] = payload[i];
  return f;
}

void check_monotone(const FrameCounts& a, const FrameCounts& b) {
  RIMU_FUZZ_CHECK(b.samples >= a.samples && b.error_frames >= a.error_frames && b.fd_frames >= a.fd_frames &&
                      b.remote_frames >= a.remote_frames && b.extended_frames >= a.extended_frames &&
                      b.unknown_id >= a.unknown_id && b.wrong_length >= a.wrong_length &&
                      b.reserved_bit_set >= a.reserved_bit_set && b.no_value >= a.no_value,
                  "a frame counter went down");
}

void check_bus(const BusState& b, const BusState& before, std::int64_t t, bool was_error) {
  RIMU_FUZZ_CHECK(!b.error_passive || b.error_warning, "error-passive without error-warning");
  RIMU_FUZZ_CHECK(b.warning_entries <= b.error_frames && b.passive_entries <= b.error_frames &&
                      b.bus_off_entries <= b.error_frames && b.restarts <= b.error_frames,
                  "more level entries than error frames");
  const std::array<std::uint64_t, 13> now{
      b.error_frames,       b.warning_entries, b.passive_entries, b.bus_off_entries,   b.restarts,
      b.rx_overflows,       b.tx_overflows,    b.tx_timeouts,     b.lost_arbitrations, b.protocol_violations,
      b.transceiver_faults, b.missing_acks,    b.bus_errors};
  const std::array<std::uint64_t, 13> then{
      before.error_frames,      before.warning_entries,     before.passive_entries,    before.bus_off_entries,
      before.restarts,          before.rx_overflows,        before.tx_overflows,       before.tx_timeouts,
      before.lost_arbitrations, before.protocol_violations, before.transceiver_faults, before.missing_acks,
      before.bus_errors};
  for (std::size_t i = 0; i < now.size(); ++i) RIMU_FUZZ_CHECK(now[i] >= then[i], "bus counter %zu went down", i);
  if (was_error) {
    RIMU_FUZZ_CHECK(b.error_frames == before.error_frames + 1 && b.last_error_frame_ns == t,
                    "error frame not folded in");
  } else {
    RIMU_FUZZ_CHECK(b == before, "a frame that is not an error frame changed the bus state");
  }
}

void check_sample(const NodeSample& s, const CanFrame& f, const NodeIdMap& map, std::int64_t t) {
  RIMU_FUZZ_CHECK(s.node >= 1 && s.node <= map.node_count() && map.id_of(s.node) == f.id, "node %d", s.node);
  RIMU_FUZZ_CHECK(s.host_time_ns == t, "host time");
  RIMU_FUZZ_CHECK(s.node_time_us < kNodeTimeModulus_us && s.counter < 16 && s.status <= 7, "field range");
  RIMU_FUZZ_CHECK(std::isfinite(s.specific_force_mps2), "non-finite value");
  RIMU_FUZZ_CHECK(std::fabs(s.specific_force_mps2) <= 2147.483648, "value %g", s.specific_force_mps2);
  RIMU_FUZZ_CHECK(s.has_value || s.specific_force_mps2 == 0.0, "value without has_value");
  // The node would have sent exactly this frame (bar the reserved bit, which encoders leave 0).
  const CanFrame back = encode_sample(s, map);
  CanFrame sent = f;
  sent.data[7] = static_cast<std::uint8_t>(sent.data[7] & ~kStatusReservedBit);
  RIMU_FUZZ_CHECK(back == sent, "encode(decode(frame)) differs from the frame");
  RIMU_FUZZ_CHECK(decode_sample_payload(s.node, back, t) == s, "decode(encode(sample)) differs");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzInput in(data, size);
  const std::optional<NodeIdMap> map = make_map(in);
  if (!map) return 0;
  SampleDecoder decoder(*map);
  std::uint64_t frames = 0;
  std::int64_t t = 1'700'000'000'000'000'000;
  while (!in.empty()) {
    ReceivedFrame r;
    r.frame = make_frame(in, *map);
    t += std::int64_t{in.take<std::int16_t>()} * 1000;  // receive times go back as well as forward
    r.host_time_ns = t;
    const FrameCounts before = decoder.counts();
    const BusState bus_before = decoder.bus_state();
    const std::optional<NodeSample> sample = decoder.decode(r);
    ++frames;
    const FrameCounts& c = decoder.counts();
    check_monotone(before, c);
    RIMU_FUZZ_CHECK(c.samples + c.not_samples() == frames, "every frame must land in exactly one kind");
    RIMU_FUZZ_CHECK(c.no_value <= c.samples && c.reserved_bit_set <= c.samples, "sample sub-counts");
    RIMU_FUZZ_CHECK(c.error_frames == decoder.bus_state().error_frames, "error frames counted twice over");
    check_bus(decoder.bus_state(), bus_before, t, r.frame.error);

    // The kind, decided independently in the documented order.
    const CanFrame& f = r.frame;
    const bool is_sample = !f.error && !f.fd && !f.remote && !f.extended && map->node_of(f.id) &&
                           f.length == kSampleLength;
    RIMU_FUZZ_CHECK(sample.has_value() == is_sample, "sample decoded: %d, expected %d", sample.has_value(), is_sample);
    if (f.error) RIMU_FUZZ_CHECK(c.error_frames == before.error_frames + 1, "error frame kind");
    else if (f.fd) RIMU_FUZZ_CHECK(c.fd_frames == before.fd_frames + 1, "fd frame kind");
    else if (f.remote) RIMU_FUZZ_CHECK(c.remote_frames == before.remote_frames + 1, "remote frame kind");
    else if (f.extended) RIMU_FUZZ_CHECK(c.extended_frames == before.extended_frames + 1, "extended frame kind");
    else if (!map->node_of(f.id)) RIMU_FUZZ_CHECK(c.unknown_id == before.unknown_id + 1, "unknown id kind");
    else if (f.length != kSampleLength) RIMU_FUZZ_CHECK(c.wrong_length == before.wrong_length + 1, "wrong length kind");
    if (sample) {
      check_sample(*sample, f, *map, t);
      RIMU_FUZZ_CHECK(c.no_value == before.no_value + (sample->has_value ? 0U : 1U), "no-value count");
    }
  }
  return 0;
}
