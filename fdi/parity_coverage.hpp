#pragma once
// Whether a geometry lets FDI watch every sensor, asked before anything runs on it: a sensor
// that no parity relation involves (W = I - H (H^T H)^-1 H^T has a zero diagonal entry for
// it) could fail unseen, and two sensors on one axis (or opposite ones) cannot be told apart,
// so with other sensors out the pair is all that is left to monitor them. And, for a geometry
// ExtendedParitySpace refuses (Setting::parity_groups), which of EPSA's groups is too thin.
// Configuration time only: these allocate and factorise; nothing here is per epoch.

#include <cstdint>
#include <optional>
#include <vector>

#include "fdi/geometry.hpp"
#include "fdi/noise_model.hpp"

namespace rimu::fdi {

enum class CoverageProblem : std::uint8_t {
  same_axis,               // `sensor` has the axis of `other`
  opposite_axis,           // `sensor` has the opposite axis of `other`
  in_no_parity_relation,   // `sensor`: without it the others do not span three dimensions
  thin_group_of_all,       // the axes of all sensors together are too close to a plane
  thin_group_without_one,  // without `sensor` the others are too close to a plane
  thin_group_without_two,  // without `sensor` and `other` (sensor < other) likewise
};

struct CoverageFinding {
  CoverageProblem problem = CoverageProblem::same_axis;
  int sensor = -1;  // 0-based; -1 for thin_group_of_all. Of a shared axis, the later sensor
  int other = -1;   // 0-based, the pair's second sensor; -1 when the finding is about one
};

// |h_i x h_j| below this (0.2 arc-seconds) is one axis as far as any accelerometer can tell.
inline constexpr double kSharedAxisTolerance = 1e-6;
// W_kk below this (of at most 1) is a sensor no relation involves, up to rounding.
inline constexpr double kUnmonitoredTolerance = 1e-9;

// Shared axes first (each pair once, ordered by the later sensor, then the earlier), then the
// sensors in no parity relation; empty when every sensor can be monitored.
std::vector<CoverageFinding> check_parity_coverage(const Geometry& geometry);

// The first group EPSA needs (all sensors; then, with 5 or more, each leave-one-out; then,
// with 6 or more, each leave-two-out) whose Gram matrix on the whitened axes is singular:
// the group ExtendedParitySpace's constructor refuses the geometry for. nullopt when none is.
// Throws ConfigurationError when the noise model's sensor count is not the geometry's.
std::optional<CoverageFinding> find_thin_epsa_group(const Geometry& geometry, const NoiseModel& noise);

}  // namespace rimu::fdi
