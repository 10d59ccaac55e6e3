#include "common/dlo/internal/envelope_ldlt.h"

#include <algorithm>

#include <Eigen/LU>

#include "common/dlo/internal/block3.h"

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

bool BlockEnvelopeLdlt::Factor(int from) {
  const int n = size();
  Matrix3d* t = scratch_.data();  // t[c] = L(r, c) D(c) of the current block row
  for (int r = std::max(0, from); r < n; ++r) {
    const int fr = first_[r];
    Matrix3d* Lr = values_.data() + base_[r];  // indexed at columns >= fr only
    double d[9];
    Copy3(Lr[r].data(), d);
    for (int c = fr; c < r; ++c) {
      const Matrix3d* Lc = values_.data() + base_[c];
      double sum[9];
      Copy3(Lr[c].data(), sum);
      for (int k = std::max(fr, first_[c]); k < c; ++k) {
        AccumulateProductTransposed<-1>(t[k].data(), 1.0, Lc[k].data(), sum);
      }
      Copy3(sum, t[c].data());
      Product3<false>(sum, 1.0, dinv_[c].data(), Lr[c].data());
      AccumulateProductTransposed<-1>(sum, 1.0, Lr[c].data(), d);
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
    double* br = b[r].data();
    for (int c = first_[r]; c < r; ++c) AccumulateMatrixVector<-1>(Lr[c].data(), b[c].data(), br);
  }
  for (int r = 0; r < n; ++r) {
    double y[3];
    MatrixVector(dinv_[r].data(), b[r].data(), y);
    Store2(b[r].data(), Load2(y));
    b[r][2] = y[2];
  }
  for (int r = n - 1; r >= 0; --r) {
    const Matrix3d* Lr = values_.data() + base_[r];
    const double x[3] = {b[r][0], b[r][1], b[r][2]};
    for (int c = first_[r]; c < r; ++c) AccumulateTransposedMatrixVector<-1>(Lr[c].data(), x, b[c].data());
  }
}

}  // namespace virep::dlo::internal
