// The block envelope LDL^T against Eigen's dense LDL^T on random SPD matrices of 3x3 blocks with
// a random profile (as the rod's: each block row reaches back to the first block it couples
// with), and its refusal of matrices that are not positive definite.
#include "common/dlo/internal/envelope_ldlt.h"

#include <random>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

namespace virep::dlo::internal {
namespace {

GTEST_TEST(BlockEnvelopeLdltTest, SolvesLikeDenseLdlt) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    const int blocks = 2 + trial;
    const int n = 3 * blocks;
    // A = J J^T (+ compliance on half the trials): J's rows touch a few nearby columns, so A is
    // banded; its block profile is read off A.
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n, n + 6);
    for (int r = 0; r < n; ++r) {
      const int reach = 2 + static_cast<int>(rng() % 5);
      for (int c = std::max(0, r - reach); c < std::min(n + 6, r + 4); ++c) J(r, c) = u(rng);
    }
    Eigen::MatrixXd A = J * J.transpose();
    if (trial % 2) A.diagonal().array() += 1e-3;
    std::vector<int> first(blocks);
    for (int br = 0; br < blocks; ++br) {
      int f = br;
      for (int bc = 0; bc < br; ++bc) {
        if (A.block<3, 3>(3 * br, 3 * bc).cwiseAbs().maxCoeff() > 0.0) {
          f = bc;
          break;
        }
      }
      first[br] = f;
    }
    BlockEnvelopeLdlt ldlt;
    ldlt.Reset(first);
    for (int br = 0; br < blocks; ++br) {
      for (int bc = first[br]; bc <= br; ++bc) ldlt.At(br, bc) = A.block<3, 3>(3 * br, 3 * bc);
    }
    ASSERT_TRUE(ldlt.Factor()) << "trial " << trial;
    const Eigen::VectorXd b = Eigen::VectorXd::NullaryExpr(n, [&]() { return u(rng); });
    std::vector<Eigen::Vector3d> x(blocks);
    for (int br = 0; br < blocks; ++br) x[br] = b.segment<3>(3 * br);
    ldlt.Solve(&x);
    const Eigen::VectorXd ref = A.ldlt().solve(b);
    for (int br = 0; br < blocks; ++br) {
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(x[br][i], ref[3 * br + i], 1e-7 * (1 + std::abs(ref[3 * br + i])))
            << "trial " << trial;
      }
    }
  }
}

// An active-set round changes the rows of a few contacts: refactoring from the first changed
// block row (rows before it keep matrix and factor, the rows after it may change their profile)
// gives the full factorization's solution bit for bit.
GTEST_TEST(BlockEnvelopeLdltTest, RefactoringFromTheFirstChangedRowEqualsAFullFactorization) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int blocks = 24;
  // A chain of SPD blocks: each block row couples with the one or two before it.
  const auto make = [&](int from, std::vector<int>* first, std::vector<Eigen::Matrix3d>* lower) {
    for (int br = from; br < blocks; ++br) {
      (*first)[br] = std::max(0, br - 1 - static_cast<int>(rng() % 2));
      for (int bc = (*first)[br]; bc < br; ++bc) (*lower)[br * blocks + bc] = 0.2 * Eigen::Matrix3d::NullaryExpr([&]() { return u(rng); });
      const Eigen::Matrix3d M = Eigen::Matrix3d::NullaryExpr([&]() { return u(rng); });
      (*lower)[br * blocks + br] = M * M.transpose() + 3.0 * Eigen::Matrix3d::Identity();
    }
  };
  const auto fill = [&](const std::vector<int>& first, const std::vector<Eigen::Matrix3d>& lower, int from,
                        BlockEnvelopeLdlt* ldlt) {
    ldlt->ResetFrom(first, from);
    for (int br = from; br < blocks; ++br) {
      for (int bc = first[br]; bc <= br; ++bc) ldlt->At(br, bc) = lower[br * blocks + bc];
    }
  };
  std::vector<int> first(blocks);
  std::vector<Eigen::Matrix3d> lower(blocks * blocks, Eigen::Matrix3d::Zero());
  make(0, &first, &lower);
  BlockEnvelopeLdlt partial;
  fill(first, lower, 0, &partial);
  ASSERT_TRUE(partial.Factor());
  for (const int from : {17, 5, 23, 0}) {
    make(from, &first, &lower);  // rows from `from` on change (values and profile)
    fill(first, lower, from, &partial);
    ASSERT_TRUE(partial.Factor(from));
    BlockEnvelopeLdlt full;
    fill(first, lower, 0, &full);
    ASSERT_TRUE(full.Factor());
    std::vector<Eigen::Vector3d> a(blocks), b(blocks);
    for (int br = 0; br < blocks; ++br) a[br] = b[br] = Eigen::Vector3d(u(rng), u(rng), u(rng));
    partial.Solve(&a);
    full.Solve(&b);
    for (int br = 0; br < blocks; ++br) EXPECT_EQ(a[br], b[br]) << "from " << from << " block " << br;
  }
}

GTEST_TEST(BlockEnvelopeLdltTest, RefusesAMatrixThatIsNotPositiveDefinite) {
  BlockEnvelopeLdlt ldlt;
  ldlt.Reset({0, 0});
  ldlt.At(0, 0) = Eigen::Matrix3d::Identity();
  ldlt.At(1, 0) = 2.0 * Eigen::Matrix3d::Identity();
  ldlt.At(1, 1) = Eigen::Matrix3d::Identity();  // eigenvalues 3 and -1 (three times each)
  EXPECT_FALSE(ldlt.Factor());
}

}  // namespace
}  // namespace virep::dlo::internal
