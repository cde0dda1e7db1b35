#pragma once
// Shared by the simulator's tests: scenarios from text, whole runs kept in memory, files.

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tools/sim/scenario_file.hpp"
#include "tools/sim/simulation.hpp"

namespace rimu::sim::testing {

// A scenario from TOML text; `path` only names it (and anchors a trajectory CSV).
inline Scenario scenario_from(const std::string& toml, const std::string& path = "test.toml") {
  return parse_scenario(toml, path);
}

inline std::vector<SimulatedFrame> run_all(Simulation& sim) {
  std::vector<SimulatedFrame> frames;
  SimulatedFrame f;
  while (sim.next(f)) frames.push_back(f);
  return frames;
}

// The sample frames of one node (1-based), in order.
inline std::vector<SimulatedFrame> of_node(const std::vector<SimulatedFrame>& frames, int node) {
  std::vector<SimulatedFrame> out;
  for (const SimulatedFrame& f : frames) {
    if (f.origin == FrameOrigin::sample && f.sample.node == node) out.push_back(f);
  }
  return out;
}

// Samples a node without reboots takes in [0, duration): the k >= 0 with
// (phase + k period) / (1 + drift) < duration, worked out independently of NodeTimebase.
inline std::uint64_t expected_sample_count(const NodeParameters& p, double rate_hz, double duration_s) {
  const double period_us = 1e6 / rate_hz;
  const double limit = (duration_s * 1e6 * (1.0 + p.drift_ppm * 1e-6) - p.phase_us) / period_us;
  return static_cast<std::uint64_t>(std::ceil(limit));
}

inline std::uint64_t expected_frame_count(const Simulation& sim) {
  std::uint64_t n = 0;
  for (const NodeParameters& p : sim.nodes())
    n += expected_sample_count(p, sim.scenario().rate_hz, sim.scenario().duration_s);
  return n;
}

// A file name of this process and this test alone: ctest runs the tests of one binary as
// parallel processes, and other builds may run the same tests at the same time.
inline std::string temp_name(const std::string& name) {
  const ::testing::TestInfo* test = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string test_name = test != nullptr ? test->name() : "none";
  for (char& c : test_name) {
    if (c == '/') c = '_';
  }
  return "rimu_sim_" + std::to_string(::getpid()) + "_" + test_name + "_" + name;
}

inline std::string temp_path(const std::string& name) { return ::testing::TempDir() + temp_name(name); }

inline void write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

inline std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

inline bool file_exists(const std::string& path) { return std::ifstream(path).good(); }

}  // namespace rimu::sim::testing
