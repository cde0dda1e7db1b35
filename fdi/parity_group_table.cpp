#include "fdi/parity_group_table.hpp"

namespace rimu::fdi {

ParityGroupCache::ParityGroupCache(const std::array<Eigen::Vector3d, kMaxSensors>& weighted_axes)
    : axes_(weighted_axes), tables_(kCapacity) {}

const ParityGroupTable& ParityGroupCache::table(SensorSet available) {
  ++clock_;
  ParityGroupTable* oldest = &tables_.front();
  for (auto& t : tables_) {
    if (t.last_used != 0 && t.available == available) {
      t.last_used = clock_;
      return t;
    }
    if (t.last_used < oldest->last_used) oldest = &t;
  }
  build(available, *oldest);
  oldest->last_used = clock_;
  ++builds_;
  return *oldest;
}

void ParityGroupCache::build(SensorSet available, ParityGroupTable& t) const {
  t.available = available;
  t.size = available.size();
  Eigen::Matrix3d gram_all = Eigen::Matrix3d::Zero();
  for (int k : available)
    gram_all += axes_[static_cast<std::size_t>(k)] * axes_[static_cast<std::size_t>(k)].transpose();

  t.all_usable = t.size >= 4 && invert_symmetric(gram_all, t.all);
  t.without_invertible.fill(false);
  t.without_pair_invertible.fill(false);

  bool one_ok = t.size >= 5;
  for (int i : available) {
    const auto& hi = axes_[static_cast<std::size_t>(i)];
    const Eigen::Matrix3d g = gram_all - hi * hi.transpose();
    const bool ok = t.size - 1 >= 3 && invert_symmetric(g, t.without[static_cast<std::size_t>(i)]);
    t.without_invertible[static_cast<std::size_t>(i)] = ok;
    one_ok = one_ok && ok;
  }
  t.without_one_usable = one_ok;

  bool two_ok = t.size >= 6;
  for (int j : available) {
    for (int i : available) {
      if (i >= j) break;
      const auto& hi = axes_[static_cast<std::size_t>(i)];
      const auto& hj = axes_[static_cast<std::size_t>(j)];
      const Eigen::Matrix3d g = gram_all - hi * hi.transpose() - hj * hj.transpose();
      const auto p = static_cast<std::size_t>(pair_index(i, j));
      const bool ok = t.size - 2 >= 3 && invert_symmetric(g, t.without_pair[p]);
      t.without_pair_invertible[p] = ok;
      two_ok = two_ok && ok;
    }
  }
  t.without_two_usable = two_ok;
}

}  // namespace rimu::fdi
