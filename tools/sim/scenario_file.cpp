#include "tools/sim/scenario_file.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "fdi/configuration_error.hpp"
#include "fdi/geometry.hpp"
#include "tools/sim/toml_section.hpp"
#include "tools/sim/trajectory_csv.hpp"
#include "tools/sim/trajectory_shaping.hpp"

namespace rimu::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNodeClockModulus_us = 16'777'216.0;  // protocol.md: 24-bit timestamp
constexpr double kMaxDrift_ppm = 1000.0;               // ten times the datasheet: stress tests
constexpr double kMaxLatency_ms = 10'000.0;
constexpr double kMaxBackground_hz = 100'000.0;  // far above a 1 Mbit/s bus's ~8000 frames/s
constexpr std::size_t kMaxInterfaceLength = 15;  // IFNAMSIZ - 1

NumberRange closed(double lo, double hi) { return {lo, hi, true, true}; }
NumberRange open_low(double lo, double hi) { return {lo, hi, false, true}; }
NumberRange half_open(double lo, double hi) { return {lo, hi, true, false}; }

int read_node(const TomlSection& s, int node_count) {
  if (!s.has("node")) s.fail("node", "is required");
  const std::optional<std::int64_t> n =
      s.optional_integer("node", std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max());
  if (*n < 1 || *n > node_count) {
    s.fail("node", "node " + std::to_string(*n) + " does not exist: the scenario has nodes 1.." +
                       std::to_string(node_count) + " (node_count = " + std::to_string(node_count) + ")");
  }
  return static_cast<int>(*n);
}

struct Reader {
  const std::string& file;
  const ScenarioOverrides& overrides;
  Scenario sc;

  void read_scenario_table(const TomlSection& root) {
    const std::optional<TomlSection> t = root.subtable("scenario");
    if (!t) throw ScenarioError(file, 0, "[scenario]", "the table is required (it holds duration_s)");
    t->allow_only({"name", "description", "seed", "duration_s", "rate_hz", "start_time_s", "interface", "can_id_base",
                   "node_count", "cone_half_angle_deg", "axes"});
    sc.name = t->optional_string("name").value_or(std::filesystem::path(file).stem().string());
    sc.description = t->optional_string("description").value_or("");
    if (const auto seed = t->optional_integer("seed", 0, std::numeric_limits<std::int64_t>::max())) {
      sc.seed = static_cast<std::uint64_t>(*seed);
    }
    if (overrides.duration_s) {
      sc.duration_s = *overrides.duration_s;
    } else {
      sc.duration_s = t->required_number("duration_s", open_low(0.0, kMaxDuration_s));
    }
    sc.rate_hz = overrides.rate_hz ? *overrides.rate_hz
                                   : t->number("rate_hz", kDefaultRate_hz, closed(kMinRate_hz, kMaxRate_hz));
    sc.start_time_s = t->number("start_time_s", kDefaultStartTime_s, closed(0.0, 4.0e9));
    sc.interface = t->optional_string("interface").value_or("can0");
    if (sc.interface.empty() || sc.interface.size() > kMaxInterfaceLength ||
        sc.interface.find_first_of(" \t\r\n") != std::string::npos) {
      t->fail("interface", "'" + sc.interface + "' is not an interface name (1 to 15 characters, no white space)");
    }
    sc.node_count = static_cast<int>(
        t->optional_integer("node_count", fdi::kMinSensors, fdi::kMaxSensors).value_or(kDefaultNodeCount));
    const std::int64_t max_base = 0x7FF - sc.node_count;
    sc.can_id_base =
        static_cast<std::uint32_t>(t->optional_integer("can_id_base", 0, max_base).value_or(kDefaultCanIdBase));

    const toml::array* axes = t->array("axes");
    if (axes != nullptr && t->has("cone_half_angle_deg")) {
      t->fail("cone_half_angle_deg", "give either axes or cone_half_angle_deg, not both");
    }
    try {
      if (axes != nullptr) {
        if (static_cast<int>(axes->size()) != sc.node_count) {
          t->fail("axes", std::to_string(axes->size()) + " axes for " + std::to_string(sc.node_count) + " nodes");
        }
        std::vector<std::array<double, 3>> raw;
        int k = 0;
        for (const toml::node& row : *axes) {
          ++k;
          const toml::array* a = row.as_array();
          if (a == nullptr || a->size() != 3)
            t->fail("axes", "axis of node " + std::to_string(k) + " is not [x, y, z]");
          std::array<double, 3> axis{};
          for (std::size_t c = 0; c < 3; ++c) {
            const toml::node& v = *a->get(c);
            if (!v.is_number()) t->fail("axes", "axis of node " + std::to_string(k) + " has a non-number");
            axis[c] = v.is_integer() ? static_cast<double>(v.as_integer()->get()) : v.as_floating_point()->get();
          }
          raw.push_back(axis);
        }
        const fdi::Geometry g = fdi::Geometry::from_axes(raw);
        for (int i = 0; i < sc.node_count; ++i) sc.axes.push_back({g.axes()(i, 0), g.axes()(i, 1), g.axes()(i, 2)});
      } else {
        const double half_angle =
            t->number("cone_half_angle_deg", fdi::Geometry::kPaperConeHalfAngleDeg, {0.0, 180.0, false, false});
        const fdi::Geometry g = fdi::Geometry::cone(sc.node_count, half_angle);
        for (int i = 0; i < sc.node_count; ++i) sc.axes.push_back({g.axes()(i, 0), g.axes()(i, 1), g.axes()(i, 2)});
      }
    } catch (const fdi::ConfigurationError& e) {
      t->fail(axes != nullptr ? "axes" : "cone_half_angle_deg", e.what());
    }
    sc.clocks.assign(static_cast<std::size_t>(sc.node_count), NodeClockSpec{});
    sc.sensors.assign(static_cast<std::size_t>(sc.node_count), SensorSpec{});
  }

  void read_clocks(const TomlSection& root) {
    const std::optional<TomlSection> t = root.subtable("clocks");
    if (!t) return;
    t->allow_only({"drift_limit_ppm", "node"});
    sc.drift_limit_ppm = t->number("drift_limit_ppm", kDefaultDriftLimit_ppm, closed(0.0, kMaxDrift_ppm));
    const double period_us = 1e6 / sc.rate_hz;
    std::vector<bool> seen(static_cast<std::size_t>(sc.node_count), false);
    for (const TomlSection& n : t->table_array("node", "clocks.node")) {
      n.allow_only({"node", "offset_us", "drift_ppm", "phase_us", "counter_start", "reboot_at_s", "reboot_gap_s",
                    "reboot_counter", "reboot_clock_us"});
      const int node = read_node(n, sc.node_count);
      if (seen[static_cast<std::size_t>(node - 1)])
        n.fail("node", "node " + std::to_string(node) + " has a [[clocks.node]] already");
      seen[static_cast<std::size_t>(node - 1)] = true;
      NodeClockSpec& c = sc.clocks[static_cast<std::size_t>(node - 1)];
      c.offset_us = n.optional_number("offset_us", half_open(0.0, kNodeClockModulus_us));
      c.drift_ppm = n.optional_number("drift_ppm", closed(-kMaxDrift_ppm, kMaxDrift_ppm));
      c.phase_us = n.optional_number("phase_us", half_open(0.0, period_us));
      if (const auto cs = n.optional_integer("counter_start", 0, 15)) c.counter_start = static_cast<int>(*cs);
      c.reboot_at_s = n.optional_number("reboot_at_s", {0.0, sc.duration_s, false, false});
      c.reboot_gap_s = n.number("reboot_gap_s", kDefaultRebootGap_s, closed(0.0, sc.duration_s));
      c.reboot_clock_us = n.optional_number("reboot_clock_us", half_open(0.0, kNodeClockModulus_us));
      if (const auto rc = n.optional_string("reboot_counter")) {
        if (*rc == "continues") {
          c.reboot_counter = CounterAfterReboot::continues;
        } else if (*rc == "restarts") {
          c.reboot_counter = CounterAfterReboot::restarts;
        } else {
          n.fail("reboot_counter", "'" + *rc + "' is neither \"continues\" nor \"restarts\"");
        }
      }
      if (!c.reboot_at_s) {
        for (const char* key : {"reboot_gap_s", "reboot_counter", "reboot_clock_us"}) {
          if (n.has(key)) n.fail(key, "only means something with reboot_at_s");
        }
      }
    }
  }

  void read_sensor_keys(const TomlSection& t, SensorSpec& s) {
    s.sigma_mps2 = t.number("sigma_mps2", s.sigma_mps2, open_low(0.0, 100.0));
    s.bias_mps2 = t.number("bias_mps2", s.bias_mps2, closed(-100.0, 100.0));
    s.bias_walk_mps2_per_sqrt_s = t.number("bias_walk_mps2_per_sqrt_s", s.bias_walk_mps2_per_sqrt_s, closed(0.0, 10.0));
    s.range_mps2 = t.number("range_mps2", s.range_mps2, open_low(0.0, kMaxRange_mps2));
  }

  void read_sensors(const TomlSection& root) {
    const std::optional<TomlSection> t = root.subtable("sensors");
    if (!t) return;
    t->allow_only({"sigma_mps2", "bias_mps2", "bias_walk_mps2_per_sqrt_s", "range_mps2", "bandwidth_hz", "node"});
    // One output filter for all nodes: the filter is linear, so it is applied to the specific
    // force once instead of to each node's projection of it.
    sc.motion.output_bandwidth_hz = t->optional_number("bandwidth_hz", {0.0, kMaxOutputBandwidth_hz, false, true});
    SensorSpec all;
    read_sensor_keys(*t, all);
    sc.sensors.assign(static_cast<std::size_t>(sc.node_count), all);
    std::vector<bool> seen(static_cast<std::size_t>(sc.node_count), false);
    for (const TomlSection& n : t->table_array("node", "sensors.node")) {
      n.allow_only({"node", "sigma_mps2", "bias_mps2", "bias_walk_mps2_per_sqrt_s", "range_mps2"});
      const int node = read_node(n, sc.node_count);
      if (seen[static_cast<std::size_t>(node - 1)])
        n.fail("node", "node " + std::to_string(node) + " has a [[sensors.node]] already");
      seen[static_cast<std::size_t>(node - 1)] = true;
      read_sensor_keys(n, sc.sensors[static_cast<std::size_t>(node - 1)]);
    }
  }

  void read_bus(const TomlSection& root) {
    const std::optional<TomlSection> t = root.subtable("bus");
    if (!t) return;
    t->allow_only(
        {"latency_min_ms", "latency_max_ms", "tail_probability", "tail_max_ms", "drop_rate", "event", "background"});
    LatencySpec& l = sc.bus.latency;
    l.min_ms = t->number("latency_min_ms", l.min_ms, closed(0.0, kMaxLatency_ms));
    l.max_ms = t->number("latency_max_ms", std::max(l.max_ms, l.min_ms), closed(0.0, kMaxLatency_ms));
    if (l.max_ms < l.min_ms) {
      t->fail("latency_max_ms",
              format_number(l.max_ms) + " ms is below latency_min_ms (" + format_number(l.min_ms) + " ms)");
    }
    l.tail_probability = t->number("tail_probability", 0.0, closed(0.0, 1.0));
    l.tail_max_ms = t->number("tail_max_ms", std::max(kDefaultTailMax_ms, l.max_ms), closed(0.0, kMaxLatency_ms));
    if (l.tail_max_ms < l.max_ms) {
      t->fail("tail_max_ms",
              format_number(l.tail_max_ms) + " ms is below latency_max_ms (" + format_number(l.max_ms) + " ms)");
    }
    sc.bus.drop_rate = t->number("drop_rate", 0.0, half_open(0.0, 1.0));

    for (const TomlSection& e : t->table_array("event", "bus.event")) {
      e.allow_only({"at_s", "kind", "off_for_s"});
      BusEventSpec ev;
      ev.at_s = e.required_number("at_s", half_open(0.0, kInf));
      if (ev.at_s >= sc.duration_s) {
        e.fail("at_s", "the event at " + format_number(ev.at_s) + " s is after the end of the scenario (" +
                           format_number(sc.duration_s) + " s)");
      }
      const std::string kind = e.required_string("kind");
      if (!parse_bus_event_kind(kind, ev.kind)) {
        e.fail("kind", "'" + kind +
                           "' is not a bus event (error_warning, error_passive, error_active, bus_off, "
                           "restarted, rx_overflow, bus_error)");
      }
      if (e.has("off_for_s") && ev.kind != BusEventKind::bus_off) e.fail("off_for_s", "only bus_off events last");
      ev.off_for_s = e.optional_number("off_for_s", open_low(0.0, kMaxDuration_s));
      sc.bus.events.push_back(ev);
    }
    if (const std::optional<TomlSection> b = t->subtable("background")) {
      b->allow_only({"standard_hz", "extended_hz", "remote_hz", "fd_hz", "wrong_length_hz"});
      BackgroundTrafficSpec& g = sc.bus.background;
      g.standard_hz = b->number("standard_hz", 0.0, closed(0.0, kMaxBackground_hz));
      g.extended_hz = b->number("extended_hz", 0.0, closed(0.0, kMaxBackground_hz));
      g.remote_hz = b->number("remote_hz", 0.0, closed(0.0, kMaxBackground_hz));
      g.fd_hz = b->number("fd_hz", 0.0, closed(0.0, kMaxBackground_hz));
      g.wrong_length_hz = b->number("wrong_length_hz", 0.0, closed(0.0, kMaxBackground_hz));
    }
  }

  void read_motion(const TomlSection& root) {
    const std::optional<TomlSection> t = root.subtable("motion");
    if (!t) {
      refuse_output_filter_without_trajectory(root);
      return;
    }
    t->allow_only({"kind", "roll_deg", "pitch_deg", "yaw_deg", "gravity_mps2", "sinusoid", "trajectory_csv",
                   "real_data_csv", "trajectory_axes", "loop", "loop_gap_s"});
    MotionSpec& m = sc.motion;
    const std::string kind = t->optional_string("kind").value_or("static");
    if (kind == "static") {
      m.kind = MotionKind::static_attitude;
    } else if (kind == "sinusoids") {
      m.kind = MotionKind::sinusoids;
    } else if (kind == "trajectory") {
      m.kind = MotionKind::trajectory;
    } else {
      t->fail("kind", "'" + kind + "' is not a motion (static, sinusoids, trajectory)");
    }
    m.roll_deg = t->number("roll_deg", 0.0, closed(-360.0, 360.0));
    m.pitch_deg = t->number("pitch_deg", 0.0, closed(-360.0, 360.0));
    m.yaw_deg = t->number("yaw_deg", 0.0, closed(-360.0, 360.0));
    m.gravity_mps2 = t->number("gravity_mps2", kStandardGravity_mps2, closed(0.0, 100.0));

    const std::vector<TomlSection> sines = t->table_array("sinusoid", "motion.sinusoid");
    if (!sines.empty() && m.kind != MotionKind::sinusoids) {
      t->fail("sinusoid", "[[motion.sinusoid]] needs kind = \"sinusoids\"");
    }
    if (sines.empty() && m.kind == MotionKind::sinusoids) {
      t->fail("kind", "\"sinusoids\" needs at least one [[motion.sinusoid]]");
    }
    for (const TomlSection& s : sines) {
      s.allow_only({"axis", "amplitude_mps2", "frequency_hz", "phase_deg"});
      Sinusoid sine;
      const std::string axis = s.required_string("axis");
      if (axis == "x") {
        sine.axis = 0;
      } else if (axis == "y") {
        sine.axis = 1;
      } else if (axis == "z") {
        sine.axis = 2;
      } else {
        s.fail("axis", "'" + axis + "' is not a body axis (x, y, z)");
      }
      sine.amplitude_mps2 = s.required_number("amplitude_mps2", closed(0.0, kMaxRange_mps2));
      // Above half the sample rate the nodes would alias it into something else.
      sine.frequency_hz = s.required_number("frequency_hz", {0.0, sc.rate_hz / 2.0, false, false});
      sine.phase_deg = s.number("phase_deg", 0.0, closed(-360.0, 360.0));
      m.sinusoids.push_back(sine);
    }

    const std::optional<std::string> csv = t->optional_string("trajectory_csv");
    const std::optional<std::string> real = t->optional_string("real_data_csv");
    const char* csv_key = real ? "real_data_csv" : "trajectory_csv";
    if (csv && real) t->fail("real_data_csv", "give either trajectory_csv or real_data_csv, not both");
    if ((csv || real) && m.kind != MotionKind::trajectory) t->fail(csv_key, "needs kind = \"trajectory\"");
    if (!csv && !real && m.kind == MotionKind::trajectory)
      t->fail("kind", "\"trajectory\" needs trajectory_csv or real_data_csv");
    if (m.kind != MotionKind::trajectory) {
      for (const char* key : {"trajectory_axes", "loop", "loop_gap_s"}) {
        if (t->has(key)) t->fail(key, "needs kind = \"trajectory\"");
      }
      refuse_output_filter_without_trajectory(root);
      return;
    }
    std::filesystem::path p(real ? *real : *csv);
    if (real && p.is_relative()) {
      if (!overrides.real_data_dir || overrides.real_data_dir->empty()) {
        t->fail("real_data_csv", "'" + *real +
                                     "' is in the real-data folder: set RIMU_REAL_DATA_DIR to it "
                                     "(shared/real-data beside the repository)");
      }
      p = std::filesystem::path(*overrides.real_data_dir) / p;
    } else if (p.is_relative()) {
      p = std::filesystem::path(file).parent_path() / p;
    }
    m.trajectory_path = p.lexically_normal().string();
    try {
      m.trajectory = read_trajectory_csv(m.trajectory_path);
    } catch (const ScenarioUnreadable& e) {
      if (!real) throw;
      throw ScenarioUnreadable(std::string(e.what()) +
                               " (real_data_csv, under RIMU_REAL_DATA_DIR=" + *overrides.real_data_dir + ")");
    }
    read_trajectory_axes(*t, m);
    map_trajectory_axes(m.trajectory, m.trajectory_axes);
    const TrajectoryPoint& first = m.trajectory.front();
    const TrajectoryPoint& last = m.trajectory.back();
    for (const TrajectoryPoint& pt : m.trajectory) {
      for (const double f : pt.specific_force_mps2) {
        if (std::abs(f) > kMaxRange_mps2) {
          t->fail(csv_key, m.trajectory_path + ": specific force " + format_number(f) + " m/s^2 at " +
                               format_number(pt.time_s) + " s is beyond what a node can report");
        }
      }
    }
    const std::optional<std::string> loop = t->optional_string("loop");
    if (loop && *loop != "seamless" && *loop != "gap")
      t->fail("loop", "'" + *loop + "' is neither \"seamless\" nor \"gap\"");
    if (t->has("loop_gap_s") && (!loop || *loop != "gap")) t->fail("loop_gap_s", "needs loop = \"gap\"");
    if (loop && *loop == "gap" && !t->has("loop_gap_s")) t->fail("loop", "\"gap\" needs loop_gap_s");
    if (first.time_s > 0.0 || (!loop && last.time_s < sc.duration_s)) {
      t->fail(csv_key, m.trajectory_path + " covers " + format_number(first.time_s) + " to " +
                           format_number(last.time_s) + " s; the scenario needs 0 to " + format_number(sc.duration_s) +
                           " s (or a loop)");
    }
    if (loop) {
      // Seamless: the first row follows the last after the recording's own last row spacing.
      const double gap = *loop == "gap" ? t->required_number("loop_gap_s", open_low(0.0, 3600.0))
                                        : last.time_s - m.trajectory[m.trajectory.size() - 2].time_s;
      m.loop_period_s = close_trajectory_loop(m.trajectory, gap);
    }
    if (m.output_bandwidth_hz) {
      m.trajectory = output_filtered_trajectory(m.trajectory, *m.output_bandwidth_hz, m.loop_period_s > 0.0);
      m.interpolation = TrajectoryInterpolation::cubic;
    }
  }

  void refuse_output_filter_without_trajectory(const TomlSection& root) const {
    if (!sc.motion.output_bandwidth_hz) return;
    root.subtable("sensors")->fail("bandwidth_hz",
                                   "the output filter is simulated for [motion] kind = "
                                   "\"trajectory\" only");
  }

  // trajectory_axes = ["y", "z", "x"]: body x, y, z from these CSV columns; a leading '-'
  // flips a column. Only a proper rotation is allowed (a mirror would swap the cone's handedness).
  void read_trajectory_axes(const TomlSection& t, MotionSpec& m) {
    const toml::array* axes = t.array("trajectory_axes");
    if (axes == nullptr) return;
    const auto bad = [&t] {
      t.fail("trajectory_axes",
             "is three of \"x\", \"y\", \"z\" (each once, '-' in front to flip), e.g. "
             "[\"y\", \"z\", \"x\"] for a sensor whose x points up");
    };
    if (axes->size() != 3) bad();
    std::array<bool, 3> used{};
    double det_sign = 1.0;
    for (std::size_t i = 0; i < 3; ++i) {
      const std::optional<std::string> name = axes->get(i)->value<std::string>();
      if (!name) bad();
      std::string_view v(*name);
      double sign = 1.0;
      if (!v.empty() && (v.front() == '-' || v.front() == '+')) {
        sign = v.front() == '-' ? -1.0 : 1.0;
        v.remove_prefix(1);
      }
      if (v != "x" && v != "y" && v != "z") bad();
      const int column = v.front() - 'x';
      if (used[static_cast<std::size_t>(column)]) bad();
      used[static_cast<std::size_t>(column)] = true;
      m.trajectory_axes[i] = {column, sign};
      det_sign *= sign;
    }
    // The permutation's parity: (x y z), (y z x), (z x y) are even.
    const int c0 = m.trajectory_axes[0].column;
    const int c1 = m.trajectory_axes[1].column;
    const bool even = (c1 - c0 + 3) % 3 == 1;
    if ((even ? 1.0 : -1.0) * det_sign < 0.0) {
      t.fail("trajectory_axes", "is a mirror image, not a rotation: flip one more axis or swap two");
    }
  }

  void read_faults(const TomlSection& root) {
    for (const TomlSection& f : root.table_array("fault", "fault")) {
      FaultSpec fault;
      fault.source_line = f.line();
      const std::string kind = f.required_string("kind");
      if (!parse_fault_kind(kind, fault.kind)) {
        f.fail("kind", "'" + kind +
                           "' is not a fault (bias, ramp, stuck, noise, intermittent, dropout, self_test, "
                           "over_temperature, no_measurement)");
      }
      switch (fault.kind) {
        case FaultKind::bias: f.allow_only({"node", "kind", "onset_s", "end_s", "magnitude_mps2"}); break;
        case FaultKind::ramp: f.allow_only({"node", "kind", "onset_s", "end_s", "rate_mps2_per_s"}); break;
        case FaultKind::noise: f.allow_only({"node", "kind", "onset_s", "end_s", "noise_factor"}); break;
        case FaultKind::intermittent:
          f.allow_only({"node", "kind", "onset_s", "end_s", "magnitude_mps2", "on_s", "off_s"});
          break;
        default: f.allow_only({"node", "kind", "onset_s", "end_s"}); break;
      }
      fault.node = read_node(f, sc.node_count);
      fault.onset_s = f.required_number("onset_s", half_open(0.0, kInf));
      if (fault.onset_s >= sc.duration_s) {
        f.fail("onset_s", "onset " + format_number(fault.onset_s) + " s is not before the end of the scenario (" +
                              format_number(sc.duration_s) + " s" +
                              (overrides.duration_s ? ", from --duration-s" : "") + ")");
      }
      fault.end_s = f.optional_number("end_s", open_low(0.0, kInf));
      if (fault.end_s && *fault.end_s <= fault.onset_s) {
        f.fail("end_s", "end " + format_number(*fault.end_s) + " s is not after the onset (" +
                            format_number(fault.onset_s) + " s)");
      }
      if (fault.end_s && *fault.end_s > sc.duration_s) {
        f.fail("end_s", "end " + format_number(*fault.end_s) + " s is after the end of the scenario (" +
                            format_number(sc.duration_s) + " s); leave end_s out for a fault that lasts");
      }
      const NumberRange any_signed = closed(-kMaxRange_mps2, kMaxRange_mps2);
      switch (fault.kind) {
        case FaultKind::bias:
        case FaultKind::intermittent:
          fault.magnitude_mps2 = f.required_number("magnitude_mps2", any_signed);
          if (fault.magnitude_mps2 == 0.0) f.fail("magnitude_mps2", "a fault of 0 m/s^2 is no fault");
          break;
        case FaultKind::ramp:
          fault.rate_mps2_per_s = f.required_number("rate_mps2_per_s", closed(-1000.0, 1000.0));
          if (fault.rate_mps2_per_s == 0.0) f.fail("rate_mps2_per_s", "a ramp of 0 m/s^2 per s is no fault");
          break;
        case FaultKind::noise: fault.noise_factor = f.required_number("noise_factor", open_low(0.0, 1e4)); break;
        default: break;
      }
      if (fault.kind == FaultKind::intermittent) {
        fault.on_s = f.required_number("on_s", open_low(0.0, kMaxDuration_s));
        fault.off_s = f.required_number("off_s", open_low(0.0, kMaxDuration_s));
      }
      sc.faults.push_back(fault);
    }
  }

  void read_truth(const TomlSection& root) {
    const std::optional<TomlSection> t = root.subtable("truth");
    if (!t) return;
    t->allow_only({"detectable_sigmas", "marginal_sigmas", "min_detect_s", "flat_line_epochs", "stale_after_s"});
    TruthCriteria& c = sc.truth;
    c.detectable_sigmas = t->number("detectable_sigmas", c.detectable_sigmas, open_low(0.0, 1000.0));
    c.marginal_sigmas =
        t->number("marginal_sigmas", std::min(c.marginal_sigmas, c.detectable_sigmas), open_low(0.0, 1000.0));
    if (c.marginal_sigmas > c.detectable_sigmas) {
      t->fail("marginal_sigmas", "is above detectable_sigmas (" + format_number(c.detectable_sigmas) + ")");
    }
    c.min_detect_s = t->number("min_detect_s", c.min_detect_s, open_low(0.0, kMaxDuration_s));
    c.flat_line_epochs =
        static_cast<int>(t->optional_integer("flat_line_epochs", 2, 1'000'000).value_or(c.flat_line_epochs));
    c.stale_after_s = t->number("stale_after_s", c.stale_after_s, open_low(0.0, kMaxDuration_s));
  }

  void read_expected(const TomlSection& root) {
    const std::optional<TomlSection> t = root.subtable("expected");
    if (!t) return;
    t->allow_only({"states"});
    const toml::array* states = t->array("states");
    if (states == nullptr) t->fail("states", "is required");
    if (static_cast<int>(states->size()) != sc.node_count) {
      t->fail("states", std::to_string(states->size()) + " states for " + std::to_string(sc.node_count) + " nodes");
    }
    for (const toml::node& s : *states) {
      const std::optional<std::string> name = s.value<std::string>();
      bool known = false;
      for (const std::string_view n : kExpectedStateNames) known = known || (name && *name == n);
      if (!known) t->fail("states", "each state is one of \"ok\", \"faulty\", \"stale\", \"invalid\"");
      sc.declared_states.push_back(*name);
    }
  }
};

}  // namespace

Scenario parse_scenario(const std::string& text, const std::string& path, const ScenarioOverrides& overrides) {
  toml::table doc;
  try {
    doc = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw ScenarioError(path, static_cast<int>(e.source().begin.line), "",
                        "TOML syntax: " + std::string(e.description()));
  }
  const TomlSection root(doc, "", &path);
  root.allow_only({"scenario", "clocks", "sensors", "bus", "motion", "fault", "truth", "expected"});
  Reader r{path, overrides, {}};
  r.sc.source_path = path;
  r.read_scenario_table(root);
  r.read_clocks(root);
  r.read_sensors(root);
  r.read_bus(root);
  r.read_motion(root);
  r.read_faults(root);
  r.read_truth(root);
  r.read_expected(root);
  return std::move(r.sc);
}

Scenario load_scenario(const std::string& path, const ScenarioOverrides& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioUnreadable(path + ": cannot open the scenario file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ScenarioUnreadable(path + ": read error");
  return parse_scenario(text.str(), path, overrides);
}

}  // namespace rimu::sim
