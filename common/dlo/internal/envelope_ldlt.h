// LDL^T factorization of a symmetric positive definite matrix stored by its envelope (profile):
// row r holds columns first[r]..r. Fill-in stays inside the envelope, so a chain of constraints
// ordered along the rod factors in O(rows * width^2). Internal to common/dlo.
#pragma once

#include <vector>

namespace virep::dlo::internal {

/// Thread safety: not thread-safe; one per solving thread. Storage grows to the largest
/// system seen and is then reused (no allocation in steady state).
class EnvelopeLdlt {
 public:
  /// Starts a new matrix with envelope `first` (first[r] <= r, non-decreasing is not required)
  /// and all entries zero.
  void Reset(const std::vector<int>& first);

  /// Reserves storage for `rows` rows of average envelope width `width`.
  void Reserve(int rows, int width);

  int size() const { return static_cast<int>(first_.size()); }
  int first(int r) const { return first_[r]; }
  /// Entry (r, c) of the lower triangle. @pre first(r) <= c <= r.
  double& At(int r, int c) { return values_[base_[r] + c]; }

  /// Factors in place. @returns false if a pivot is not positive (not SPD to working precision).
  bool Factor();

  /// Solves A x = b in place. @pre Factor() returned true.
  void Solve(std::vector<double>* b) const;

 private:
  std::vector<int> first_, base_;  // entry (r, c) at values_[base_[r] + c]
  std::vector<double> values_, inv_diag_, scratch_;
};

}  // namespace virep::dlo::internal
