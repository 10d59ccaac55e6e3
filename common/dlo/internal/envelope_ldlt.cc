#include "common/dlo/internal/envelope_ldlt.h"

#include <algorithm>

namespace virep::dlo::internal {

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
  scratch_.resize(first_.size());
}

bool EnvelopeLdlt::Factor() {
  const int n = size();
  double* v = values_.data();
  double* t = scratch_.data();  // t[c] = L(r, c) D(c) of the current row
  for (int r = 0; r < n; ++r) {
    const int fr = first_[r];
    double* Lr = v + base_[r];  // indexed at columns >= first_[r] only
    double d = Lr[r];
    for (int c = fr; c < r; ++c) {
      const double* Lc = v + base_[c];
      double sum = Lr[c];
      for (int k = std::max(fr, first_[c]); k < c; ++k) sum -= t[k] * Lc[k];
      t[c] = sum;
      const double l = sum * inv_diag_[c];
      Lr[c] = l;
      d -= sum * l;
    }
    if (!(d > 0.0)) return false;
    inv_diag_[r] = 1.0 / d;
    Lr[r] = 1.0;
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
