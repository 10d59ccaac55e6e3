#include "storage/recorder.h"

#include <unistd.h>

#include <thread>

#include <gtest/gtest.h>

#include "tests/utilities/temp_files.h"

#include "storage/sqlite/sqlite_store.h"

namespace virep::storage {
namespace {

std::string TempDb(const std::string& name) { return testing::FreshTempDb(name); }

std::int64_t NewRecording(Store& s) {
  NewDemonstration d;
  d.scene_id = s.PutScene("scene", "{}", "sha").value();
  d.status = DemoStatus::kRecording;
  return s.CreateDemonstration(d).value();
}

RecordedSample Sample(std::int64_t seq) {
  RecordedSample r;
  r.seq = seq;
  r.t = seq * 1e-3;
  r.device[0] = 0.001 * seq;
  r.SetState(seq % 2 ? "V/F,1 & E/F,2 & E/F,5" : "N");
  return r;
}

GTEST_TEST(RecorderTest, RecordsEverySampleInOrderAndFinishes) {
  const std::string path = TempDb("rec");
  auto control = OpenSqliteStore(path).value();
  const std::int64_t demo = NewRecording(*control);
  auto recorder = Recorder::Start(OpenSqliteStore(path).value(), {1024, 0.01}).value();
  RecorderStream* stream = recorder->AddStream(demo).value();
  for (int i = 0; i < 3000; ++i) {
    while (!stream->Push(Sample(i))) std::this_thread::sleep_for(std::chrono::microseconds(100));
    if (i % 200 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  StreamStats stats;
  ASSERT_TRUE(recorder->Finish(stream, DemoStatus::kComplete, 2e9, &stats).ok());
  EXPECT_EQ(stats.committed, 3000u);
  EXPECT_GT(stats.batches, 1u);
  EXPECT_LE(stats.ring_high_water, 1024u);
  const auto rows = control->GetSamples(demo).value();
  ASSERT_EQ(rows.size(), 3000u);
  for (size_t i = 0; i < rows.size(); ++i) ASSERT_EQ(rows[i].seq, static_cast<std::int64_t>(i));
  EXPECT_EQ(rows[1].state, "V/F,1 & E/F,2 & E/F,5");
  EXPECT_EQ(control->GetDemonstration(demo).value().status, DemoStatus::kComplete);
}

GTEST_TEST(RecorderTest, UnknownOrFinishedDemonstrationIsRefused) {
  auto recorder = Recorder::Start(OpenSqliteStore(":memory:").value(), {16, 10.0}).value();
  EXPECT_EQ(recorder->AddStream(12345).status().code(), StatusCode::kNotFound);
}

GTEST_TEST(RecorderTest, RingOverflowIsCountedNeverBlocks) {
  const std::string path = TempDb("overflow");
  auto control = OpenSqliteStore(path).value();
  const std::int64_t demo = NewRecording(*control);
  auto recorder = Recorder::Start(OpenSqliteStore(path).value(), {16, 10.0}).value();
  RecorderStream* stream = recorder->AddStream(demo).value();
  int accepted = 0;
  for (int i = 0; i < 100; ++i) accepted += stream->Push(Sample(i));
  EXPECT_EQ(accepted, 16);
  StreamStats stats;
  ASSERT_TRUE(recorder->Finish(stream, DemoStatus::kComplete, 2e9, &stats).ok());
  EXPECT_EQ(stats.dropped, 84u);
  EXPECT_EQ(stats.committed, 16u);
  EXPECT_EQ(stats.ring_high_water, 16u);
}

// Disk full: the stream stops with an error, the committed samples stay, the demonstration is
// interrupted.
GTEST_TEST(RecorderTest, DiskFullStopsTheRecordingCleanly) {
  const std::string path = TempDb("recfull");
  auto control = OpenSqliteStore(path).value();
  const std::int64_t demo = NewRecording(*control);
  SqliteOptions capped;
  capped.max_page_count = 120;  // ~480 kB: some batches fit, then the "disk" is full.
  auto recorder = Recorder::Start(OpenSqliteStore(path, capped).value(), {4096, 0.005}).value();
  RecorderStream* stream = recorder->AddStream(demo).value();
  for (int i = 0; i < 200000 && !stream->failed(); ++i) {
    while (!stream->Push(Sample(i)) && !stream->failed()) std::this_thread::sleep_for(std::chrono::microseconds(200));
    if (i % 20 == 0) std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  ASSERT_TRUE(stream->failed());
  StreamStats stats;
  const Status st = recorder->Finish(stream, DemoStatus::kComplete, 2e9, &stats);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("stopped"), std::string::npos);
  const DemoInfo info = control->GetDemonstration(demo).value();
  EXPECT_EQ(info.status, DemoStatus::kInterrupted);
  EXPECT_EQ(static_cast<std::uint64_t>(info.num_samples), stats.committed);
  EXPECT_GT(stats.committed, 0u);
  EXPECT_TRUE(control->CheckIntegrity().ok());
}

GTEST_TEST(RecordedSampleTest, LongStatesAreCutAndMarked) {
  RecordedSample r;
  r.SetState(std::string(300, 'x').c_str());
  EXPECT_EQ(std::string(r.state).size(), sizeof(r.state) - 1);
  EXPECT_EQ(std::string(r.state).back(), '~');
}

}  // namespace
}  // namespace virep::storage
