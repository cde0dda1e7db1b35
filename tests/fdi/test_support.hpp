#pragma once
// Shared fixtures for the fdi tests: random well-conditioned geometries and Gaussian draws,
// all from fixed seeds.

#include <array>
#include <random>
#include <vector>

#include <Eigen/Eigenvalues>

#include "fdi/geometry.hpp"

namespace rimu::fdi::testing {

// Random axes whose H is comfortably full rank (condition number below 10).
inline Geometry random_geometry(int n, std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  for (;;) {
    std::vector<std::array<double, 3>> axes(static_cast<std::size_t>(n));
    for (auto& a : axes) a = {normal(rng), normal(rng), normal(rng)};
    Geometry g = Geometry::from_axes(axes);
    const Eigen::Matrix3d gram = g.axes().transpose() * g.axes();
    const Eigen::Vector3d eig = gram.selfadjointView<Eigen::Lower>().eigenvalues();
    if (eig.maxCoeff() / eig.minCoeff() < 100.0) return g;
  }
}

}  // namespace rimu::fdi::testing
