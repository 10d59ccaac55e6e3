#include "common/io/demo_csv.h"

#include <cmath>
#include <fstream>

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
  // The shipped file was written with 9 decimals in position and 12 in the quaternion (the
  // analysis contracts are on it as it is); the generator now writes exact numbers.
  for (size_t i = 0; i < shipped->samples.size(); ++i) {
    const geometry::Pose& a = shipped->samples[i].X_WD;
    const geometry::Pose& b = generated->samples[i].X_WD;
    ASSERT_LE((a.translation() - b.translation()).cwiseAbs().maxCoeff(), 5.1e-10) << i;
    ASSERT_LE((a.linear() - b.linear()).cwiseAbs().maxCoeff(), 1e-11) << i;
    ASSERT_NEAR(shipped->samples[i].t, generated->samples[i].t, 5e-7) << i;  // 6 decimals.
  }
}

// Any value the reader accepts comes back bit for bit, whatever its magnitude (a fixed-width
// buffer once cut rows with large values).
GTEST_TEST(DemoCsvTest, WrittenNumbersReadBackExactly) {
  teach::Demonstration d;
  const double values[] = {1e-300, 0.1, 1.0 / 3.0, 123456.789012345678, 1e300, -1.7976931348623157e308};
  double t = 0.0;
  for (const double v : values) {
    t = std::nextafter(t + 1e-3, 1.0);
    d.samples.push_back(teach::DemoSample{t, geometry::MakePose({v, -v, v / 7}), true});
  }
  const teach::Demonstration back = ParseDemoCsv(WriteDemoCsv(d), "exact").value();
  ASSERT_EQ(back.samples.size(), d.samples.size());
  for (size_t i = 0; i < d.samples.size(); ++i) {
    EXPECT_EQ(back.samples[i].t, d.samples[i].t);
    EXPECT_EQ(back.samples[i].X_WD.translation(), d.samples[i].X_WD.translation()) << i;
  }
}

// The stream reader takes the same files with the same messages, and hashes the same bytes.
GTEST_TEST(DemoCsvTest, TheStreamReaderAgreesWithTheParser) {
  const std::vector<std::string> texts = {
      "t,x,y,z,qw,qx,qy,qz,grip\n0,1,2,3,1,0,0,0,1\n0.001,1,2,3,1,0,0,0,0",
      "\xEF\xBB\xBF# bom\nt,x,y,z,qw,qx,qy,qz\r\n0,1,2,3,1,0,0,0\r\n",
      "", "t,x,y\n", "t,x,y,z,qw,qx,qy,qz\n", "t,x,y,z,qw,qx,qy,qz\n0,1,2,3,1,0,0,0\n0,1,2,3,1,0,0,0\n",
      "t,x,y,z,qw,qx,qy,qz\n0,1,2,3,2,0,0,0\n", std::string("t,x,y,z,qw,qx,qy,qz\n0,1,2\0,3,1,0,0,0\n", 38),
      "t,x,y,z,qw,qx,qy,qz,grip\n0,1,2,3,1,0,0,0,2\n"};
  for (size_t c = 0; c < texts.size(); ++c) {
    const std::string path = ::testing::TempDir() + "/stream-" + std::to_string(c) + ".csv";
    { std::ofstream(path, std::ios::binary) << texts[c]; }
    const Result<teach::Demonstration> whole = ParseDemoCsv(texts[c], path);
    auto reader = DemoCsvReader::Open(path).value();
    std::vector<teach::DemoSample> samples;
    Status status;
    for (teach::DemoSample s;;) {
      Result<bool> more = reader->Next(&s);
      if (!more.ok()) {
        status = more.status();
        break;
      }
      if (!*more) break;
      samples.push_back(s);
    }
    ASSERT_EQ(whole.ok(), status.ok()) << c << ": " << status.ToString() << " vs " << whole.status().ToString();
    if (!whole.ok()) {
      EXPECT_EQ(status.message(), whole.status().message()) << c;
      continue;
    }
    ASSERT_EQ(samples.size(), whole->samples.size()) << c;
    for (size_t i = 0; i < samples.size(); ++i) EXPECT_EQ(samples[i].X_WD.matrix(), whole->samples[i].X_WD.matrix());
    EXPECT_EQ(reader->sha256(), whole->sha256) << c;
    ASSERT_TRUE(reader->Rewind().ok());
    teach::DemoSample first;
    EXPECT_TRUE(reader->Next(&first).value());
    EXPECT_EQ(first.t, whole->samples[0].t);
  }
  EXPECT_EQ(DemoCsvReader::Open("/nonexistent.csv").status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace virep::io
