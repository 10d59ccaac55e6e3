#include "common/dlo/internal/envelope_ldlt.h"

#include <algorithm>

namespace virep::dlo::internal {

void EnvelopeLdlt::Reserve(int rows, int width) {
  first_.reserve(rows);
  base_.reserve(rows);
  inv_diag_.reserve(rows);
  scratch_.reserve(3 * static_cast<size_t>(rows));
  values_.reserve(static_cast<size_t>(rows) * width);
}

void EnvelopeLdlt::Reset(const std::vector<int>& first) {
  first_.assign(first.begin(), first.end());
  base_.resize(first_.size());
  int total = 0;
  for (size_t r = 0; r < first_.size(); ++r) {
    base_[r] = total - first_[r];
    total += static_cast<int>(r) - first_[r] + 1;
  }
  values_.assign(total, 0.0);
  inv_diag_.resize(first_.size());
  scratch_.resize(3 * first_.size());
}

bool EnvelopeLdlt::Factor() {
  const int n = size();
  double* v = values_.data();
  // Rows are taken in runs of up to kRun consecutive rows with the same envelope start (the rows
  // of one constraint): against the columns before the run they are independent, so their
  // dot products run interleaved instead of as one serial chain each.
  constexpr int kRun = 3;
  double* t[kRun] = {scratch_.data(), scratch_.data() + n, scratch_.data() + 2 * n};
  int r = 0;
  while (r < n) {
    const int fr = first_[r];
    int m = 1;
    while (m < kRun && r + m < n && first_[r + m] == fr) ++m;
    double d[kRun] = {0, 0, 0};
    double* L[kRun];
    for (int i = 0; i < m; ++i) {
      L[i] = v + base_[r + i];  // indexed at columns >= fr only
      d[i] = L[i][r + i];
    }
    for (int c = fr; c < r; ++c) {
      const double* Lc = v + base_[c];
      const int k0 = std::max(fr, first_[c]);
      if (m == kRun) {
        double s0 = L[0][c], s1 = L[1][c], s2 = L[2][c];
        for (int k = k0; k < c; ++k) {
          const double l = Lc[k];
          s0 -= t[0][k] * l;
          s1 -= t[1][k] * l;
          s2 -= t[2][k] * l;
        }
        t[0][c] = s0;
        t[1][c] = s1;
        t[2][c] = s2;
        const double inv = inv_diag_[c];
        L[0][c] = s0 * inv;
        L[1][c] = s1 * inv;
        L[2][c] = s2 * inv;
        d[0] -= s0 * L[0][c];
        d[1] -= s1 * L[1][c];
        d[2] -= s2 * L[2][c];
      } else {
        for (int i = 0; i < m; ++i) {
          double sum = L[i][c];
          for (int k = k0; k < c; ++k) sum -= t[i][k] * Lc[k];
          t[i][c] = sum;
          L[i][c] = sum * inv_diag_[c];
          d[i] -= sum * L[i][c];
        }
      }
    }
    // Inside the run each row also depends on the run's earlier rows.
    for (int i = 0; i < m; ++i) {
      for (int c = r; c < r + i; ++c) {
        const double* Lc = v + base_[c];
        double sum = L[i][c];
        for (int k = fr; k < c; ++k) sum -= t[i][k] * Lc[k];
        t[i][c] = sum;
        L[i][c] = sum * inv_diag_[c];
        d[i] -= sum * L[i][c];
      }
      if (!(d[i] > 0.0)) return false;
      inv_diag_[r + i] = 1.0 / d[i];
      L[i][r + i] = 1.0;
    }
    r += m;
  }
  return true;
}

void EnvelopeLdlt::Solve(std::vector<double>* bp) const {
  double* b = bp->data();
  const double* v = values_.data();
  const int n = size();
  for (int r = 0; r < n; ++r) {
    const double* Lr = v + base_[r];
    double sum = b[r];
    for (int c = first_[r]; c < r; ++c) sum -= Lr[c] * b[c];
    b[r] = sum;
  }
  for (int r = 0; r < n; ++r) b[r] *= inv_diag_[r];
  for (int r = n - 1; r >= 0; --r) {
    const double* Lr = v + base_[r];
    const double x = b[r];
    for (int c = first_[r]; c < r; ++c) b[c] -= Lr[c] * x;
  }
}

}  // namespace virep::dlo::internal
