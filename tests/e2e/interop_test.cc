// The wire is standard DDS-RTPS with plain IDL types: an Eclipse Cyclone DDS participant (a C
// program, its type from Cyclone's idlc on the same IDL) discovers the scene-frame topic of a
// running virep-server session and reads its frames, states included.
#include <gtest/gtest.h>

#include "tests/e2e/process.h"
#include "tests/utilities/paper_demo.h"
#include "tests/utilities/temp_files.h"

namespace virep {
namespace {

using testing::Process;

GTEST_TEST(InteropTest, CycloneDdsReadsTheSceneFramesOfALiveSession) {
  const std::string domain = std::to_string(100 + (::getpid() + 71) % 100);
  const std::string db = testing::FreshTempDb("interop");
  Process server({VIREP_SERVER, "--db", db, "--domain", domain}, db + ".server.log");
  ASSERT_TRUE(server.WaitFor("virep-server ready", 20)) << server.Output();
  // 12 s of reading while the paper demonstration (about 14 s) is taught.
  Process cyclone({CYCLONE_READER, domain, "12", "100"}, db + ".cyclone.log");
  ASSERT_TRUE(cyclone.WaitFor("cyclone reader ready", 20)) << cyclone.Output();
  Process teach({VIREP_TEACH, "--no-view", "--device", "replay:" + testing::SourcePath("deploy/demos/paper-fig4.csv"), "--scene",
                 testing::SourcePath("deploy/scenes/paper-fig4.json"), "--domain", domain, "--quiet"},
                db + ".teach.log");
  EXPECT_EQ(cyclone.Wait(60), 0) << cyclone.Output();
  const std::string out = cyclone.Output();
  EXPECT_NE(out.find("nodes 2"), std::string::npos) << out;  // The rigid RLO's two end points.
  EXPECT_EQ(out.find("recording 0 "), std::string::npos) << out;  // Frames of the demonstration.
  EXPECT_EQ(teach.Wait(60), 0) << teach.Output();
  server.Signal(SIGTERM);
  EXPECT_EQ(server.Wait(20), 0);
}

}  // namespace
}  // namespace virep
