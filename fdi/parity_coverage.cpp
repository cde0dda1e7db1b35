#include "fdi/parity_coverage.hpp"

#include <Eigen/Dense>
#include <array>
#include <string>

#include "fdi/configuration_error.hpp"
#include "fdi/parity_group_table.hpp"
#include "fdi/sensor_set.hpp"

namespace rimu::fdi {

std::vector<CoverageFinding> check_parity_coverage(const Geometry& geometry) {
  std::vector<CoverageFinding> findings;
  const int n = geometry.sensor_count();
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < j; ++i) {
      if (geometry.axis(i).cross(geometry.axis(j)).norm() < kSharedAxisTolerance) {
        const bool opposite = geometry.axis(i).dot(geometry.axis(j)) < 0.0;
        findings.push_back({opposite ? CoverageProblem::opposite_axis : CoverageProblem::same_axis, j, i});
      }
    }
  }
  const Eigen::MatrixXd h = geometry.axes();
  const Eigen::Matrix3d gram_inverse = (h.transpose() * h).inverse();
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d a = geometry.axis(k);
    const double w_kk = 1.0 - a.dot(gram_inverse * a);
    if (!(w_kk > kUnmonitoredTolerance)) findings.push_back({CoverageProblem::in_no_parity_relation, k, -1});
  }
  return findings;
}

std::optional<CoverageFinding> find_thin_epsa_group(const Geometry& geometry, const NoiseModel& noise) {
  const int n = geometry.sensor_count();
  if (noise.sensor_count() != n) {
    throw ConfigurationError(Setting::sensor_sigmas, "parity coverage: geometry has " + std::to_string(n) +
                                                         " sensors but the noise model " +
                                                         std::to_string(noise.sensor_count()));
  }
  // The whitened axes, as ExtendedParitySpace builds its tables from.
  // Eigen's vectors start uninitialised; the slots past n are never read, but are passed on.
  std::array<Eigen::Vector3d, kMaxSensors> weighted;
  weighted.fill(Eigen::Vector3d::Zero());
  for (int k = 0; k < n; ++k) weighted[static_cast<std::size_t>(k)] = noise.whitening(k) * geometry.axis(k);
  ParityGroupCache cache(weighted);
  const ParityGroupTable& t = cache.table(SensorSet::first(n));
  if (!t.all_usable) return CoverageFinding{CoverageProblem::thin_group_of_all, -1, -1};
  if (n >= 5) {
    for (int k = 0; k < n; ++k) {
      if (!t.without_invertible[static_cast<std::size_t>(k)])
        return CoverageFinding{CoverageProblem::thin_group_without_one, k, -1};
    }
  }
  if (n >= 6) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < j; ++i) {
        if (!t.without_pair_invertible[static_cast<std::size_t>(pair_index(i, j))]) {
          return CoverageFinding{CoverageProblem::thin_group_without_two, i, j};
        }
      }
    }
  }
  return std::nullopt;
}

}  // namespace rimu::fdi
