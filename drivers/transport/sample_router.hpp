#pragma once
// Several sources (CAN interfaces, serial adapters, logs) into one NodeSample stream: each
// node is read from the one source the configuration names for it. Pure: frames and their
// times come in as arguments.

#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "drivers/can_frame.hpp"
#include "drivers/node_sample.hpp"
#include "drivers/transport/node_id_map.hpp"
#include "drivers/transport/sample_codec.hpp"

namespace rimu::drivers {

// Which named source carries each node: source_of_node[k-1] for node k. Names are what the
// configuration uses ("can0", "vcan0", "/dev/ttyUSB0").
struct NodeSourceSelection {
  std::vector<std::string> source_of_node;

  static NodeSourceSelection all_on(const std::string& source, int node_count) {
    return NodeSourceSelection{std::vector<std::string>(static_cast<std::size_t>(node_count), source)};
  }
};

class SourceSelectionError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Per-source bookkeeping, in the order of the source names given to the router.
struct SourceTraffic {
  std::string name;
  FrameCounts frames;                 // what this source's frames were (SampleDecoder's counts)
  std::uint64_t foreign_samples = 0;  // valid sample frames of a node that is not this source's
  BusState bus;
};

class SampleRouter {
 public:
  using SampleHandler = std::function<void(const NodeSample&)>;

  // source_names[i] is the source whose frames arrive with ReceivedFrame::source == i.
  // Throws SourceSelectionError when the selection and the map disagree on the node count,
  // a node names a source that is not in source_names, or a name is there twice.
  SampleRouter(const NodeIdMap& map, const NodeSourceSelection& selection, std::vector<std::string> source_names,
               SampleHandler on_sample);

  // One frame from source received.source.
  void route(const ReceivedFrame& received);

  std::optional<std::uint16_t> source_index(const std::string& name) const;
  const std::vector<SourceTraffic>& traffic() const { return traffic_; }
  // Frames whose source index matched no source (a wiring bug, not a bus problem).
  std::uint64_t frames_from_unknown_source() const { return unknown_source_; }
  // Sample frames of node k that came from some source other than its own.
  std::uint64_t foreign_samples_of_node(int node) const {
    return foreign_by_node_.at(static_cast<std::size_t>(node - 1));
  }

 private:
  std::vector<SampleDecoder> decoders_;
  std::vector<SourceTraffic> traffic_;
  std::vector<std::uint16_t> source_of_node_;  // node k -> source index, at k-1
  std::vector<std::uint64_t> foreign_by_node_;
  std::uint64_t unknown_source_ = 0;
  SampleHandler on_sample_;
};

}  // namespace rimu::drivers
