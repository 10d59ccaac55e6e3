#include "server/admission.h"

#include <gtest/gtest.h>

#include "common/io/file.h"
#include "tests/utilities/paper_demo.h"

namespace virep::server {
namespace {

io::LoadedScene ElasticPaperScene(int segments) {
  std::string json = io::ReadFile(testing::SourcePath("deploy/scenes/paper-fig4-elastic.json"), 1 << 26).value();
  const std::string key = "\"segments\":";
  const size_t at = json.find(key);
  EXPECT_NE(at, std::string::npos);
  const size_t end = json.find_first_of(",}", at);
  json.replace(at + key.size(), end - at - key.size(), " " + std::to_string(segments));
  return io::ParseScene(json, "scene").value();
}

GTEST_TEST(AdmissionTest, TheDefaultBudgetIsHalfTheMachinesCoresAndAGivenOneIsKept) {
  EXPECT_DOUBLE_EQ(CpuBudget(-1.0, 2), 1.0);
  EXPECT_DOUBLE_EQ(CpuBudget(-1.0, 16), 8.0);
  EXPECT_DOUBLE_EQ(CpuBudget(-1.0, 0), 0.5);  // hardware_concurrency() may not know: one core
  EXPECT_DOUBLE_EQ(CpuBudget(0.0, 2), 0.0);   // no limit
  EXPECT_DOUBLE_EQ(CpuBudget(3.5, 2), 3.5);
}

GTEST_TEST(AdmissionTest, ASessionTakesAThousandStepsASecondAndTheLoopsWork) {
  EXPECT_DOUBLE_EQ(SessionCores(1e-4), 0.18);
  EXPECT_DOUBLE_EQ(SessionCores(2e-4), 2 * SessionCores(1e-4));
  EXPECT_DOUBLE_EQ(SessionCores(0.0), 0.0);
}

// Open sessions hold their estimates, or what the server was measured to take when that is
// more; a new session fits while the sum, its own cost included, stays within the budget.
GTEST_TEST(AdmissionTest, ASessionFitsWhileAllSessionsStayWithinTheBudget) {
  EXPECT_DOUBLE_EQ(TakenCores(3, 0.6, 0.4), 0.6);
  EXPECT_DOUBLE_EQ(TakenCores(3, 0.6, 0.9), 0.9);  // costlier than estimated
  EXPECT_DOUBLE_EQ(TakenCores(0, 0.0, 0.2), 0.0);  // nothing to protect
  EXPECT_TRUE(Fits(1.0, 0.6, 0.4));
  EXPECT_FALSE(Fits(1.0, 0.6, 0.41));
  EXPECT_FALSE(Fits(1.0, 0.0, 1.2));  // a session the budget cannot hold at all
  EXPECT_TRUE(Fits(0.0, 50.0, 1.0));  // no limit
}

// The estimate follows the scene's work: a 50-segment cable resting on the block (51 contacts)
// costs several times a 5-segment one (about ten times the work; the bound leaves room for a
// loaded machine, measured in thread CPU time and as a median).
GTEST_TEST(AdmissionTest, TheStepIsTimedOnTheScenesOwnWork) {
  const Result<double> five = MeasureStepSeconds(ElasticPaperScene(5));
  const Result<double> fifty = MeasureStepSeconds(ElasticPaperScene(50));
  ASSERT_TRUE(five.ok() && fifty.ok());
  EXPECT_GT(*five, 0.0);
  EXPECT_LT(*fifty, 0.05);  // a step, not the whole measurement
  EXPECT_GT(*fifty, 2.0 * *five) << *fifty << " s against " << *five << " s";
}

}  // namespace
}  // namespace virep::server
