#include "common/base/status.h"

#include <gtest/gtest.h>

#include "common/base/check.h"

namespace virep {
namespace {

GTEST_TEST(StatusTest, OkIsCheapAndErrorsCarryCodeAndMessage) {
  EXPECT_TRUE(Status::Ok().ok());
  EXPECT_EQ(Status::Ok().ToString(), "OK");
  const Status s = Status::InvalidArgument("bad thing");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.ToString(), "InvalidArgument: bad thing");
  EXPECT_EQ(s.WithContext("file.json").message(), "file.json: bad thing");
}

GTEST_TEST(ResultTest, ValueOrStatus) {
  Result<int> good = 3;
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, 3);
  Result<int> bad = Status::NotFound("nope");
  EXPECT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kNotFound);
  EXPECT_THROW(bad.value(), std::exception);
  // An OK status is not a value: it becomes an internal error instead of a silent success.
  Result<int> confused = Status::Ok();
  EXPECT_FALSE(confused.ok());
  EXPECT_EQ(confused.status().code(), StatusCode::kInternal);
}

GTEST_TEST(CheckTest, ThrowUnlessNamesConditionAndValues) {
  try {
    const int n = 7;
    VIREP_THROW_UNLESS(n < 3, "n=" << n);
    FAIL() << "did not throw";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("n < 3"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("n=7"), std::string::npos);
  }
}

}  // namespace
}  // namespace virep
