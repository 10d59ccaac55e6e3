#include "common/io/demo_csv.h"

#include <gtest/gtest.h>

#include "tests/utilities/paper_demo.h"

namespace virep::io {
namespace {

const std::string kHeader = "t,x,y,z,qw,qx,qy,qz\n";
constexpr char kWithNul[] = "t,x,y,z,qw,qx,qy,qz\n0,0,0,0,1,0,0,0\0\n";

GTEST_TEST(DemoCsvTest, ParsesGripExtraColumnsCommentsAndCrLf) {
  const std::string text =
      "# a comment\n"
      "t,x,y,z,qw,qx,qy,qz,grip,fx,state\r\n"
      "0.000,0.1,0.2,0.3,1,0,0,0,1,0.5,N\r\n"
      "\n"
      "0.001,0.1,0.2,0.3,0.7071067811865476,0,0,0.7071067811865476,0,0.5,E/F 7\n";
  Result<teach::Demonstration> d = ParseDemoCsv(text, "d.csv");
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  ASSERT_EQ(d->samples.size(), 2u);
  EXPECT_TRUE(d->samples[0].grip);
  EXPECT_FALSE(d->samples[1].grip);
  EXPECT_NEAR((d->samples[1].X_WD.linear() * Eigen::Vector3d::UnitX()).y(), 1.0, 1e-12);
  EXPECT_EQ(d->sha256.size(), 64u);
}

GTEST_TEST(DemoCsvTest, BadInputNamesFileAndLine) {
  struct Case {
    std::string text;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {"", "empty file"},
      {"# only a comment\n", "empty file"},
      {kHeader, "no samples"},
      {"t,x,y,z\n0,0,0,0\n", "d.csv:1: header"},
      {"t,x,y,z,qw,qx,qz,qy\n", "d.csv:1: header column 7"},
      {kHeader + "0,0,0,0,1,0,0\n", "d.csv:2: expected 8 fields"},
      {kHeader + "0,0,nan,0,1,0,0,0\n", "d.csv:2: column y is not finite"},
      {kHeader + "0,0,0,inf,1,0,0,0\n", "d.csv:2: column z is not finite"},
      {kHeader + "0,0,0,0,1,0,0,0\n0.001,0,0,0,2,0,0,0\n", "d.csv:3: quaternion"},
      {kHeader + "0,0,0,0,0,0,0,0\n", "d.csv:2: quaternion"},
      {kHeader + "0.5,0,0,0,1,0,0,0\n0.5,0,0,0,1,0,0,0\n", "d.csv:3: t must increase"},
      {kHeader + "0.5,0,0,0,1,0,0,0\n0.4,0,0,0,1,0,0,0\n", "d.csv:3: t must increase"},
      {kHeader + "0,0,0,abc,1,0,0,0\n", "d.csv:2: column z: not a number"},
      {kHeader + "0,0,0,1e5x,1,0,0,0\n", "not a number"},
      {"t,x,y,z,qw,qx,qy,qz,grip\n0,0,0,0,1,0,0,0,2\n", "d.csv:2: column grip"},
      {std::string(kWithNul, sizeof(kWithNul) - 1), "NUL"},
  };
  for (const Case& c : cases) {
    Result<teach::Demonstration> d = ParseDemoCsv(c.text, "d.csv");
    ASSERT_FALSE(d.ok()) << c.text;
    EXPECT_EQ(d.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(d.status().message().find(c.expect), std::string::npos)
        << "expected \"" << c.expect << "\" in: " << d.status().message();
  }
}

GTEST_TEST(DemoCsvTest, WriteThenReadRoundTrips) {
  const teach::Demonstration demo = testing::MakePaperDemo();
  Result<teach::Demonstration> back = ParseDemoCsv(WriteDemoCsv(demo), "rt.csv");
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->samples.size(), demo.samples.size());
  for (size_t i = 0; i < demo.samples.size(); i += 97) {
    EXPECT_NEAR(back->samples[i].t, demo.samples[i].t, 1e-9);
    EXPECT_LT((back->samples[i].X_WD.matrix() - demo.samples[i].X_WD.matrix()).norm(), 1e-8);
  }
}

// The shipped demonstration is exactly what the generator writes (so it can be regenerated).
GTEST_TEST(DemoCsvTest, ShippedPaperDemoMatchesTheGenerator) {
  Result<teach::Demonstration> shipped = ReadDemoFile(testing::SourcePath("deploy/demos/paper-fig4.csv"));
  ASSERT_TRUE(shipped.ok()) << shipped.status().ToString();
  Result<teach::Demonstration> generated = ParseDemoCsv(WriteDemoCsv(testing::MakePaperDemo()), "gen");
  ASSERT_TRUE(generated.ok());
  ASSERT_EQ(shipped->samples.size(), generated->samples.size());
  for (size_t i = 0; i < shipped->samples.size(); ++i) {
    ASSERT_EQ(shipped->samples[i].X_WD.matrix(), generated->samples[i].X_WD.matrix()) << i;
  }
}

}  // namespace
}  // namespace virep::io
