#pragma once
// Turns a fuzzer's bytes into what a bus does to rimud: rounds of samples from every node
// (values consistent with the cone, with noise and a fault when asked), late, lost,
// duplicated and arbitrary frames, error frames, node reboots, clock drift far past the
// protocol's 100 ppm, and host clock jumps back and forward. Host times stay within what
// rimud's inputs can produce: [0, the largest time a candump log can hold].

#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "drivers/can_frame.hpp"
#include "drivers/transport/node_id_map.hpp"
#include "fdi/geometry.hpp"
#include "tests/fuzz/fuzz_input.hpp"

namespace rimu::fuzz {

// The candump reader's upper bound ((INT64_MAX / 1e9 - 1) s, plus 999999999 ns).
inline constexpr std::int64_t kMaxHostTime_ns = (INT64_MAX / 1'000'000'000 - 1) * 1'000'000'000 + 999'999'999;
inline constexpr std::int64_t kStartHostTime_ns = 1'700'000'000'000'000'000;

struct ScriptEvent {
  enum class Kind : std::uint8_t {
    frame,  // deliver `frame`, then poll at its receive time
    poll,   // a deadline timer: poll at time_ns with no frame
    reset,  // clear the latched fault of `sensor` (0-based), as ?RESET does
  };
  Kind kind = Kind::frame;
  drivers::ReceivedFrame frame;
  std::int64_t time_ns = 0;
  int sensor = 0;
};

class FrameScript {
 public:
  static constexpr std::size_t kMaxFrames = 6000;   // per input, to keep an execution short
  static constexpr std::size_t kRecentFrames = 16;  // what a duplicate burst can repeat

  // source_of_node[k - 1]: the index of the source that carries node k; source_count sources.
  FrameScript(FuzzInput& in, const fdi::Geometry& geometry, const drivers::NodeIdMap& map, double sample_rate_hz,
              std::vector<std::uint16_t> source_of_node, int source_count);

  // The events of the next operation, appended to `out`; false when the input is used up.
  bool next(std::vector<ScriptEvent>& out);

 private:
  struct Node {
    double clock_us = 0.0;  // the node's own time, unwrapped; sent modulo 2^24
    double rate = 1.0;      // node seconds per host second (1 + drift)
    std::uint8_t counter = 0;
    double stuck_value = 0.0;
  };

  void rounds(std::vector<ScriptEvent>& out);
  void single_sample(std::vector<ScriptEvent>& out);
  void raw_frame(std::vector<ScriptEvent>& out);
  void error_frame(std::vector<ScriptEvent>& out);
  void host_jump();
  void node_change();
  void duplicate(std::vector<ScriptEvent>& out);
  void emit(std::vector<ScriptEvent>& out, const drivers::CanFrame& frame, std::int64_t host_ns,
            std::optional<std::uint16_t> source = std::nullopt);
  drivers::CanFrame sample_frame(int node, std::int32_t raw, std::uint8_t flags);
  std::uint16_t source_of(int node) const;
  void advance_host(std::int64_t delta_ns);

  FuzzInput& in_;
  const fdi::Geometry& geometry_;
  const drivers::NodeIdMap& map_;
  double period_us_;
  std::vector<std::uint16_t> source_of_node_;
  int source_count_;
  std::int64_t now_ns_ = kStartHostTime_ns;
  std::array<double, 3> force_mps2_{0.0, 0.0, -9.80665};
  std::vector<Node> nodes_;
  std::deque<drivers::ReceivedFrame> recent_;  // for duplicates
  std::size_t frames_ = 0;
};

}  // namespace rimu::fuzz
