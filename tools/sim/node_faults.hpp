#pragma once
// What the faults of one node do to its output at a given time. Any number of faults of any
// kinds may overlap: offsets add, noise factors multiply, flags combine.

#include <cstdint>
#include <vector>

#include "tools/sim/scenario.hpp"

namespace rimu::sim {

struct FaultEffect {
  double offset_mps2 = 0.0;  // bias + ramp + intermittent
  double noise_factor = 1.0;
  bool stuck = false;
  bool silent = false;  // dropout
  bool no_measurement = false;
  std::uint8_t flags = 0;  // drivers::NodeStatusFlag bits (self-test, over-temperature)
};

class NodeFaults {
 public:
  NodeFaults(const std::vector<FaultSpec>& all_faults, int node);

  FaultEffect at(double t_s) const;
  bool empty() const { return faults_.empty(); }
  const std::vector<FaultSpec>& faults() const { return faults_; }

 private:
  std::vector<FaultSpec> faults_;
};

}  // namespace rimu::sim
