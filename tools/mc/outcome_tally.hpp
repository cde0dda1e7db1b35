#pragma once
// What a method decided over many trials of one scenario, as plain counts: counts add
// exactly, so tallies from any split of the trials over threads merge to the same numbers.

#include <array>
#include <cstdint>

#include "fdi/epoch_result.hpp"
#include "fdi/sensor_set.hpp"

namespace rimu::mc {

inline constexpr int kFaultClassCount = 7;  // the enumerators of fdi::FaultClass

struct OutcomeTally {
  std::int64_t trials = 0;
  std::array<std::int64_t, kFaultClassCount> by_class{};
  std::array<std::int64_t, fdi::kMaxSensors> isolated_by_sensor{};  // 0-based sensor index
  std::int64_t any_isolated = 0;                                    // some sensor isolated
  std::int64_t exact_isolated = 0;                                  // isolated set == faulty set (and not empty)
  std::int64_t first_isolated = 0;  // the scenario's first faulty sensor in the isolated set

  // `faulty` is the truth; `first_faulty` its sensor the figures follow (-1: none).
  void add(fdi::FaultClass decided, fdi::SensorSet isolated, fdi::SensorSet faulty, int first_faulty);

  std::int64_t count(fdi::FaultClass c) const { return by_class[static_cast<std::size_t>(c)]; }
  // Classified as a fault of type 1, 2 or 3: the paper's "detected".
  std::int64_t detected() const {
    return count(fdi::FaultClass::fault1) + count(fdi::FaultClass::fault2) + count(fdi::FaultClass::fault3);
  }

  OutcomeTally& operator+=(const OutcomeTally& other);
  friend bool operator==(const OutcomeTally&, const OutcomeTally&) = default;
};

}  // namespace rimu::mc

static_assert(static_cast<int>(rimu::fdi::FaultClass::insufficient_sensors) == rimu::mc::kFaultClassCount - 1,
              "kFaultClassCount must follow fdi::FaultClass");
