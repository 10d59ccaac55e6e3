// virep-bench: throughput and latency of the off-line pipeline on the paper's scene.
//
//   build/tests/bench/virep-bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// Baselines run side by side: BM_ContactFrameExhaustive does the same work as BM_ContactFrame
// without the broad phase (every object through the narrow phase).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "common/contact/selection.h"
#include "common/dlo/dlo.h"
#include "common/geometry/segment_distance.h"
#include "common/io/demo_csv.h"
#include "common/io/scene_io.h"
#include "common/teach/pipeline.h"
#include "storage/recorder.h"
#include "storage/sqlite/sqlite_store.h"
#include "tests/utilities/paper_demo.h"

#include <sqlite3.h>
#include <unistd.h>

#include <atomic>
#include <thread>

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
    auto session = teach::TeachingSession::Create(p->scene.scene, "", teach::ReplayOptions(p->demo, {})).value();
    for (const auto& s : p->demo.samples) {
      session->Step(teach::TeachInput{s.t, s.X_WD, s.grip});
      p->shapes.push_back(session->dlo_state().p_WN);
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
    st.SetLabel(run.state.ToString());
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

// Narrow phase alone, side by side: exact search on the faces the segment is above (kAuto on
// the paper's boxes) vs GJK (FCL/libccd) first. Every RLO pose of the demonstration against
// every object within 2 cm (the pairs a broad phase lets through).
void NarrowPhase(benchmark::State& st, geometry::NarrowPhase mode) {
  const Paper& p = GetPaper();
  size_t i = 0;
  for (auto _ : st) {
    const auto& n = p.shapes[i];
    for (const auto& o : p.scene.scene.objects()) {
      benchmark::DoNotOptimize(geometry::SegmentToPolyhedron(n[0], n[1], o.shape, 0.02, mode));
    }
    if (++i == p.shapes.size()) i = 0;
  }
}
void BM_NarrowPhaseExact(benchmark::State& st) { NarrowPhase(st, geometry::NarrowPhase::kAuto); }
void BM_NarrowPhaseGjk(benchmark::State& st) { NarrowPhase(st, geometry::NarrowPhase::kGjk); }
BENCHMARK(BM_NarrowPhaseExact)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NarrowPhaseGjk)->Unit(benchmark::kMicrosecond);

// ---- DLO simulation ------------------------------------------------------------------------

// One 1 ms frame of a free elastic cable (0.5 m, the paper's material) held by the coupled
// gripper, which sways sideways; default solver (direct, 1 substep x 1 Newton step).
void DloFrame(benchmark::State& st, const dlo::ElasticOptions& options) {
  world::DloSpec spec;
  spec.model = "elastic";
  spec.length = 0.5;
  spec.radius = 0.004;
  spec.density = 1100;
  spec.youngs_modulus = 5e7;
  spec.segments = static_cast<int>(st.range(0));
  spec.grasp = spec.length;
  const dlo::DloModel model = dlo::DloModel::FromSpec(spec, options).value();
  const world::Scene free_space = world::Scene::Make("free", {0, 0, -9.81}, {}, spec).value();
  dlo::DloState state = dlo::MakeInitialState(model, geometry::Pose::Identity());
  long i = 0;
  // Per-frame p50/p99 as counters: the work per frame is constant, so p99 / p50 is the timing
  // jitter of the machine, the baseline for BM_HapticTick's p99.
  std::vector<double> frames;
  frames.reserve(1 << 16);
  for (auto _ : st) {
    const geometry::Pose X = geometry::MakePose({0, 0.05 * std::sin(0.005 * i++), 0});
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(dlo::Step(model, dlo::StepInput{X, true, 1e-3, &free_space}, &state));
    if (frames.size() < frames.capacity()) {
      frames.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    }
  }
  std::sort(frames.begin(), frames.end());
  if (!frames.empty()) {
    st.counters["p50_us"] = frames[frames.size() / 2];
    st.counters["p99_us"] = frames[std::min(frames.size() - 1, frames.size() * 99 / 100)];
  }
}
void BM_DloFrame(benchmark::State& st) { DloFrame(st, {}); }
// Baseline side by side: Gauss-Seidel XPBD at the budget it used before the direct solver
// (20 substeps x 1 sweep; it does not converge for stiff rods at 50 segments, see decisions).
void BM_DloFrameGaussSeidel(benchmark::State& st) {
  dlo::ElasticOptions o;
  o.solver = dlo::RodSolver::kGaussSeidel;
  o.substeps = 20;
  DloFrame(st, o);
}
BENCHMARK(BM_DloFrame)->Arg(20)->Arg(50)->Arg(100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DloFrameGaussSeidel)->Arg(20)->Arg(50)->Arg(100)->Unit(benchmark::kMicrosecond);

// One full haptic tick of the paper scene with a 50-segment elastic cable replaying the paper's
// demonstration: simulation with contacts + contact detection and classification + wrench.
// Reports the p99 of the tick over the demonstration as a counter.
void BM_HapticTick(benchmark::State& st) {
  auto scene = io::ReadSceneFile(testing::SourcePath("deploy/scenes/paper-fig4-elastic.json")).value();
  world::DloSpec spec = scene.scene.dlo();
  spec.segments = 50;
  auto objects = scene.scene.objects();
  const world::Scene s50 = world::Scene::Make("paper_elastic", scene.scene.gravity(), objects, spec).value();
  const dlo::DloModel model = dlo::DloModel::FromSpec(s50.dlo()).value();
  const Paper& p = GetPaper();
  dlo::DloState state = dlo::MakeInitialState(model, s50.dlo().initial_gripper);
  contact::ContactSelector selector(s50, model, contact::ContactParams{});
  std::vector<double> ticks;
  ticks.reserve(p.demo.samples.size());
  size_t i = 0;
  for (auto _ : st) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto& sample = p.demo.samples[i];
    const dlo::StepOutput out = dlo::Step(model, dlo::StepInput{sample.X_WD, sample.grip, 1e-3, &s50}, &state);
    benchmark::DoNotOptimize(out);
    benchmark::DoNotOptimize(selector.Update(state.p_WN));
    ticks.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    if (++i == p.demo.samples.size()) {
      i = 0;
      state = dlo::MakeInitialState(model, s50.dlo().initial_gripper);
      selector.Reset();
    }
  }
  std::sort(ticks.begin(), ticks.end());
  st.counters["p50_us"] = ticks[ticks.size() / 2];
  st.counters["p99_us"] = ticks[std::min(ticks.size() - 1, ticks.size() * 99 / 100)];
}
BENCHMARK(BM_HapticTick)->Name("BM_HapticTick/paper_elastic")->Unit(benchmark::kMicrosecond)->Iterations(14201);

// ---- Recorder ----------------------------------------------------------------------------

std::string FreshDb(const char* name) {
  const std::string path = std::string("/tmp/virep-bench-") + name + "-" + std::to_string(::getpid()) + ".db";
  for (const char* suffix : {"", "-wal", "-shm"}) ::unlink((path + suffix).c_str());
  return path;
}

storage::RecordedSample BenchSample(std::int64_t seq) {
  storage::RecordedSample r;
  r.seq = seq;
  r.t = seq * 1e-3;
  for (int i = 0; i < 7; ++i) r.device[i] = r.proxy[i] = 0.1 * i + 1e-6 * seq;
  for (int i = 0; i < 6; ++i) r.wrench[i] = 0.01 * i;
  r.SetState("V/F,1 & E/F,5 & E/F,6");
  return r;
}

constexpr int kIngestSamples = 200000;

// Sustained samples/s through ring + writer thread into a WAL database on disk. Counters: p99
// commit latency (s) and ring high-water mark (samples).
void BM_RecorderIngest(benchmark::State& st) {
  double p99 = 0, high = 0;
  for (auto _ : st) {
    st.PauseTiming();
    const std::string path = FreshDb("ingest");
    auto control = storage::OpenSqliteStore(path).value();
    storage::NewDemonstration d;
    d.scene_id = control->PutScene("bench", "{}", "bench").value();
    d.status = storage::DemoStatus::kRecording;
    const auto demo = control->CreateDemonstration(d).value();
    auto recorder = storage::Recorder::Start(storage::OpenSqliteStore(path).value(), {8192, 0.05}).value();
    storage::RecorderStream* stream = recorder->AddStream(demo).value();
    st.ResumeTiming();
    for (int i = 0; i < kIngestSamples; ++i) {
      const auto sample = BenchSample(i);
      while (!stream->Push(sample)) std::this_thread::yield();
    }
    storage::StreamStats stats;
    (void)recorder->Finish(stream, storage::DemoStatus::kComplete, 0, &stats);
    st.PauseTiming();
    p99 = std::max(p99, stats.commit_p99);
    high = std::max(high, static_cast<double>(stats.ring_high_water));
    recorder.reset();
    st.ResumeTiming();
  }
  st.SetItemsProcessed(st.iterations() * kIngestSamples);
  st.counters["commit_p99_s"] = p99;
  st.counters["ring_high_water"] = high;
}
BENCHMARK(BM_RecorderIngest)->Unit(benchmark::kMillisecond)->UseRealTime();

// Baseline: plain SQLite, the same 25-column row, prepared insert, one transaction per 50 rows,
// WAL and synchronous=NORMAL like the archive.
void BM_RawSqliteIngest(benchmark::State& st) {
  for (auto _ : st) {
    st.PauseTiming();
    const std::string path = FreshDb("raw");
    sqlite3* db = nullptr;
    sqlite3_open(path.c_str(), &db);
    sqlite3_exec(db, "PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL;"
                     "CREATE TABLE samples (demonstration_id INTEGER, seq INTEGER, t REAL,"
                     "dx REAL, dy REAL, dz REAL, dqw REAL, dqx REAL, dqy REAL, dqz REAL,"
                     "px REAL, py REAL, pz REAL, pqw REAL, pqx REAL, pqy REAL, pqz REAL,"
                     "fx REAL, fy REAL, fz REAL, mx REAL, my REAL, mz REAL, buttons INTEGER, state TEXT,"
                     "PRIMARY KEY (demonstration_id, seq)) WITHOUT ROWID;",
                 nullptr, nullptr, nullptr);
    sqlite3_stmt* ins = nullptr;
    sqlite3_prepare_v2(db, "INSERT INTO samples VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)", -1, &ins, nullptr);
    st.ResumeTiming();
    for (int i = 0; i < kIngestSamples; i += 50) {
      sqlite3_exec(db, "BEGIN", nullptr, nullptr, nullptr);
      for (int k = i; k < i + 50; ++k) {
        const auto r = BenchSample(k);
        int c = 1;
        sqlite3_bind_int64(ins, c++, 1);
        sqlite3_bind_int64(ins, c++, r.seq);
        sqlite3_bind_double(ins, c++, r.t);
        for (double v : r.device) sqlite3_bind_double(ins, c++, v);
        for (double v : r.proxy) sqlite3_bind_double(ins, c++, v);
        for (double v : r.wrench) sqlite3_bind_double(ins, c++, v);
        sqlite3_bind_int64(ins, c++, r.buttons);
        sqlite3_bind_text(ins, c++, r.state, -1, SQLITE_TRANSIENT);
        sqlite3_step(ins);
        sqlite3_reset(ins);
      }
      sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr);
    }
    st.PauseTiming();
    sqlite3_finalize(ins);
    sqlite3_close(db);
    st.ResumeTiming();
  }
  st.SetItemsProcessed(st.iterations() * kIngestSamples);
}
BENCHMARK(BM_RawSqliteIngest)->Unit(benchmark::kMillisecond)->UseRealTime();

// N concurrent 1 kHz streams for one second, paced by two producer threads (as haptic loops
// would be), into one archive. Counters: dropped samples (must be 0), worst p99 commit latency.
void BM_RecorderStreams(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  double dropped = 0, p99 = 0;
  for (auto _ : st) {
    st.PauseTiming();
    const std::string path = FreshDb("streams");
    auto control = storage::OpenSqliteStore(path).value();
    storage::NewDemonstration d;
    d.scene_id = control->PutScene("bench", "{}", "bench").value();
    d.status = storage::DemoStatus::kRecording;
    auto recorder = storage::Recorder::Start(storage::OpenSqliteStore(path).value(), {1024, 0.05}).value();
    std::vector<storage::RecorderStream*> streams;
    for (int i = 0; i < n; ++i) streams.push_back(recorder->AddStream(control->CreateDemonstration(d).value()).value());
    st.ResumeTiming();
    auto producer = [&](int first, int step) {
      auto next = std::chrono::steady_clock::now();
      for (int tick = 0; tick < 1000; ++tick) {
        const auto sample = BenchSample(tick);
        for (int i = first; i < n; i += step) streams[i]->Push(sample);
        next += std::chrono::milliseconds(1);
        std::this_thread::sleep_until(next);
      }
    };
    std::thread a(producer, 0, 2), b(producer, 1, 2);
    a.join();
    b.join();
    for (auto* s : streams) {
      storage::StreamStats stats;
      (void)recorder->Finish(s, storage::DemoStatus::kComplete, 0, &stats);
      dropped += static_cast<double>(stats.dropped);
      p99 = std::max(p99, stats.commit_p99);
    }
  }
  st.SetItemsProcessed(st.iterations() * n * 1000);
  st.counters["dropped"] = dropped;
  st.counters["commit_p99_s"] = p99;
}
BENCHMARK(BM_RecorderStreams)->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
