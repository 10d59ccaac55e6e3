#include "common/dlo/internal/envelope_ldlt.h"

#include <algorithm>

#include <Eigen/LU>

namespace virep::dlo::internal {

using Eigen::Matrix3d;
using Eigen::Vector3d;

void BlockEnvelopeLdlt::Reserve(int blocks, int width) {
  first_.reserve(blocks);
  base_.reserve(blocks);
  dinv_.reserve(blocks);
  scratch_.reserve(blocks);
  values_.reserve(static_cast<size_t>(blocks) * width);
}

void BlockEnvelopeLdlt::ResetFrom(const std::vector<int>& first, int from) {
  from = std::clamp(from, 0, static_cast<int>(first_.size()));
  first_.resize(first.size());
  base_.resize(first.size());
  int total = from == 0 ? 0 : base_[from - 1] + from;  // Blocks of the rows kept.
  for (size_t r = static_cast<size_t>(from); r < first.size(); ++r) {
    first_[r] = first[r];
    base_[r] = total - first_[r];
    total += static_cast<int>(r) - first_[r] + 1;
  }
  values_.resize(total);
  std::fill(values_.begin() + (from == 0 ? 0 : base_[from - 1] + from), values_.end(), Matrix3d::Zero());
  dinv_.resize(first_.size());
  scratch_.resize(first_.size());
}

namespace {
// Inverse of a symmetric 3x3 block if it is positive definite (Sylvester: leading minors > 0).
bool InverseIfPositiveDefinite(const Matrix3d& D, Matrix3d* inv) {
  const double m1 = D(0, 0);
  const double m2 = D(0, 0) * D(1, 1) - D(0, 1) * D(1, 0);
  const double m3 = D.determinant();
  if (!(m1 > 0.0 && m2 > 0.0 && m3 > 0.0)) return false;
  *inv = D.inverse();
  return true;
}
}  // namespace

namespace {
// 3x3 blocks as column-major arrays (Eigen's layout), products written out: Eigen's
// expressions copied blocks through the stack in pieces that later loads straddled (a
// store-forwarding stall on every block). The sums keep the order of Eigen 3.4's 3x3 product
// (rows 0-1 as one packet: (p0 + p1) + p2; row 2 by reduction: p0 + (p1 + p2)), so the factor
// is the one the Eigen expressions gave, bit for bit.
inline double Sum3(int r, double p0, double p1, double p2) { return r == 2 ? p0 + (p1 + p2) : (p0 + p1) + p2; }

// out = a b, or a b^T when kTransposed.
template <bool kTransposed>
inline void Product(const double* a, const double* b, double* out) {
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) {
      const double b0 = kTransposed ? b[c] : b[3 * c], b1 = kTransposed ? b[3 + c] : b[3 * c + 1],
                   b2 = kTransposed ? b[6 + c] : b[3 * c + 2];
      out[3 * c + r] = Sum3(r, a[r] * b0, a[3 + r] * b1, a[6 + r] * b2);
    }
  }
}

// acc -= a b^T.
inline void SubtractProductTransposed(const double* a, const double* b, double* acc) {
  double p[9];
  Product<true>(a, b, p);
  for (int i = 0; i < 9; ++i) acc[i] -= p[i];
}
}  // namespace

bool BlockEnvelopeLdlt::Factor(int from) {
  const int n = size();
  Matrix3d* t = scratch_.data();  // t[c] = L(r, c) D(c) of the current block row
  for (int r = std::max(0, from); r < n; ++r) {
    const int fr = first_[r];
    Matrix3d* Lr = values_.data() + base_[r];  // indexed at columns >= fr only
    double d[9];
    std::copy_n(Lr[r].data(), 9, d);
    for (int c = fr; c < r; ++c) {
      const Matrix3d* Lc = values_.data() + base_[c];
      double sum[9];
      std::copy_n(Lr[c].data(), 9, sum);
      for (int k = std::max(fr, first_[c]); k < c; ++k) SubtractProductTransposed(t[k].data(), Lc[k].data(), sum);
      std::copy_n(sum, 9, t[c].data());
      Product<false>(sum, dinv_[c].data(), Lr[c].data());
      SubtractProductTransposed(sum, Lr[c].data(), d);
    }
    Matrix3d sym;
    for (int j = 0; j < 3; ++j) {
      for (int i = 0; i < 3; ++i) sym(i, j) = 0.5 * (d[3 * j + i] + d[3 * i + j]);
    }
    if (!InverseIfPositiveDefinite(sym, &dinv_[r])) return false;
  }
  return true;
}

void BlockEnvelopeLdlt::Solve(std::vector<Vector3d>* bp) const {
  Vector3d* b = bp->data();
  const int n = size();
  for (int r = 0; r < n; ++r) {
    const Matrix3d* Lr = values_.data() + base_[r];
    Vector3d sum = b[r];
    for (int c = first_[r]; c < r; ++c) sum.noalias() -= Lr[c] * b[c];
    b[r] = sum;
  }
  for (int r = 0; r < n; ++r) b[r] = dinv_[r] * b[r];
  for (int r = n - 1; r >= 0; --r) {
    const Matrix3d* Lr = values_.data() + base_[r];
    const Vector3d x = b[r];
    for (int c = first_[r]; c < r; ++c) b[c].noalias() -= Lr[c].transpose() * x;
  }
}

}  // namespace virep::dlo::internal
