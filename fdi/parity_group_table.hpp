#pragma once
// The precomputed part of EPSA for one set of available sensors: the inverse Gram matrix of
// every group (all, leave-one-out, leave-two-out). With G_g = sum_{k in g} h_k h_k^T and
// b_g = sum_{k in g} h_k m_k, a group's FD is m_g^T W_g m_g = sum m_k^2 - b_g^T G_g^-1 b_g, so an
// epoch costs a handful of multiply-adds per group and no factorisation.
//
// Tables are built when an availability mask is first seen and kept in a fixed-capacity
// cache: steady state never rebuilds or allocates.

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "fdi/sensor_set.hpp"
#include "fdi/symmetric3.hpp"

namespace rimu::fdi {

struct ParityGroupTable {
  SensorSet available;
  int size = 0;
  // A group is usable when its Gram matrix is invertible; a level (leave-k-out) is usable for
  // detection when it also has at least one degree of freedom and all its groups are usable.
  bool all_usable = false;
  bool without_one_usable = false;
  bool without_two_usable = false;
  Symmetric3 all;
  std::array<Symmetric3, kMaxSensors> without{};
  std::array<Symmetric3, kMaxPairs> without_pair{};
  std::array<bool, kMaxSensors> without_invertible{};
  std::array<bool, kMaxPairs> without_pair_invertible{};
  std::uint64_t last_used = 0;
};

class ParityGroupCache {
 public:
  static constexpr int kCapacity = 16;

  // weighted_axes[k] = w_k h_k (whitened axes).
  explicit ParityGroupCache(const std::array<Eigen::Vector3d, kMaxSensors>& weighted_axes);

  // The table for `available`, building it (replacing the least recently used) on a miss.
  const ParityGroupTable& table(SensorSet available);
  int builds() const { return builds_; }

 private:
  void build(SensorSet available, ParityGroupTable& table) const;

  std::array<Eigen::Vector3d, kMaxSensors> axes_;
  std::vector<ParityGroupTable> tables_;  // kCapacity entries, allocated once
  std::uint64_t clock_ = 0;
  int builds_ = 0;
};

}  // namespace rimu::fdi
