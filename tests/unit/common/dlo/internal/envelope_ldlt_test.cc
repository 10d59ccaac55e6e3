// The envelope LDL^T against Eigen's dense LDL^T on random SPD matrices with a random profile
// (rows of one constraint share their start, as the rod's do), and its refusal of non-SPD input.
#include "common/dlo/internal/envelope_ldlt.h"

#include <random>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

namespace virep::dlo::internal {
namespace {

GTEST_TEST(EnvelopeLdltTest, SolvesLikeDenseLdlt) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 5 + trial * 3;
    // A = J J^T + diag: J has banded rows, so A's profile is known; runs of 1-3 rows share a start.
    std::vector<int> first(n);
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, n + 4);
    for (int r = 0; r < n;) {
      const int run = 1 + static_cast<int>(rng() % 3);
      for (int i = 0; i < run && r < n; ++i, ++r) {
        for (int c = std::max(0, r - 2); c < std::min(n + 4, r + 3); ++c) J(r, c) = u(rng);
      }
    }
    Eigen::MatrixXd A = J * J.transpose();
    A.diagonal().array() += 1e-3 * (trial % 2);  // half the cases are hard constraints (no compliance)
    for (int r = 0; r < n; ++r) {
      int f = r;
      for (int c = 0; c < r; ++c) {
        if (A(r, c) != 0.0) {
          f = c;
          break;
        }
      }
      first[r] = f;
    }
    // Runs sharing a start (the factorization's fast path) need a common envelope: widen it.
    for (int r = 1; r < n; ++r) {
      if (rng() % 2) first[r] = std::min(first[r], first[r - 1]);
    }
    EnvelopeLdlt ldlt;
    ldlt.Reset(first);
    for (int r = 0; r < n; ++r) {
      for (int c = first[r]; c <= r; ++c) ldlt.At(r, c) = A(r, c);
    }
    ASSERT_TRUE(ldlt.Factor()) << "trial " << trial;
    Eigen::VectorXd b = Eigen::VectorXd::NullaryExpr(n, [&]() { return u(rng); });
    std::vector<double> x(b.data(), b.data() + n);
    ldlt.Solve(&x);
    const Eigen::VectorXd ref = A.ldlt().solve(b);
    for (int r = 0; r < n; ++r) EXPECT_NEAR(x[r], ref[r], 1e-8 * (1 + std::abs(ref[r]))) << "trial " << trial;
  }
}

GTEST_TEST(EnvelopeLdltTest, RefusesAMatrixThatIsNotPositiveDefinite) {
  EnvelopeLdlt ldlt;
  ldlt.Reset({0, 0});
  ldlt.At(0, 0) = 1.0;
  ldlt.At(1, 0) = 2.0;
  ldlt.At(1, 1) = 1.0;  // eigenvalues 3 and -1
  EXPECT_FALSE(ldlt.Factor());
}

}  // namespace
}  // namespace virep::dlo::internal
