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

// The lower Cholesky factor of an m x m symmetric matrix, held dense (row stride fixed, so the
// loops index without arithmetic on m), with its diagonal's reciprocals.
class PackedCholesky {
 public:
  using Dense = std::array<std::array<double, kMaxParityDimension>, kMaxParityDimension>;

  // False when the matrix is not numerically positive definite relative to its diagonal.
  bool factor(const PackedSymmetric& a, int m) {
    Dense dense;
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j <= i; ++j)
        dense[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] =
            a[static_cast<std::size_t>(packed_index(i, j))];
    }
    return factor(dense, m);
  }
  // From the lower triangle of `a`.
  bool factor(const Dense& a, int m) {
    m_ = m;
    for (int j = 0; j < m; ++j) {
      const auto uj = static_cast<std::size_t>(j);
      const double scale = a[uj][uj];
      double d = scale;
      for (int k = 0; k < j; ++k) d -= l_[uj][static_cast<std::size_t>(k)] * l_[uj][static_cast<std::size_t>(k)];
      if (!(d > 1e-12 * scale)) return false;
      const double inverse_root = 1.0 / std::sqrt(d);
      l_[uj][uj] = d * inverse_root;
      inverse_diagonal_[uj] = inverse_root;
      for (int i = j + 1; i < m; ++i) {
        const auto ui = static_cast<std::size_t>(i);
        double s = a[ui][uj];
        for (int k = 0; k < j; ++k) s -= l_[ui][static_cast<std::size_t>(k)] * l_[uj][static_cast<std::size_t>(k)];
        l_[ui][uj] = s * inverse_root;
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
      const auto ui = static_cast<std::size_t>(i);
      double s = x[ui];
      for (int k = i + 1; k < m_; ++k) s -= l_[static_cast<std::size_t>(k)][ui] * x[static_cast<std::size_t>(k)];
      x[ui] = s * inverse_diagonal_[ui];
    }
  }
  // A^-1 = L^-T L^-1, packed: L^-1 (lower) first, then its Gram matrix.
  void inverse(PackedSymmetric& out) const {
    Dense li{};
    for (int c = 0; c < m_; ++c) {
      const auto uc = static_cast<std::size_t>(c);
      li[uc][uc] = inverse_diagonal_[uc];
      for (int i = c + 1; i < m_; ++i) {
        const auto ui = static_cast<std::size_t>(i);
        double s = 0.0;
        for (int k = c; k < i; ++k) s -= l_[ui][static_cast<std::size_t>(k)] * li[static_cast<std::size_t>(k)][uc];
        li[ui][uc] = s * inverse_diagonal_[ui];
      }
    }
    for (int r = 0; r < m_; ++r) {
      for (int c = 0; c <= r; ++c) {
        double s = 0.0;
        for (int k = r; k < m_; ++k)
          s += li[static_cast<std::size_t>(k)][static_cast<std::size_t>(r)] *
               li[static_cast<std::size_t>(k)][static_cast<std::size_t>(c)];
        out[static_cast<std::size_t>(packed_index(r, c))] = s;
      }
    }
  }

 private:
  void forward(ParityArray& x) const {
    for (int i = 0; i < m_; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      double s = x[ui];
      for (int k = 0; k < i; ++k) s -= l_[ui][static_cast<std::size_t>(k)] * x[static_cast<std::size_t>(k)];
      x[ui] = s * inverse_diagonal_[ui];
    }
  }

  int m_ = 0;
  Dense l_;
  ParityArray inverse_diagonal_;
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
