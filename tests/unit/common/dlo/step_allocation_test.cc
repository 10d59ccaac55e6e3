// The haptic frame does not allocate in steady state: after the first frame in a scene, a whole
// demonstration of the paper scene with a 50-segment elastic cable (contacts coming and going,
// the active set changing) runs without one heap allocation inside Step(). Counted by replacing
// the global operator new in this test binary only.
#if defined(__GNUC__) && !defined(__clang__)
// GCC pairs gtest's inlined `new` with the standard allocator and flags our malloc/free-based
// replacement as mismatched; the replacement pairs them itself.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "common/dlo/dlo.h"
#include "common/io/scene_io.h"
#include "tests/utilities/paper_demo.h"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
// A place to break on in a debugger when the test fails.
[[gnu::noinline]] void CountAllocation() { g_allocations.fetch_add(1, std::memory_order_relaxed); }
}  // namespace

void* operator new(std::size_t size) {
  if (g_counting.load(std::memory_order_relaxed)) CountAllocation();
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace virep::dlo {
namespace {

GTEST_TEST(StepAllocationTest, PaperDemonstrationWithAnElasticCableDoesNotAllocate) {
  auto file = io::ReadSceneFile(testing::SourcePath("deploy/scenes/paper-fig4-elastic.json"));
  ASSERT_TRUE(file.ok()) << file.status().message();
  world::DloSpec spec = file->scene.dlo();
  spec.segments = 50;
  const world::Scene scene =
      world::Scene::Make("paper_elastic", file->scene.gravity(), file->scene.objects(), spec).value();
  const DloModel model = DloModel::FromSpec(scene.dlo()).value();
  const teach::Demonstration demo = testing::MakePaperDemo();
  DloState state = MakeInitialState(model, scene.dlo().initial_gripper);
  Step(model, StepInput{demo.samples[0].X_WD, demo.samples[0].grip, 1e-3, &scene}, &state);
  long contacts = 0, allocations = 0;
  for (size_t i = 1; i < demo.samples.size(); ++i) {
    const auto& sample = demo.samples[i];
    g_counting = true;
    const StepOutput out = Step(model, StepInput{sample.X_WD, sample.grip, 1e-3, &scene}, &state);
    g_counting = false;
    allocations += g_allocations.exchange(0);
    contacts += out.contacts;
  }
  EXPECT_GT(contacts, 10000) << "the demonstration should touch the objects";
  EXPECT_EQ(allocations, 0);
}

}  // namespace
}  // namespace virep::dlo
