#include "server/scheduling.h"

#include <sched.h>

#include <thread>

#include <gtest/gtest.h>

namespace virep::server {
namespace {

// On a thread of its own: the request changes only that thread (the test's stays as it was).
GTEST_TEST(SchedulingTest, ATickThreadGetsTheShortSliceItAsksFor) {
  const auto before = CurrentSlice();
  ASSERT_TRUE(before.ok()) << before.status().ToString();
  std::thread([] {
    const Status s = RequestSlice(kTickSlice);
    ASSERT_TRUE(s.ok()) << s.ToString();
    const auto now = CurrentSlice();
    ASSERT_TRUE(now.ok()) << now.status().ToString();
    if (KernelTakesCustomSlices()) {
      EXPECT_EQ(now->count(), kTickSlice.count());
    }
  }).join();
  EXPECT_EQ(CurrentSlice().value(), *before);
}

// Beyond what the kernel grants (0.1-100 ms) it is clamped, not refused: the thread still
// gets a slice within the range.
GTEST_TEST(SchedulingTest, ASliceOutsideTheKernelsRangeIsClampedToIt) {
  if (!KernelTakesCustomSlices()) GTEST_SKIP() << "this kernel keeps no custom slice";
  std::thread([] {
    ASSERT_TRUE(RequestSlice(std::chrono::microseconds(10)).ok());
    EXPECT_EQ(CurrentSlice().value(), kMinSlice);
  }).join();
}

// Where the kernel grants it, the asking thread (and only it) becomes SCHED_FIFO at the
// priority; where it does not, the refusal says what grants it. Out of range: refused.
GTEST_TEST(SchedulingTest, ARealTimeRequestChangesOnlyItsThreadOrSaysWhatGrantsIt) {
  const ThreadPolicy before = CurrentPolicy();
  const Status allowed = CheckRealtimeAllowed(20);
  EXPECT_EQ(CurrentPolicy().policy, before.policy) << "the check ran on a thread of its own";
  std::thread([&] {
    const Status s = RequestRealtime(20);
    EXPECT_EQ(s.ok(), allowed.ok()) << s.ToString();
    if (s.ok()) {
      EXPECT_EQ(CurrentPolicy().policy, SCHED_FIFO);
      EXPECT_EQ(CurrentPolicy().priority, 20);
    } else {
      EXPECT_NE(s.message().find("CAP_SYS_NICE"), std::string::npos) << s.message();
      EXPECT_EQ(CurrentPolicy().policy, SCHED_OTHER);
    }
  }).join();
  EXPECT_EQ(CurrentPolicy().policy, before.policy);
  EXPECT_EQ(CurrentPolicy().priority, before.priority);
  for (const int p : {0, -3, kMaxTickPriority + 1}) {
    const Status s = CheckRealtimeAllowed(p);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << p;
  }
}

}  // namespace
}  // namespace virep::server
