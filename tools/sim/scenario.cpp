#include "tools/sim/scenario.hpp"

#include <array>
#include <cmath>
#include <utility>

namespace rimu::sim {
namespace {

constexpr std::array<std::pair<FaultKind, std::string_view>, kFaultKindCount> kFaultNames = {{
    {FaultKind::bias, "bias"},
    {FaultKind::ramp, "ramp"},
    {FaultKind::stuck, "stuck"},
    {FaultKind::noise, "noise"},
    {FaultKind::intermittent, "intermittent"},
    {FaultKind::dropout, "dropout"},
    {FaultKind::self_test, "self_test"},
    {FaultKind::over_temperature, "over_temperature"},
    {FaultKind::no_measurement, "no_measurement"},
}};

constexpr std::array<std::pair<BusEventKind, std::string_view>, 7> kBusEventNames = {{
    {BusEventKind::error_warning, "error_warning"},
    {BusEventKind::error_passive, "error_passive"},
    {BusEventKind::error_active, "error_active"},
    {BusEventKind::bus_off, "bus_off"},
    {BusEventKind::restarted, "restarted"},
    {BusEventKind::rx_overflow, "rx_overflow"},
    {BusEventKind::bus_error, "bus_error"},
}};

}  // namespace

std::string_view to_string(FaultKind kind) {
  for (const auto& [k, name] : kFaultNames) {
    if (k == kind) return name;
  }
  return "unknown";
}

bool parse_fault_kind(std::string_view name, FaultKind& out) {
  for (const auto& [k, n] : kFaultNames) {
    if (n == name) {
      out = k;
      return true;
    }
  }
  return false;
}

std::string_view to_string(BusEventKind kind) {
  for (const auto& [k, name] : kBusEventNames) {
    if (k == kind) return name;
  }
  return "unknown";
}

bool parse_bus_event_kind(std::string_view name, BusEventKind& out) {
  for (const auto& [k, n] : kBusEventNames) {
    if (n == name) {
      out = k;
      return true;
    }
  }
  return false;
}

bool FaultSpec::active_at(double t_s) const {
  if (t_s < onset_s) return false;
  if (end_s && t_s >= *end_s) return false;
  if (kind == FaultKind::intermittent) {
    const double cycle_s = on_s + off_s;
    return std::fmod(t_s - onset_s, cycle_s) < on_s;
  }
  return true;
}

}  // namespace rimu::sim
