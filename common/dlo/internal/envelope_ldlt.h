// Block LDL^T factorization of a symmetric positive definite matrix of 3x3 blocks stored by its
// envelope (profile): block row r holds block columns first[r]..r. Fill-in stays inside the
// envelope, so a chain of constraints ordered along the rod factors in O(blocks * width^2) with
// fixed-size 3x3 arithmetic (every rod constraint is three rows on 3-DOF bodies). Internal to
// common/dlo.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace virep::dlo::internal {

/// Thread safety: not thread-safe; one per solving thread. Storage grows to the largest
/// system seen and is then reused (no allocation in steady state).
class BlockEnvelopeLdlt {
 public:
  /// Reserves storage for `blocks` block rows of average envelope width `width` (in blocks).
  void Reserve(int blocks, int width);

  /// Starts a new matrix with envelope `first` (first[r] <= r) and all blocks zero.
  void Reset(const std::vector<int>& first) { ResetFrom(first, 0); }
  /// Keeps block rows before `from` (matrix and factor: their envelope must be unchanged) and
  /// starts rows from `from` on with envelope `first` and zero blocks. An LDL^T row depends only
  /// on the rows before it, so a change from row `from` on needs Factor(from) only.
  void ResetFrom(const std::vector<int>& first, int from);

  int size() const { return static_cast<int>(first_.size()); }
  int first(int r) const { return first_[r]; }
  /// Block (r, c) of the lower triangle; the diagonal blocks are stored whole (symmetric).
  /// @pre first(r) <= c <= r.
  Eigen::Matrix3d& At(int r, int c) { return values_[base_[r] + c]; }

  /// Factors block rows from `from` on in place (those before it are factored already).
  /// @returns false if a pivot block is not positive definite.
  bool Factor(int from = 0);

  /// Solves A x = b in place. @pre Factor() returned true.
  void Solve(std::vector<Eigen::Vector3d>* b) const;

 private:
  std::vector<int> first_, base_;  // block (r, c) at values_[base_[r] + c]
  std::vector<Eigen::Matrix3d> values_, dinv_, scratch_;
};

}  // namespace virep::dlo::internal
