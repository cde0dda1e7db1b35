#include "drivers/transport/sample_codec.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rimu::drivers {
namespace {

// Byte 7: bits 0-3 counter, 4 saturated, 5 self-test failed, 6 over-temperature.
constexpr std::uint8_t kCounterMask = 0x0F;
constexpr std::uint8_t kWireSaturated = 0x10;
constexpr std::uint8_t kWireSelfTestFailed = 0x20;
constexpr std::uint8_t kWireOverTemperature = 0x40;

}  // namespace

NodeSample decode_sample_payload(int node, const CanFrame& frame, std::int64_t host_time_ns) {
  const auto& d = frame.data;
  const std::uint32_t raw_bits = static_cast<std::uint32_t>(d[0]) | (static_cast<std::uint32_t>(d[1]) << 8U) |
                                 (static_cast<std::uint32_t>(d[2]) << 16U) | (static_cast<std::uint32_t>(d[3]) << 24U);
  const auto raw = static_cast<std::int32_t>(raw_bits);
  const std::uint8_t flags = d[7];

  NodeSample s;
  s.node = node;
  s.host_time_ns = host_time_ns;
  s.node_time_us = static_cast<std::uint32_t>(d[4]) | (static_cast<std::uint32_t>(d[5]) << 8U) |
                   (static_cast<std::uint32_t>(d[6]) << 16U);
  s.counter = flags & kCounterMask;
  std::uint8_t status = 0;
  if (flags & kWireSaturated) status |= kNodeSaturated;
  if (flags & kWireSelfTestFailed) status |= kNodeSelfTestFailed;
  if (flags & kWireOverTemperature) status |= kNodeOverTemperature;
  s.status = status;
  s.has_value = raw != kNoMeasurementRaw;
  s.specific_force_mps2 = s.has_value ? static_cast<double>(raw) * kSampleLsb_mps2 : 0.0;
  return s;
}

std::optional<NodeSample> SampleDecoder::decode(const ReceivedFrame& received) {
  const CanFrame& f = received.frame;
  if (f.error) {
    ++counts_.error_frames;
    bus_state_.apply(f, received.host_time_ns);
    return std::nullopt;
  }
  if (f.fd) {
    ++counts_.fd_frames;
    return std::nullopt;
  }
  if (f.remote) {
    ++counts_.remote_frames;
    return std::nullopt;
  }
  if (f.extended) {
    ++counts_.extended_frames;
    return std::nullopt;
  }
  const std::optional<int> node = map_.node_of(f.id);
  if (!node) {
    ++counts_.unknown_id;
    return std::nullopt;
  }
  if (f.length != kSampleLength) {
    ++counts_.wrong_length;
    return std::nullopt;
  }
  ++counts_.samples;
  // A set reserved bit is decoded all the same: the other fields keep their meaning, and
  // losing a measurement over a bit the protocol does not define would be worse. It is
  // counted so that a node speaking a newer protocol shows up in the health output.
  if (f.data[7] & kStatusReservedBit) ++counts_.reserved_bit_set;
  NodeSample s = decode_sample_payload(*node, f, received.host_time_ns);
  if (!s.has_value) ++counts_.no_value;
  return s;
}

CanFrame encode_sample(const NodeSample& sample, const NodeIdMap& map) {
  CanFrame f;
  f.id = map.id_of(sample.node);  // throws for a node outside the map
  f.length = kSampleLength;

  std::int32_t raw = kNoMeasurementRaw;
  if (sample.has_value) {
    const double scaled = std::round(sample.specific_force_mps2 / kSampleLsb_mps2);
    // INT32_MIN itself is reserved for "no measurement", so the lowest value is one above.
    if (!std::isfinite(scaled) || scaled < static_cast<double>(INT32_MIN + 1) ||
        scaled > static_cast<double>(INT32_MAX)) {
      throw std::invalid_argument("node " + std::to_string(sample.node) + ": specific force " +
                                  std::to_string(sample.specific_force_mps2) +
                                  " m/s^2 does not fit the int32 sample field (1e-6 m/s^2 LSB)");
    }
    raw = static_cast<std::int32_t>(scaled);
  }
  const auto raw_bits = static_cast<std::uint32_t>(raw);
  const std::uint32_t t = sample.node_time_us % kNodeTimeModulus_us;
  f.data[0] = static_cast<std::uint8_t>(raw_bits);
  f.data[1] = static_cast<std::uint8_t>(raw_bits >> 8U);
  f.data[2] = static_cast<std::uint8_t>(raw_bits >> 16U);
  f.data[3] = static_cast<std::uint8_t>(raw_bits >> 24U);
  f.data[4] = static_cast<std::uint8_t>(t);
  f.data[5] = static_cast<std::uint8_t>(t >> 8U);
  f.data[6] = static_cast<std::uint8_t>(t >> 16U);
  std::uint8_t flags = sample.counter & kCounterMask;
  if (sample.status & kNodeSaturated) flags |= kWireSaturated;
  if (sample.status & kNodeSelfTestFailed) flags |= kWireSelfTestFailed;
  if (sample.status & kNodeOverTemperature) flags |= kWireOverTemperature;
  f.data[7] = flags;
  return f;
}

}  // namespace rimu::drivers
