// Test helpers: Eigen comparisons that print both values.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>

namespace virep::testing {

::testing::AssertionResult CompareVectors(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                          double tolerance);

}  // namespace virep::testing
