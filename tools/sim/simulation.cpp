#include "tools/sim/simulation.hpp"

#include <algorithm>
#include <cmath>

namespace rimu::sim {

struct Simulation::State {
  // A source waiting in the heap: the smallest key comes out first, ties by source index, so
  // the order is the same on every run.
  struct Entry {
    std::int64_t key_ns;
    std::uint32_t source;
    bool operator>(const Entry& o) const { return key_ns != o.key_ns ? key_ns > o.key_ns : source > o.source; }
  };
  struct PendingBackground {
    BackgroundStream stream;
    BackgroundKind kind;
    std::int64_t time_ns = 0;
    drivers::CanFrame frame;
    bool lost = false;
  };

  State(const Scenario& s, std::uint64_t seed_value)
      : scenario(s),
        seed(seed_value),
        start_time_ns(static_cast<std::int64_t>(std::llround(s.start_time_s * 1e9))),
        map(s.can_id_base, s.node_count),
        nodes(resolve_node_parameters(scenario, seed_value)),
        windows(bus_off_windows(scenario.bus)),
        events(bus_event_timeline(scenario.bus, scenario.duration_s)),
        expected(s.node_count, s.truth) {}

  Scenario scenario;
  std::uint64_t seed;
  std::int64_t start_time_ns;
  drivers::NodeIdMap map;
  std::vector<NodeParameters> nodes;
  std::vector<BusOffWindow> windows;
  std::vector<TimedBusEvent> events;
  std::size_t next_event = 0;
  ExpectedHealth expected;
  std::vector<NodeStream> streams;
  std::vector<PendingBackground> background;
  std::vector<Entry> heap;
  SimulationCounts counts;
  bool started = false;
  bool finished = false;

  std::uint32_t background_base() const { return static_cast<std::uint32_t>(streams.size()); }
  std::uint32_t event_source() const { return background_base() + static_cast<std::uint32_t>(background.size()); }

  void push(std::int64_t key, std::uint32_t source) {
    heap.push_back({key, source});
    std::push_heap(heap.begin(), heap.end(), std::greater<>());
  }

  void start() {
    started = true;
    streams.reserve(nodes.size());
    for (const NodeParameters& p : nodes) streams.emplace_back(p, scenario, &windows, &map, start_time_ns, seed);
    for (int k = 0; k < kBackgroundKindCount; ++k) {
      const auto kind = static_cast<BackgroundKind>(k);
      const double rate = rate_hz(scenario.bus.background, kind);
      if (rate <= 0.0) continue;
      background.push_back(
          {BackgroundStream(kind, rate, scenario.duration_s, map, seed, &windows), kind, 0, {}, false});
    }
    heap.reserve(streams.size() + background.size() + 1);
    for (std::uint32_t i = 0; i < streams.size(); ++i) {
      if (streams[i].advance(expected)) push(streams[i].key_ns(), i);
    }
    for (std::uint32_t i = 0; i < background.size(); ++i) {
      PendingBackground& b = background[i];
      if (b.stream.next(b.time_ns, b.frame, b.lost)) push(b.time_ns, background_base() + i);
    }
    if (!events.empty()) push(events.front().time_ns, event_source());
  }

  bool next(SimulatedFrame& out) {
    if (!started) start();
    while (!heap.empty()) {
      std::pop_heap(heap.begin(), heap.end(), std::greater<>());
      const std::uint32_t source = heap.back().source;
      heap.pop_back();
      bool emitted = false;
      if (source < background_base()) {
        NodeStream& s = streams[source];
        if (s.delivered()) {
          out.received.frame = s.frame();
          out.received.host_time_ns = s.sample().host_time_ns;
          out.origin = FrameOrigin::sample;
          out.sample = s.sample();
          out.sample_time_s = s.sample_time_s();
          ++counts.sample_frames;
          emitted = true;
        }
        if (s.advance(expected)) push(s.key_ns(), source);
      } else if (source < event_source()) {
        PendingBackground& b = background[source - background_base()];
        if (b.lost) {
          ++counts.background_lost_bus_off;
        } else {
          out.received.frame = b.frame;
          out.received.host_time_ns = start_time_ns + b.time_ns;
          out.origin = FrameOrigin::background;
          out.background = b.kind;
          ++counts.background_frames;
          ++counts.background_by_kind[static_cast<std::size_t>(b.kind)];
          emitted = true;
        }
        if (b.stream.next(b.time_ns, b.frame, b.lost)) push(b.time_ns, source);
      } else {
        const TimedBusEvent& e = events[next_event++];
        out.received.frame = bus_event_frame(e.kind);
        out.received.host_time_ns = start_time_ns + e.time_ns;
        out.origin = FrameOrigin::bus_event;
        out.bus_event = e.kind;
        ++counts.error_frames;
        emitted = true;
        if (next_event < events.size()) push(events[next_event].time_ns, source);
      }
      if (emitted) {
        out.received.source = 0;
        if (counts.frames == 0) counts.first_time_ns = out.received.host_time_ns;
        counts.last_time_ns = out.received.host_time_ns;
        ++counts.frames;
        return true;
      }
    }
    if (!finished) {
      finished = true;
      const std::int64_t end_ns = counts.frames > 0
                                      ? counts.last_time_ns - start_time_ns
                                      : static_cast<std::int64_t>(std::llround(scenario.duration_s * 1e9));
      expected.finish(end_ns);
    }
    return false;
  }
};

Simulation::Simulation(const Scenario& scenario, std::uint64_t seed)
    : state_(std::make_unique<State>(scenario, seed)) {}
Simulation::~Simulation() = default;

bool Simulation::next(SimulatedFrame& out) { return state_->next(out); }
const Scenario& Simulation::scenario() const { return state_->scenario; }
std::uint64_t Simulation::seed() const { return state_->seed; }
std::int64_t Simulation::start_time_ns() const { return state_->start_time_ns; }
const std::vector<NodeParameters>& Simulation::nodes() const { return state_->nodes; }
const NodeCounts& Simulation::node_counts(int node_index) const {
  static const NodeCounts kNone{};
  if (!state_->started) return kNone;
  return state_->streams[static_cast<std::size_t>(node_index)].counts();
}
const SimulationCounts& Simulation::counts() const { return state_->counts; }
const ExpectedHealth& Simulation::expected() const { return state_->expected; }
const std::vector<TimedBusEvent>& Simulation::bus_events() const { return state_->events; }
bool Simulation::finished() const { return state_->finished; }

SimulationCounts run_to_end(Simulation& simulation) {
  SimulatedFrame f;
  while (simulation.next(f)) {
  }
  return simulation.counts();
}

}  // namespace rimu::sim
