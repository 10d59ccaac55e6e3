// The whole haptic tick does not allocate in steady state: the teaching session's step (DLO
// step, contact detection, classification, selection, trace), the state formatted for the
// recorder and the recorder push, over the whole paper demonstration with contacts coming and
// going, for the rigid proxy, the kinematic RLO and a 50-segment elastic cable. Counted by
// replacing the global operator new in this test binary; only the haptic thread counts (the
// recorder's writer thread allocates freely, as it may).
#if defined(__GNUC__) && !defined(__clang__)
// GCC pairs gtest's inlined `new` with the standard allocator and flags our malloc/free-based
// replacement as mismatched; the replacement pairs them itself.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "common/io/scene_io.h"
#include "common/teach/pipeline.h"
#include "storage/recorder.h"
#include "storage/sqlite/sqlite_store.h"
#include "tests/utilities/paper_demo.h"
#include "tests/utilities/temp_files.h"

namespace {
std::atomic<long> g_allocations{0};
thread_local bool t_counting = false;
// A place to break on in a debugger when the test fails.
[[gnu::noinline]] void CountAllocation() { g_allocations.fetch_add(1, std::memory_order_relaxed); }
}  // namespace

void* operator new(std::size_t size) {
  if (t_counting) CountAllocation();
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace virep::teach {
namespace {

world::Scene WithSegments(const world::Scene& s, int segments) {
  world::DloSpec spec = s.dlo();
  spec.segments = segments;
  return world::Scene::Make(s.name(), s.gravity(), s.objects(), spec).value();
}

void CopyPose(const geometry::Pose& X, double* out) {
  const auto q = geometry::QuaternionWxyz(X);
  for (int i = 0; i < 3; ++i) out[i] = X.translation()[i];
  for (int i = 0; i < 4; ++i) out[3 + i] = q[i];
}

// Returns the allocations counted over every tick after the first.
long CountTickAllocations(const world::Scene& scene, long* contacts) {
  const Demonstration demo = testing::MakePaperDemo();
  auto session = TeachingSession::Create(scene, "", ReplayOptions(demo, {})).value();
  const std::string db = testing::FreshTempDb("tick-alloc");
  auto control = storage::OpenSqliteStore(db).value();
  storage::NewDemonstration nd;
  nd.scene_id = control->PutScene("s", "{}", "sha").value();
  const std::int64_t id = control->CreateDemonstration(nd).value();
  auto recorder = storage::Recorder::Start(storage::OpenSqliteStore(db).value(), {16384, 0.01}).value();
  storage::RecorderStream* stream = recorder->AddStream(id).value();
  storage::RecordedSample rec;
  long allocations = 0;
  *contacts = 0;
  for (size_t i = 0; i < demo.samples.size(); ++i) {
    const DemoSample& s = demo.samples[i];
    t_counting = i > 0;
    const TeachOutput out = session->Step(TeachInput{s.t, s.X_WD, s.grip});
    rec.seq = out.index;
    rec.t = s.t;
    CopyPose(out.dlo.input_rejected ? session->dlo_state().X_WD_last : s.X_WD, rec.device);
    CopyPose(session->dlo_state().X_WG, rec.proxy);
    for (int k = 0; k < 3; ++k) rec.wrench[k] = out.dlo.device.force[k], rec.wrench[3 + k] = out.dlo.device.torque[k];
    contact::FormatState(*out.state, rec.state, sizeof(rec.state));
    stream->Push(rec);
    t_counting = false;
    allocations += g_allocations.exchange(0);
    *contacts += static_cast<long>(out.state->contacts.size());
  }
  EXPECT_TRUE(recorder->Finish(stream, storage::DemoStatus::kComplete, 1.0).ok());
  return allocations;
}

class TickAllocationTest : public ::testing::Test {
 protected:
  static io::LoadedScene Load(const char* path) { return io::ReadSceneFile(testing::SourcePath(path)).value(); }
};

TEST_F(TickAllocationTest, RigidProxy) {
  long contacts = 0;
  EXPECT_EQ(CountTickAllocations(Load("deploy/scenes/paper-fig4.json").scene, &contacts), 0);
  EXPECT_GT(contacts, 5000) << "the demonstration should touch the objects";
}

TEST_F(TickAllocationTest, KinematicRlo) {
  long contacts = 0;
  EXPECT_EQ(CountTickAllocations(Load("deploy/scenes/paper-fig4-kinematic.json").scene, &contacts), 0);
  EXPECT_GT(contacts, 5000);
}

TEST_F(TickAllocationTest, ElasticFiftySegments) {
  long contacts = 0;
  EXPECT_EQ(CountTickAllocations(WithSegments(Load("deploy/scenes/paper-fig4-elastic.json").scene, 50), &contacts), 0);
  EXPECT_GT(contacts, 5000);
}

}  // namespace
}  // namespace virep::teach
