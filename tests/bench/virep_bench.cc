// virep-bench: throughput and latency of the off-line pipeline on the paper's scene.
//
//   build/tests/bench/virep-bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// Baselines run side by side: BM_ContactFrameExhaustive does the same work as BM_ContactFrame
// without the broad phase (every object through the narrow phase).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>

#include "common/contact/selection.h"
#include "common/dlo/dlo.h"
#include "common/io/demo_csv.h"
#include "common/io/scene_io.h"
#include "common/teach/pipeline.h"
#include "tests/utilities/paper_demo.h"

namespace {

using namespace virep;

struct Paper {
  io::LoadedScene scene;
  teach::Demonstration demo;
  std::vector<std::vector<Eigen::Vector3d>> shapes;  // RLO nodes per sample.
};

const Paper& GetPaper() {
  static const Paper* paper = [] {
    auto scene = io::ReadSceneFile(testing::SourcePath("deploy/scenes/paper-fig4.json"));
    auto demo = io::ReadDemoFile(testing::SourcePath("deploy/demos/paper-fig4.csv"));
    if (!scene.ok() || !demo.ok()) {
      std::fprintf(stderr, "virep-bench: cannot load the paper scene or demo\n");
      std::exit(1);
    }
    auto* p = new Paper{*std::move(scene), *std::move(demo), {}};
    const dlo::DloModel model = dlo::DloModel::FromSpec(p->scene.scene.dlo()).value();
    dlo::DloState state = dlo::MakeInitialState(model, p->scene.scene.dlo().initial_gripper);
    for (const auto& s : p->demo.samples) {
      dlo::Step(model, dlo::StepInput{s.X_WD, s.grip, 1e-3}, &state);
      p->shapes.push_back(state.p_WN);
    }
    return p;
  }();
  return *paper;
}

// The whole pipeline on the shipped 1 kHz demonstration; items = samples.
void BM_AnalyzePaperDemo(benchmark::State& st) {
  const Paper& p = GetPaper();
  for (auto _ : st) {
    auto r = teach::Analyze(p.scene.scene, p.scene.sha256, p.demo, {});
    benchmark::DoNotOptimize(r);
  }
  st.SetItemsProcessed(st.iterations() * static_cast<int64_t>(p.demo.samples.size()));
  st.counters["samples/s"] = benchmark::Counter(
      static_cast<double>(st.iterations() * p.demo.samples.size()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_AnalyzePaperDemo)->Unit(benchmark::kMillisecond);

// Detection + classification + selection of one sample, cycling through every sample of the
// demonstration in order (so hysteresis state is realistic). Arg 0: all samples; Arg k > 0:
// only samples within 10 ms of the middle of run k - 1 (one state: 1 E/F,7 ... 10 V/F,1 & ...).
void BM_ContactFrame(benchmark::State& st) {
  const Paper& p = GetPaper();
  const dlo::DloModel model = dlo::DloModel::FromSpec(p.scene.scene.dlo()).value();
  contact::ContactSelector selector(p.scene.scene, model, contact::ContactParams{});
  size_t lo = 0, hi = p.shapes.size();
  if (st.range(0) > 0) {
    static const auto runs = teach::Analyze(p.scene.scene, "", p.demo, {}).value().runs;
    const auto& run = runs.at(st.range(0) - 1);
    const size_t mid = (run.first + run.last) / 2;
    lo = mid - 10;
    hi = mid + 10;
    st.SetLabel(run.state);
  }
  size_t i = lo;
  for (auto _ : st) {
    benchmark::DoNotOptimize(selector.Update(p.shapes[i]));
    if (++i == hi) i = lo;
  }
}
BENCHMARK(BM_ContactFrame)->DenseRange(0, 10)->Unit(benchmark::kMicrosecond);

// Baseline: the same narrow-phase work without the broad phase (every object, every sample).
void BM_ContactFrameExhaustive(benchmark::State& st) {
  const Paper& p = GetPaper();
  size_t i = 0;
  for (auto _ : st) {
    const auto& n = p.shapes[i];
    for (const auto& o : p.scene.scene.objects()) {
      benchmark::DoNotOptimize(geometry::SegmentToPolyhedron(n[0], n[1], o.shape, 1e9));
    }
    if (++i == p.shapes.size()) i = 0;
  }
}
BENCHMARK(BM_ContactFrameExhaustive)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
