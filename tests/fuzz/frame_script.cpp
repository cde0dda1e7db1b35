#include "tests/fuzz/frame_script.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "drivers/transport/bus_state.hpp"
#include "drivers/transport/sample_codec.hpp"

namespace rimu::fuzz {
namespace {

constexpr double kNoiseSigma_mps2 = 0.01;  // the seed paper's sensor noise

// A small deterministic generator for the noise of a round: the fuzzer picks the seed, so
// it controls the values without spending bytes on every one of them.
class Noise {
 public:
  explicit Noise(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31U);
  }
  double uniform() { return static_cast<double>(next() >> 11U) * 0x1.0p-53; }
  // Irwin-Hall with four terms: close enough to a unit normal for a noise floor.
  double normal() { return (uniform() + uniform() + uniform() + uniform() - 2.0) * std::sqrt(3.0); }

 private:
  std::uint64_t state_;
};

std::int32_t to_raw(double value_mps2) {
  const double scaled = std::round(value_mps2 / drivers::kSampleLsb_mps2);
  // What a node does with a value it cannot send: clamp (and it would set saturated).
  if (!(scaled > static_cast<double>(INT32_MIN + 1))) return INT32_MIN + 1;
  if (scaled > static_cast<double>(INT32_MAX)) return INT32_MAX;
  return static_cast<std::int32_t>(scaled);
}

}  // namespace

FrameScript::FrameScript(FuzzInput& in, const fdi::Geometry& geometry, const drivers::NodeIdMap& map,
                         double sample_rate_hz, std::vector<std::uint16_t> source_of_node, int source_count)
    : in_(in),
      geometry_(geometry),
      map_(map),
      period_us_(1e6 / sample_rate_hz),
      source_of_node_(std::move(source_of_node)),
      source_count_(source_count),
      nodes_(static_cast<std::size_t>(map.node_count())) {
  for (Node& n : nodes_) n.clock_us = static_cast<double>(in_.take<std::uint32_t>() & 0xFFFFFFU);
}

std::uint16_t FrameScript::source_of(int node) const { return source_of_node_[static_cast<std::size_t>(node - 1)]; }

void FrameScript::advance_host(std::int64_t delta_ns) {
  // Saturating, within [0, kMaxHostTime_ns]: the range a receive timestamp can have.
  if (delta_ns > 0 && now_ns_ > kMaxHostTime_ns - delta_ns) {
    now_ns_ = kMaxHostTime_ns;
  } else if (delta_ns < 0 && now_ns_ < -delta_ns) {
    now_ns_ = 0;
  } else {
    now_ns_ += delta_ns;
  }
}

void FrameScript::emit(std::vector<ScriptEvent>& out, const drivers::CanFrame& frame, std::int64_t host_ns,
                       std::optional<std::uint16_t> source) {
  ScriptEvent e;
  e.kind = ScriptEvent::Kind::frame;
  e.frame.frame = frame;
  e.frame.host_time_ns = std::clamp<std::int64_t>(host_ns, 0, kMaxHostTime_ns);
  if (source) {
    e.frame.source = *source;
  } else if (const auto node = map_.node_of(frame.id); node && !frame.extended && !frame.error) {
    e.frame.source = source_of(*node);  // sample frames travel on their node's source
  }
  out.push_back(e);
  recent_.push_back(e.frame);
  if (recent_.size() > kRecentFrames) recent_.pop_front();
  ++frames_;
}

drivers::CanFrame FrameScript::sample_frame(int node, std::int32_t raw, std::uint8_t flags) {
  Node& n = nodes_[static_cast<std::size_t>(node - 1)];
  const auto node_time = static_cast<std::uint32_t>(static_cast<std::uint64_t>(std::llround(n.clock_us)) & 0xFFFFFFU);
  drivers::CanFrame f;
  f.id = map_.id_of(node);
  f.length = drivers::kSampleLength;
  const auto bits = static_cast<std::uint32_t>(raw);
  f.data[0] = static_cast<std::uint8_t>(bits);
  f.data[1] = static_cast<std::uint8_t>(bits >> 8U);
  f.data[2] = static_cast<std::uint8_t>(bits >> 16U);
  f.data[3] = static_cast<std::uint8_t>(bits >> 24U);
  f.data[4] = static_cast<std::uint8_t>(node_time);
  f.data[5] = static_cast<std::uint8_t>(node_time >> 8U);
  f.data[6] = static_cast<std::uint8_t>(node_time >> 16U);
  f.data[7] = static_cast<std::uint8_t>((n.counter & 0x0FU) | (flags & 0xF0U));
  return f;
}

bool FrameScript::next(std::vector<ScriptEvent>& out) {
  if (in_.empty() || frames_ >= kMaxFrames) return false;
  switch (in_.take<std::uint8_t>() % 12) {
    case 0:
    case 1:
    case 2:
    case 3: rounds(out); break;
    case 4: single_sample(out); break;
    case 5: raw_frame(out); break;
    case 6: error_frame(out); break;
    case 7: host_jump(); break;
    case 8: node_change(); break;
    case 9: duplicate(out); break;
    case 10: {
      // A deadline timer firing with no frame in between.
      advance_host(in_.in_range<std::int64_t>(0, 2'000'000'000));
      ScriptEvent e;
      e.kind = ScriptEvent::Kind::poll;
      e.time_ns = now_ns_;
      out.push_back(e);
      break;
    }
    case 11: {
      ScriptEvent e;
      e.kind = ScriptEvent::Kind::reset;
      e.sensor = in_.in_range(-1, map_.node_count());
      out.push_back(e);
      break;
    }
  }
  return true;
}

// Every node sends one sample per round; host time moves on by one sample period.
void FrameScript::rounds(std::vector<ScriptEvent>& out) {
  const int count = in_.in_range(1, 64);
  Noise noise(in_.take<std::uint32_t>());
  const int n = map_.node_count();
  const int faulty = in_.in_range(0, n);  // 0: none
  const std::uint8_t fault_kind = in_.take<std::uint8_t>();
  const double fault_mps2 = in_.take<std::int16_t>() * 1e-3;
  const std::uint16_t silent = in_.take<std::uint16_t>();  // nodes that send nothing in these rounds
  const std::uint8_t loss = in_.take<std::uint8_t>();      // per-frame loss probability / 256
  const std::int64_t jitter_ns = in_.in_range<std::int64_t>(0, 8'000'000);
  const int late_node = in_.in_range(0, n);  // 0: none; its frames arrive late_by rounds late
  const int late_by = in_.in_range(1, 8);
  const std::array<double, 3> motion{in_.take<std::int8_t>() * 1e-3, in_.take<std::int8_t>() * 1e-3,
                                     in_.take<std::int8_t>() * 1e-3};

  std::vector<std::pair<int, drivers::CanFrame>> held;  // (round due, frame)
  for (int r = 0; r < count && frames_ < kMaxFrames; ++r) {
    for (std::size_t i = 0; i < 3; ++i) force_mps2_[i] += motion[i];
    for (int k = 1; k <= n; ++k) {
      Node& node = nodes_[static_cast<std::size_t>(k - 1)];
      node.clock_us += period_us_ * node.rate;
      node.counter = static_cast<std::uint8_t>((node.counter + 1) & 0x0F);
      if ((silent >> (k - 1)) & 1U) continue;
      if (noise.uniform() * 256.0 < loss) continue;
      const Eigen::Vector3d axis = geometry_.axis(k - 1);
      double v = axis.x() * force_mps2_[0] + axis.y() * force_mps2_[1] + axis.z() * force_mps2_[2] +
                 kNoiseSigma_mps2 * noise.normal();
      if (k == faulty) {
        switch (fault_kind % 4) {
          case 0: v += fault_mps2; break;                    // bias
          case 1: v += fault_mps2 * (r + 1) / count; break;  // ramp
          case 2:
            if (r == 0) node.stuck_value = v;
            v = node.stuck_value;
            break;                               // stuck
          case 3: v *= 1.0 + fault_mps2; break;  // scale
        }
      }
      const drivers::CanFrame f = sample_frame(k, to_raw(v), 0);
      const std::int64_t host =
          now_ns_ + 100'000 + static_cast<std::int64_t>(noise.uniform() * static_cast<double>(jitter_ns));
      if (k == late_node) {
        held.emplace_back(r + late_by, f);
      } else {
        emit(out, f, host);
      }
    }
    for (auto it = held.begin(); it != held.end();) {
      if (it->first <= r) {
        emit(out, it->second, now_ns_ + 200'000);
        it = held.erase(it);
      } else {
        ++it;
      }
    }
    advance_host(std::llround(period_us_ * 1000.0));
  }
  for (const auto& h : held) emit(out, h.second, now_ns_);
}

// One sample with fields the fuzzer chooses: INT32_MIN, saturation, flags, odd counters and
// node times.
void FrameScript::single_sample(std::vector<ScriptEvent>& out) {
  const int k = in_.in_range(1, map_.node_count());
  Node& node = nodes_[static_cast<std::size_t>(k - 1)];
  const std::uint8_t how = in_.take<std::uint8_t>();
  std::int32_t raw = 0;
  switch (how % 4) {
    case 0: raw = drivers::kNoMeasurementRaw; break;
    case 1: raw = INT32_MAX; break;
    case 2: raw = INT32_MIN + 1; break;
    case 3: raw = in_.take<std::int32_t>(); break;
  }
  if (how & 0x04) node.clock_us += period_us_ * node.rate;
  if (how & 0x08) node.clock_us += in_.take<std::int32_t>();  // a node time jump, either way
  if (how & 0x10) node.counter = static_cast<std::uint8_t>((node.counter + 1) & 0x0F);
  if (how & 0x20) node.counter = in_.take<std::uint8_t>() & 0x0F;
  const std::uint8_t flags = in_.take<std::uint8_t>() & 0xF0;  // saturated, self-test, over-temp, reserved
  const drivers::CanFrame f = sample_frame(k, raw, flags);
  emit(out, f, now_ns_ + in_.in_range<std::int64_t>(0, 20'000'000));
}

void FrameScript::raw_frame(std::vector<ScriptEvent>& out) {
  drivers::CanFrame f;
  const std::uint8_t flags = in_.take<std::uint8_t>();
  f.extended = flags & 1;
  f.remote = flags & 2;
  f.fd = flags & 4;
  if (f.fd) f.fd_flags = static_cast<std::uint8_t>(flags >> 4);
  f.id = (flags & 8) ? map_.id_of(in_.in_range(1, map_.node_count())) : in_.take<std::uint32_t>();
  f.id &= f.extended ? 0x1FFFFFFFU : 0x7FFU;
  f.length = in_.in_range<std::uint8_t>(0, f.fd ? 64 : 8);
  const auto payload = in_.bytes(f.length);
  std::copy(payload.begin(), payload.end(), f.data.begin());
  // Now and then from a source index no source has (the router counts those apart).
  emit(out, f, now_ns_, in_.in_range<std::uint16_t>(0, static_cast<std::uint16_t>(source_count_)));
}

void FrameScript::error_frame(std::vector<ScriptEvent>& out) {
  drivers::CanFrame f;
  f.error = true;
  f.id = in_.take<std::uint16_t>() & 0x3FFU;
  f.length = 8;
  const auto payload = in_.bytes(8);
  std::copy(payload.begin(), payload.end(), f.data.begin());
  emit(out, f, now_ns_, in_.in_range<std::uint16_t>(0, static_cast<std::uint16_t>(source_count_ - 1)));
}

// CLOCK_REALTIME steps: NTP corrections, a wrong RTC at boot, a log spliced from two runs.
void FrameScript::host_jump() {
  const std::uint8_t how = in_.take<std::uint8_t>();
  switch (how % 5) {
    case 0: advance_host(-in_.in_range<std::int64_t>(0, 2'000'000'000)); break;       // back, up to 2 s
    case 1: advance_host(-in_.in_range<std::int64_t>(0, INT64_MAX)); break;           // back, any amount
    case 2: advance_host(in_.in_range<std::int64_t>(0, 100'000'000'000'000)); break;  // forward, up to a day
    case 3: advance_host(in_.in_range<std::int64_t>(0, INT64_MAX)); break;            // forward, any amount
    case 4: now_ns_ = in_.in_range<std::int64_t>(0, kMaxHostTime_ns); break;          // anywhere
  }
}

void FrameScript::node_change() {
  const int k = in_.in_range(1, map_.node_count());
  Node& node = nodes_[static_cast<std::size_t>(k - 1)];
  switch (in_.take<std::uint8_t>() % 3) {
    case 0:  // reboot: the clock and the counter start again
      node.clock_us = in_.in_range(0, 100'000);
      node.counter = 0;
      break;
    case 1:  // drift, up to +/-3.3% (protocol.md allows 100 ppm)
      node.rate = 1.0 + in_.take<std::int16_t>() * 1e-6;
      break;
    case 2:  // the node clock steps
      node.clock_us += in_.take<std::int32_t>();
      if (node.clock_us < 0) node.clock_us += 16777216.0;
      break;
  }
}

void FrameScript::duplicate(std::vector<ScriptEvent>& out) {
  const std::size_t want = in_.in_range<std::size_t>(1, 8);
  const std::size_t have = recent_.size();
  // Oldest first, as a bus that repeats a burst would; copied, since emit() appends to recent_.
  const std::vector<drivers::ReceivedFrame> again(recent_.end() - static_cast<std::ptrdiff_t>(std::min(want, have)),
                                                  recent_.end());
  for (const drivers::ReceivedFrame& r : again) emit(out, r.frame, now_ns_, r.source);
}

}  // namespace rimu::fuzz
