#include "common/teach/tremor.h"

#include <gtest/gtest.h>

namespace virep::teach {
namespace {

Demonstration Still(double seconds) {
  Demonstration d;
  for (int i = 0; i < static_cast<int>(seconds * 1000); ++i) {
    d.samples.push_back(DemoSample{i * 1e-3, geometry::Pose::Identity(), true});
  }
  return d;
}

// Noise-free tremor on a still hand: per axis, amplitude within [0.1, 0.5] mm and a dominant
// frequency (from zero crossings) within 8-12 Hz; the same seed gives the same signal.
GTEST_TEST(TremorTest, AmplitudeAndFrequencyInPhysiologicalRange) {
  for (std::uint64_t seed : {1u, 2u, 3u, 4u, 5u}) {
    SCOPED_TRACE(seed);
    TremorParams p;
    p.seed = seed;
    p.noise_sigma = 0.0;
    p.angular_noise_sigma = 0.0;
    const Demonstration out = AddTremor(Still(4.0), p);
    for (int axis = 0; axis < 3; ++axis) {
      double peak = 0.0;
      int crossings = 0;
      for (size_t i = 1; i < out.samples.size(); ++i) {
        const double a = out.samples[i - 1].X_WD.translation()[axis];
        const double b = out.samples[i].X_WD.translation()[axis];
        peak = std::max(peak, std::abs(b));
        if ((a < 0) != (b < 0)) ++crossings;
      }
      EXPECT_GE(peak, 0.9 * p.min_amplitude);
      EXPECT_LE(peak, p.max_amplitude + 1e-12);
      const double frequency = crossings / 2.0 / 4.0;
      EXPECT_GE(frequency, 7.5);
      EXPECT_LE(frequency, 12.5);
    }
  }
}

GTEST_TEST(TremorTest, DeterministicPerSeedAndNoisy) {
  TremorParams p;
  const Demonstration a = AddTremor(Still(0.5), p);
  const Demonstration b = AddTremor(Still(0.5), p);
  p.seed = 99;
  const Demonstration c = AddTremor(Still(0.5), p);
  EXPECT_EQ(a.samples[100].X_WD.translation(), b.samples[100].X_WD.translation());
  EXPECT_NE(a.samples[100].X_WD.translation(), c.samples[100].X_WD.translation());
  // Orientation noise keeps rotations orthonormal.
  const Eigen::Matrix3d R = a.samples[200].X_WD.linear();
  EXPECT_NEAR((R * R.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
}

}  // namespace
}  // namespace virep::teach
