#include "drivers/transport/sample_router.hpp"

#include <algorithm>

namespace rimu::drivers {

SampleRouter::SampleRouter(const NodeIdMap& map, const NodeSourceSelection& selection,
                           std::vector<std::string> source_names, SampleHandler on_sample)
    : on_sample_(std::move(on_sample)) {
  const auto node_count = static_cast<std::size_t>(map.node_count());
  if (selection.source_of_node.size() != node_count) {
    throw SourceSelectionError("source selection names a source for " +
                               std::to_string(selection.source_of_node.size()) + " nodes, the CAN ID map has " +
                               std::to_string(node_count));
  }
  if (source_names.size() > UINT16_MAX) {
    throw SourceSelectionError("too many sources (" + std::to_string(source_names.size()) + ")");
  }
  for (std::size_t i = 0; i < source_names.size(); ++i) {
    if (std::find(source_names.begin(), source_names.begin() + static_cast<std::ptrdiff_t>(i), source_names[i]) !=
        source_names.begin() + static_cast<std::ptrdiff_t>(i)) {
      throw SourceSelectionError("source '" + source_names[i] + "' is listed twice");
    }
  }
  for (std::size_t k = 0; k < node_count; ++k) {
    const std::string& wanted = selection.source_of_node[k];
    const auto it = std::find(source_names.begin(), source_names.end(), wanted);
    if (it == source_names.end()) {
      throw SourceSelectionError("node " + std::to_string(k + 1) + " is on source '" + wanted +
                                 "', which is not configured");
    }
    source_of_node_.push_back(static_cast<std::uint16_t>(it - source_names.begin()));
  }
  foreign_by_node_.assign(node_count, 0);
  decoders_.assign(source_names.size(), SampleDecoder(map));
  for (std::string& name : source_names) traffic_.push_back(SourceTraffic{std::move(name), {}, 0, {}});
}

void SampleRouter::route(const ReceivedFrame& received) {
  if (received.source >= decoders_.size()) {
    ++unknown_source_;
    return;
  }
  SampleDecoder& decoder = decoders_[received.source];
  SourceTraffic& traffic = traffic_[received.source];
  const std::optional<NodeSample> sample = decoder.decode(received);
  traffic.frames = decoder.counts();
  if (received.frame.error) traffic.bus = decoder.bus_state();
  if (!sample) return;
  const auto slot = static_cast<std::size_t>(sample->node - 1);
  if (source_of_node_[slot] != received.source) {
    ++traffic.foreign_samples;
    ++foreign_by_node_[slot];
    return;
  }
  if (on_sample_) on_sample_(*sample);
}

std::optional<std::uint16_t> SampleRouter::source_index(const std::string& name) const {
  for (std::size_t i = 0; i < traffic_.size(); ++i) {
    if (traffic_[i].name == name) return static_cast<std::uint16_t>(i);
  }
  return std::nullopt;
}

}  // namespace rimu::drivers
