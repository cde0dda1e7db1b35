#include "tools/sim/node_faults.hpp"

#include "drivers/node_sample.hpp"

namespace rimu::sim {

NodeFaults::NodeFaults(const std::vector<FaultSpec>& all_faults, int node) {
  for (const FaultSpec& f : all_faults) {
    if (f.node == node) faults_.push_back(f);
  }
}

FaultEffect NodeFaults::at(double t_s) const {
  FaultEffect e;
  for (const FaultSpec& f : faults_) {
    if (!f.active_at(t_s)) continue;
    switch (f.kind) {
      case FaultKind::bias:
      case FaultKind::intermittent: e.offset_mps2 += f.magnitude_mps2; break;
      case FaultKind::ramp: e.offset_mps2 += f.rate_mps2_per_s * (t_s - f.onset_s); break;
      case FaultKind::stuck: e.stuck = true; break;
      case FaultKind::noise: e.noise_factor *= f.noise_factor; break;
      case FaultKind::dropout: e.silent = true; break;
      case FaultKind::self_test: e.flags |= drivers::kNodeSelfTestFailed; break;
      case FaultKind::over_temperature: e.flags |= drivers::kNodeOverTemperature; break;
      case FaultKind::no_measurement: e.no_measurement = true; break;
    }
  }
  return e;
}

}  // namespace rimu::sim
