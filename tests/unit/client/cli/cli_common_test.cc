#include "client/cli/cli_common.h"

#include <gtest/gtest.h>

namespace virep::cli {
namespace {

// The one map, code by code: bad input is 2, everything else that fails is 1.
GTEST_TEST(CliCommonTest, ExitCodesFollowTheOneMap) {
  EXPECT_EQ(ExitCode(Status::Ok()), kOk);
  EXPECT_EQ(ExitCode(Status::InvalidArgument("x")), kUsage);
  EXPECT_EQ(ExitCode(Status::NotFound("x")), kUsage);
  EXPECT_EQ(ExitCode(Status::Corruption("x")), kUsage);
  EXPECT_EQ(ExitCode(Status::IoError("disk full")), kRuntime);
  EXPECT_EQ(ExitCode(Status::Unavailable("busy")), kRuntime);
  EXPECT_EQ(ExitCode(Status::Internal("x")), kRuntime);
  EXPECT_EQ(ExitCode(Status::ResourceExhausted("x")), kRuntime);
}

GTEST_TEST(CliCommonTest, PrintableEscapesControlsAndBoundsTheLength) {
  EXPECT_EQ(Printable("ada"), "ada");
  EXPECT_EQ(Printable("a\nb\tc\rd"), "a\\nb\\tc\\rd");
  EXPECT_EQ(Printable(std::string("\x1b[31m\x7f\0z", 8)), "\\x1b[31m\\x7f\\x00z");
  EXPECT_EQ(Printable("h\xc3\xa9"), "h\xc3\xa9");  // UTF-8 passes.
  EXPECT_EQ(Printable(std::string(300, 'x'), 10), "xxxxxxxxxx... (300 bytes)");
}

GTEST_TEST(CliCommonTest, FiniteRangeRefusesNanInfAndOutOfRange) {
  const CLI::Validator v = FiniteRange(0.0, 1.0);
  for (std::string ok : {"0", "1", "0.5", "1e-3"}) EXPECT_EQ(v(ok), "") << ok;
  for (std::string bad : {"nan", "inf", "-0.1", "1.0001", "x", ""}) EXPECT_NE(v(bad), "") << bad;
}

}  // namespace
}  // namespace virep::cli
