#pragma once
// Small symmetric matrices of the parity space (at most kMaxSensors - 3 rows: one row per
// parity relation), stored packed, and the Cholesky solves the sequential detector needs to
// weigh each epoch by its own covariance. Fixed capacity, so nothing here allocates.

#include <array>
#include <cmath>

#include "fdi/sensor_set.hpp"

namespace rimu::fdi {

inline constexpr int kMaxParityDimension = kMaxSensors - 3;
inline constexpr int kMaxPackedEntries = kMaxParityDimension * (kMaxParityDimension + 1) / 2;

using ParityArray = std::array<double, kMaxParityDimension>;
using PackedSymmetric = std::array<double, kMaxPackedEntries>;

// Entry (i, j) of a packed symmetric matrix: its lower triangle by rows.
constexpr int packed_index(int i, int j) { return i >= j ? i * (i + 1) / 2 + j : j * (j + 1) / 2 + i; }

// The lower Cholesky factor of an m x m packed matrix, in the same layout.
class PackedCholesky {
 public:
  // False when the matrix is not numerically positive definite relative to its diagonal.
  bool factor(const PackedSymmetric& a, int m) {
    m_ = m;
    for (int j = 0; j < m; ++j) {
      double d = a[static_cast<std::size_t>(packed_index(j, j))];
      const double scale = d;
      for (int k = 0; k < j; ++k) d -= at(j, k) * at(j, k);
      if (!(d > 1e-12 * scale)) return false;
      const double root = std::sqrt(d);
      at(j, j) = root;
      for (int i = j + 1; i < m; ++i) {
        double s = a[static_cast<std::size_t>(packed_index(i, j))];
        for (int k = 0; k < j; ++k) s -= at(i, k) * at(j, k);
        at(i, j) = s / root;
      }
    }
    return true;
  }
  // x^T A^-1 x = |L^-1 x|^2.
  double inverse_quadratic(const ParityArray& x) const {
    ParityArray y = x;
    forward(y);
    double sum = 0.0;
    for (int i = 0; i < m_; ++i) sum += y[static_cast<std::size_t>(i)] * y[static_cast<std::size_t>(i)];
    return sum;
  }
  // x <- A^-1 x.
  void solve(ParityArray& x) const {
    forward(x);
    for (int i = m_ - 1; i >= 0; --i) {
      double s = x[static_cast<std::size_t>(i)];
      for (int k = i + 1; k < m_; ++k) s -= at(k, i) * x[static_cast<std::size_t>(k)];
      x[static_cast<std::size_t>(i)] = s / at(i, i);
    }
  }
  // A^-1, packed.
  void inverse(PackedSymmetric& out) const {
    for (int c = 0; c < m_; ++c) {
      ParityArray e{};
      e[static_cast<std::size_t>(c)] = 1.0;
      solve(e);
      for (int r = c; r < m_; ++r) out[static_cast<std::size_t>(packed_index(r, c))] = e[static_cast<std::size_t>(r)];
    }
  }

 private:
  double& at(int i, int j) { return l_[static_cast<std::size_t>(packed_index(i, j))]; }
  double at(int i, int j) const { return l_[static_cast<std::size_t>(packed_index(i, j))]; }
  void forward(ParityArray& x) const {
    for (int i = 0; i < m_; ++i) {
      double s = x[static_cast<std::size_t>(i)];
      for (int k = 0; k < i; ++k) s -= at(i, k) * x[static_cast<std::size_t>(k)];
      x[static_cast<std::size_t>(i)] = s / at(i, i);
    }
  }

  int m_ = 0;
  PackedSymmetric l_{};
};

// a^T S b for packed S.
inline double packed_bilinear(const PackedSymmetric& s, int m, const ParityArray& a, const ParityArray& b) {
  double sum = 0.0;
  for (int i = 0; i < m; ++i) {
    double row = 0.0;
    for (int j = 0; j < m; ++j) row += s[static_cast<std::size_t>(packed_index(i, j))] * b[static_cast<std::size_t>(j)];
    sum += a[static_cast<std::size_t>(i)] * row;
  }
  return sum;
}

}  // namespace rimu::fdi
