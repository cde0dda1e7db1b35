#include <cmath>
#include <random>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "fdi/extended_parity_space.hpp"
#include "fdi/parity_matrix.hpp"
#include "test_support.hpp"

namespace rimu::fdi {
namespace {

void expect_potter_suman(const Geometry& g) {
  const ParityMatrix parity(g.axes());
  const auto& v = parity.matrix();
  const int n = g.sensor_count();
  ASSERT_EQ(v.rows(), n - 3);
  ASSERT_EQ(v.cols(), n);
  // Definition 1 and 2.
  EXPECT_LT((v * g.axes()).cwiseAbs().maxCoeff(), 1e-12) << "V H != 0 for n = " << n;
  EXPECT_LT((v * v.transpose() - Eigen::MatrixXd::Identity(n - 3, n - 3)).cwiseAbs().maxCoeff(), 1e-12)
      << "V V^T != I for n = " << n;
  // Definition 3: upper trapezoidal, positive diagonal.
  for (int i = 0; i < n - 3; ++i) {
    EXPECT_GT(v(i, i), 0.0);
    for (int j = 0; j < i; ++j) EXPECT_EQ(v(i, j), 0.0) << "V(" << i << "," << j << ")";
  }
}

TEST(ParityMatrix, ConeSatisfiesDefinitions) {
  for (int n = 4; n <= 16; ++n) expect_potter_suman(Geometry::cone(n));
}

TEST(ParityMatrix, RandomGeometriesSatisfyDefinitions) {
  std::mt19937_64 rng(20091);
  for (int n = 4; n <= 16; ++n) {
    for (int repeat = 0; repeat < 5; ++repeat) expect_potter_suman(testing::random_geometry(n, rng));
  }
}

TEST(ParityMatrix, IsDeterministic) {
  const Geometry g = Geometry::cone();
  EXPECT_EQ(ParityMatrix(g.axes()).matrix(), ParityMatrix(g.axes()).matrix());
}

// FD and FI are functions of the projector W alone: any V with V H = 0 and V V^T = I gives
// the same values. Two other valid V: Q V for a random orthogonal Q, and an SVD null basis.
TEST(ParityMatrix, FdAndFiDoNotDependOnWhichValidVIsUsed) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  for (int n : {5, 7, 11}) {
    const Geometry g = testing::random_geometry(n, rng);
    const ParityMatrix potter(g.axes());
    Eigen::MatrixXd random(n - 3, n - 3);
    for (int i = 0; i < random.size(); ++i) random.data()[i] = normal(rng);
    const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(random).householderQ();
    const Eigen::MatrixXd rotated = q * potter.matrix();
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Eigen::MatrixXd(g.axes()).transpose(), Eigen::ComputeFullV);
    const Eigen::MatrixXd null_basis = svd.matrixV().rightCols(n - 3).transpose();
    ASSERT_LT((null_basis * g.axes()).cwiseAbs().maxCoeff(), 1e-12);

    ExtendedParitySpace engine(g, NoiseModel::uniform(n, 1.0), {});
    for (int draw = 0; draw < 20; ++draw) {
      SensorVector m(n);
      for (int k = 0; k < n; ++k) m(k) = normal(rng);
      const ParityVector p = potter.parity(m);
      const double fd = ParityMatrix::fault_detection(p);
      for (const Eigen::MatrixXd& other : {rotated, null_basis}) {
        const Eigen::VectorXd p_other = other * m;
        EXPECT_NEAR(p_other.squaredNorm(), fd, 1e-12 * (1.0 + fd));
        const SensorVector fi = potter.fault_isolation(p);
        for (int k = 0; k < n; ++k) {
          const double fi_other = other.col(k).dot(p_other) / other.col(k).norm();
          EXPECT_NEAR(fi_other, fi(k), 1e-10);
        }
      }
      // The EPSA engine never forms V; its FD of the full set must be the same number.
      EpochResult r;
      engine.evaluate({std::span<const double>(m.data(), static_cast<std::size_t>(n)), SensorSet::first(n)}, r);
      EXPECT_NEAR(r.fd_all, fd, 1e-10 * (1.0 + fd));
    }
  }
}

// Table 2's fault-direction angles for the paper's 7-sensor cone.
TEST(ParityMatrix, ConeFaultDirectionAnglesMatchTable2) {
  const ParityMatrix parity(Geometry::cone().axes());
  const double expected[] = {124.18, 97.97, 78.43, 78.43, 97.97, 124.18};  // pairs 1-2 .. 1-7
  for (int j = 1; j < 7; ++j) {
    EXPECT_NEAR(parity.fault_direction_angle_deg(0, j), expected[j - 1], 0.01) << "pair 1-" << j + 1;
  }
}

TEST(ParityMatrix, SingleFaultIsolatedByLargestFi) {
  const Geometry g = Geometry::cone();
  const ParityMatrix parity(g.axes());
  for (int k = 0; k < 7; ++k) {
    SensorVector m = g.axes() * Eigen::Vector3d(0.3, -0.2, 9.81);
    m(k) += 0.5;
    const SensorVector fi = parity.fault_isolation(parity.parity(m));
    int best = 0;
    fi.cwiseAbs().maxCoeff(&best);
    EXPECT_EQ(best, k);
  }
}

}  // namespace
}  // namespace rimu::fdi
