#include "fdi/health/health_status.hpp"

namespace rimu::fdi {

std::string_view to_string(SensorState s) {
  switch (s) {
    case SensorState::ok: return "ok";
    case SensorState::suspect: return "suspect";
    case SensorState::faulty: return "faulty";
    case SensorState::stale: return "stale";
    case SensorState::invalid: return "invalid";
    case SensorState::settling: return "settling";
  }
  return "unknown";
}

std::string_view to_string(HealthReason r) {
  switch (r) {
    case HealthReason::none: return "none";
    case HealthReason::parity_single: return "parity_single";
    case HealthReason::parity_double: return "parity_double";
    case HealthReason::flat_line: return "flat_line";
    case HealthReason::no_data: return "no_data";
    case HealthReason::no_measurement: return "no_measurement";
    case HealthReason::node_saturated: return "node_saturated";
    case HealthReason::node_self_test_failed: return "node_self_test_failed";
    case HealthReason::node_over_temperature: return "node_over_temperature";
    case HealthReason::non_finite: return "non_finite";
    case HealthReason::bias_drift: return "bias_drift";
    case HealthReason::not_judged: return "not_judged";
    case HealthReason::clock_settling: return "clock_settling";
    case HealthReason::dynamics: return "dynamics";
  }
  return "unknown";
}

std::string_view to_string(FdiCapability c) {
  switch (c) {
    case FdiCapability::single_and_double: return "single_and_double";
    case FdiCapability::single_only: return "single_only";
    case FdiCapability::detection_only: return "detection_only";
    case FdiCapability::none: return "none";
    case FdiCapability::settling: return "settling";
  }
  return "unknown";
}

std::string_view to_string(DetectorKind k) {
  switch (k) {
    case DetectorKind::epsa: return "epsa";
    case DetectorKind::modified_epsa: return "modified-epsa";
    case DetectorKind::sequential: return "sequential";
  }
  return "unknown";
}

std::string_view to_string(IsolationClass c) {
  switch (c) {
    case IsolationClass::none: return "none";
    case IsolationClass::fault1: return "fault1";
    case IsolationClass::fault2: return "fault2";
    case IsolationClass::fault3: return "fault3";
    case IsolationClass::sequential_single: return "sequential_single";
    case IsolationClass::sequential_pair: return "sequential_pair";
    case IsolationClass::bias_drift: return "bias_drift";
    case IsolationClass::flat_line: return "flat_line";
  }
  return "unknown";
}

Method parity_method_of(DetectorKind k) {
  return k == DetectorKind::modified_epsa ? Method::modified_epsa : Method::epsa;
}

bool parse_detector_kind(std::string_view name, DetectorKind& out) {
  for (DetectorKind k : {DetectorKind::epsa, DetectorKind::modified_epsa, DetectorKind::sequential}) {
    if (name == to_string(k)) {
      out = k;
      return true;
    }
  }
  return false;
}

}  // namespace rimu::fdi
