// White-box: the cached group tables behind ExtendedParitySpace.

#include <random>

#include <gtest/gtest.h>

#include "fdi/geometry.hpp"
#include "fdi/parity_group_table.hpp"
#include "fdi/parity_matrix.hpp"

namespace rimu::fdi {
namespace {

std::array<Eigen::Vector3d, kMaxSensors> axes_of(const Geometry& g) {
  std::array<Eigen::Vector3d, kMaxSensors> axes{};
  for (int k = 0; k < g.sensor_count(); ++k) axes[static_cast<std::size_t>(k)] = g.axis(k);
  return axes;
}

// sum m_k^2 - b^T G^-1 b over a group must equal p^T p with that group's own V.
double fd_from_table(const Symmetric3& gram_inverse, const Geometry& g, SensorSet group, const std::vector<double>& m) {
  double energy = 0;
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (int k : group) {
    energy += m[static_cast<std::size_t>(k)] * m[static_cast<std::size_t>(k)];
    b += g.axis(k) * m[static_cast<std::size_t>(k)];
  }
  return energy - gram_inverse.quadratic(b);
}

double fd_from_parity_matrix(const Geometry& g, SensorSet group, const std::vector<double>& m) {
  AxisMatrix h(group.size(), 3);
  SensorVector mg(group.size());
  int r = 0;
  for (int k : group) {
    h.row(r) = g.axes().row(k);
    mg(r++) = m[static_cast<std::size_t>(k)];
  }
  const ParityMatrix v(h);
  return ParityMatrix::fault_detection(v.parity(mg));
}

TEST(ParityGroupTable, GroupFdEqualsParityVectorNorm) {
  const Geometry g = Geometry::cone();
  ParityGroupCache cache(axes_of(g));
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  std::vector<double> m(7);
  for (auto& v : m) v = normal(rng);
  for (SensorSet available : {SensorSet::first(7), SensorSet::first(7).without(4)}) {
    const ParityGroupTable& t = cache.table(available);
    ASSERT_TRUE(t.all_usable && t.without_one_usable && t.without_two_usable);
    EXPECT_NEAR(fd_from_table(t.all, g, available, m), fd_from_parity_matrix(g, available, m), 1e-12);
    for (int i : available) {
      const SensorSet group = available.without(i);
      EXPECT_NEAR(fd_from_table(t.without[static_cast<std::size_t>(i)], g, group, m),
                  fd_from_parity_matrix(g, group, m), 1e-12);
      for (int j : available) {
        if (j <= i) continue;
        const SensorSet pair_group = group.without(j);
        EXPECT_NEAR(fd_from_table(t.without_pair[static_cast<std::size_t>(pair_index(i, j))], g, pair_group, m),
                    fd_from_parity_matrix(g, pair_group, m), 1e-12);
      }
    }
  }
}

TEST(ParityGroupTable, LevelsFollowDegreesOfFreedom) {
  ParityGroupCache cache(axes_of(Geometry::cone()));
  const ParityGroupTable& five = cache.table(SensorSet{0, 1, 2, 3, 4});
  EXPECT_TRUE(five.all_usable);
  EXPECT_TRUE(five.without_one_usable);
  EXPECT_FALSE(five.without_two_usable);  // 3-sensor groups have no parity
  const ParityGroupTable& four = cache.table(SensorSet{0, 1, 2, 3});
  EXPECT_TRUE(four.all_usable);
  EXPECT_FALSE(four.without_one_usable);
}

TEST(ParityGroupCache, HitsDoNotRebuildAndCapacityEvictsLeastRecentlyUsed) {
  ParityGroupCache cache(axes_of(Geometry::cone()));
  const SensorSet full = SensorSet::first(7);
  cache.table(full);
  for (int i = 0; i < 100; ++i) cache.table(full);
  EXPECT_EQ(cache.builds(), 1);
  // Fill the remaining slots with other masks while keeping `full` recent.
  int distinct = 1;
  for (std::uint32_t bits = 1; distinct < ParityGroupCache::kCapacity + 4; ++bits) {
    const SensorSet s(bits);
    if (s.size() < 4 || s == full || !s.is_subset_of(full)) continue;
    cache.table(s);
    cache.table(full);
    ++distinct;
  }
  EXPECT_EQ(cache.builds(), distinct);
  const int builds = cache.builds();
  cache.table(full);
  EXPECT_EQ(cache.builds(), builds) << "the most recently used table was evicted";
}

TEST(PairIndex, IsABijectionOntoTheTable) {
  std::array<int, kMaxPairs> seen{};
  for (int j = 1; j < kMaxSensors; ++j) {
    for (int i = 0; i < j; ++i) {
      const int p = pair_index(i, j);
      ASSERT_GE(p, 0);
      ASSERT_LT(p, kMaxPairs);
      EXPECT_EQ(p, pair_index(j, i));
      ++seen[static_cast<std::size_t>(p)];
    }
  }
  for (int count : seen) EXPECT_EQ(count, 1);
}

}  // namespace
}  // namespace rimu::fdi
