#pragma once
// The sensor-node sample frame of protocol.md ("CAN transport"), both ways. Pure: no I/O, no
// clock (the receive time comes with the frame), no allocation per frame.

#include <cstdint>
#include <optional>

#include "drivers/can_frame.hpp"
#include "drivers/node_sample.hpp"
#include "drivers/transport/bus_state.hpp"
#include "drivers/transport/node_id_map.hpp"

namespace rimu::drivers {

inline constexpr double kSampleLsb_mps2 = 1e-6;
inline constexpr std::int32_t kNoMeasurementRaw = INT32_MIN;  // "no valid measurement"
inline constexpr std::uint8_t kSampleLength = 8;
inline constexpr std::uint32_t kNodeTimeModulus_us = 1U << 24;
inline constexpr std::uint8_t kStatusReservedBit = 0x80;  // byte 7 bit 7, sent as 0

// What became of every frame offered to a SampleDecoder. Each frame lands in exactly one of
// the first eight kinds, tested in this order: error, fd, remote, extended, unknown_id,
// wrong_length, sample. reserved_bit_set and no_value further describe some of the samples.
struct FrameCounts {
  std::uint64_t samples = 0;       // decoded and handed on
  std::uint64_t error_frames = 0;  // CAN_ERR_FLAG: folded into BusState
  std::uint64_t fd_frames = 0;
  std::uint64_t remote_frames = 0;     // RTR
  std::uint64_t extended_frames = 0;   // 29-bit identifier
  std::uint64_t unknown_id = 0;        // 11-bit identifier that is no node's
  std::uint64_t wrong_length = 0;      // a node's identifier with DLC != 8
  std::uint64_t reserved_bit_set = 0;  // samples whose byte 7 bit 7 was set (still decoded)
  std::uint64_t no_value = 0;          // samples that carried INT32_MIN

  std::uint64_t not_samples() const {
    return error_frames + fd_frames + remote_frames + extended_frames + unknown_id + wrong_length;
  }
  friend bool operator==(const FrameCounts&, const FrameCounts&) = default;
};

// Turns the frames of one bus into samples, counting what is not a sample and keeping the
// bus state from its error frames.
class SampleDecoder {
 public:
  explicit SampleDecoder(NodeIdMap map) : map_(map) {}

  std::optional<NodeSample> decode(const ReceivedFrame& received);

  const NodeIdMap& map() const { return map_; }
  const FrameCounts& counts() const { return counts_; }
  const BusState& bus_state() const { return bus_state_; }

 private:
  NodeIdMap map_;
  FrameCounts counts_;
  BusState bus_state_;
};

// Bytes 0..7 of a sample frame, whoever owns the identifier. Exposed for the simulator and
// for tests; decode() is the usual way in.
NodeSample decode_sample_payload(int node, const CanFrame& frame, std::int64_t host_time_ns);

// The inverse of decode: the frame node `sample.node` sends for this sample. node_time_us
// and counter are reduced modulo 2^24 and 16, as the node's own would be. Throws
// std::invalid_argument naming the node when the node is not in the map or a value that
// has_value marks valid does not fit int32 (saturation is the sender's business: it clamps
// and sets kNodeSaturated itself).
CanFrame encode_sample(const NodeSample& sample, const NodeIdMap& map);

}  // namespace rimu::drivers
