#include "common/exec/feature.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace virep::exec {
namespace {

// S over 30 mm of travel sampled every 0.03 mm (a 0.03 m/s search read at 1 kHz), with noise.
struct Signal {
  std::vector<double> lambda, s;
};

Signal Make(double lambda0, double a, double b, double c, double noise) {
  Signal out;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, noise);
  for (int i = 0; i < 1000; ++i) {
    const double l = 3e-5 * i, u = l - lambda0;
    out.lambda.push_back(l);
    out.s.push_back(0.1 + (u < 0 ? a * u : c + b * u) + n(rng));
  }
  return out;
}

FeatureFit Fit(const Signal& x) { return FitFeature(x.lambda, x.s, 1e-3, 0.1); }

// A contact coming at 12 mm: a kink from level to 2000 N/m, found where it is.
GTEST_TEST(FeatureTest, AKinkIsFoundWhereTheSlopeChanges) {
  const Signal x = Make(0.012, 0.0, 2000.0, 0.0, 0.003);
  const FeatureFit f = Fit(x);
  ASSERT_TRUE(f.ok);
  EXPECT_EQ(f.shape, "kink");
  EXPECT_NEAR(f.lambda0 + f.d, 0.012, 0.8e-3);
  EXPECT_NEAR(f.b, 2000.0, 100.0);
  EXPECT_NEAR(f.a, 0.0, 20.0);
  EXPECT_LT(f.rss, 0.1 * f.rss_line);
  EXPECT_TRUE(ExpectedSigns(f, "rise"));
  EXPECT_FALSE(ExpectedSigns(f, "unload"));  // A load that grows is no release.
}

// A snap: a level change of 0.5 N at 8 mm is a step of that height.
GTEST_TEST(FeatureTest, AStepIsItsLevelChange) {
  const Signal x = Make(0.008, 0.0, 0.0, 0.5, 0.003);
  const FeatureFit f = Fit(x);
  ASSERT_TRUE(f.ok);
  EXPECT_EQ(f.shape, "step");
  EXPECT_NEAR(f.c, 0.5, 0.02);
  EXPECT_NEAR(f.lambda0, 0.008, 0.8e-3);
  EXPECT_TRUE(ExpectedSigns(f, "rise"));
  const Signal down = Make(0.008, 0.0, 0.0, -0.5, 0.003);
  EXPECT_FALSE(ExpectedSigns(Fit(down), "rise"));
}

// A release: the load goes at 1500 N/m, then nothing changes.
GTEST_TEST(FeatureTest, AReleaseLevelsOff) {
  const Signal x = Make(0.004, 1500.0, 0.0, 0.0, 0.003);
  const FeatureFit f = Fit(x);
  ASSERT_TRUE(f.ok);
  EXPECT_EQ(f.shape, "kink");
  EXPECT_NEAR(f.a, 1500.0, 100.0);
  EXPECT_TRUE(ExpectedSigns(f, "unload"));
  EXPECT_FALSE(ExpectedSigns(f, "rise"));
}

// Noise on a level: the template explains little more than one line; too few samples: no fit.
GTEST_TEST(FeatureTest, NoTransitionNoFeature) {
  const Signal x = Make(0.01, 0.0, 0.0, 0.0, 0.003);
  const FeatureFit f = Fit(x);
  ASSERT_TRUE(f.ok);
  EXPECT_GT(f.rss, 0.9 * f.rss_line);
  EXPECT_NE(f.shape, "step");
  EXPECT_FALSE(FitFeature({0.0, 1e-3, 2e-3}, {0.0, 0.0, 1.0}, 1e-3, 0.1).ok);
  EXPECT_FALSE(ExpectedSigns(FeatureFit{}, "rise"));
}

}  // namespace
}  // namespace virep::exec
