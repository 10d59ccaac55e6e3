#include "tests/utilities/compare.h"

#include <sstream>

namespace virep::testing {

::testing::AssertionResult CompareVectors(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                          double tolerance) {
  const double err = (a - b).cwiseAbs().maxCoeff();
  if (err <= tolerance) return ::testing::AssertionSuccess();
  std::ostringstream s;
  s << "[" << a.transpose() << "] vs [" << b.transpose() << "]: max error " << err << " > "
    << tolerance;
  return ::testing::AssertionFailure() << s.str();
}

}  // namespace virep::testing
