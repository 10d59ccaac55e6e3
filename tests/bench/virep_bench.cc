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
#include "common/exec/executor.h"
#include "common/dlo/dlo.h"
#include "common/geometry/segment_distance.h"
#include "common/io/demo_csv.h"
#include "common/io/scene_io.h"
#include "common/teach/pipeline.h"
#include "storage/recorder.h"
#include "storage/sqlite/sqlite_store.h"
#include "tests/utilities/paper_demo.h"
#include "tests/utilities/scenes.h"

#include <sqlite3.h>
#include <sys/resource.h>
#include <sys/wait.h>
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

// The on-line phase in simulation: the paper program executed on the rigid paper scene
// (robot, DLO, F/T sensor, detection); items = skills, and simulated seconds per wall
// second. Its peer: BM_ReplayDemoPoses, the same physics driven by the demonstration's poses.
void BM_ExecuteSkill(benchmark::State& st) {
  const Paper& p = GetPaper();
  const program::Program prog = teach::Analyze(p.scene.scene, p.scene.sha256, p.demo, {}).value().program;
  double simulated = 0;
  for (auto _ : st) {
    auto r = exec::Execute(p.scene.scene, prog, {});
    if (!r.ok() || !r->success) st.SkipWithError("the paper program failed in simulation");
    simulated += r.ok() ? r->time : 0;
    benchmark::DoNotOptimize(r);
  }
  st.SetItemsProcessed(st.iterations() * static_cast<int64_t>(prog.steps.size()));
  st.counters["sim_s/s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ExecuteSkill)->Unit(benchmark::kMillisecond);

void BM_ReplayDemoPoses(benchmark::State& st) {
  const Paper& p = GetPaper();
  double simulated = 0;
  for (auto _ : st) {
    auto r = exec::ReplayPoses(p.scene.scene, p.demo, "V/F,1 & E/F,2 & E/F,5", {});
    simulated += r.ok() ? r->time : 0;
    benchmark::DoNotOptimize(r);
  }
  st.counters["sim_s/s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ReplayDemoPoses)->Unit(benchmark::kMillisecond);

// The same analysis with N extra 10 cm boxes far from the cable (tests/utilities/scenes.h):
// what a large cell costs per sample. Compare N = 100 with N = 100,000 (same demonstration,
// same work near the cable).
void BM_AnalyzePaperDemoFarObjects(benchmark::State& st) {
  const Paper& p = GetPaper();
  const world::Scene crowded = testing::WithFarBoxes(p.scene.scene, static_cast<int>(st.range(0)));
  for (auto _ : st) {
    auto r = teach::Analyze(crowded, p.scene.sha256, p.demo, {});
    benchmark::DoNotOptimize(r);
  }
  st.SetItemsProcessed(st.iterations() * static_cast<int64_t>(p.demo.samples.size()));
}
// Peak memory (max RSS of a child process) of analysing a 2,000,000-sample demonstration (33
// minutes at 1 kHz, a slow circle over the paper scene's table): arg 0 streams it without
// per-sample output (what `virep analyze` does), 1 streams it with per-sample output
// (`--per-sample`), 2 reads it whole and analyses in memory (the previous path; baseline).
void BM_AnalyzeLongDemoPeakMemory(benchmark::State& st) {
  const Paper& p = GetPaper();
  static const std::string csv = [&] {
    static std::string path = "/tmp/virep-bench-long-" + std::to_string(::getpid()) + ".csv";
    std::atexit([] { std::remove(path.c_str()); });
    const Eigen::Vector3d c = p.scene.scene.dlo().initial_gripper.translation() + Eigen::Vector3d(0, 0, 0.05);
    FILE* f = std::fopen(path.c_str(), "w");
    std::fprintf(f, "t,x,y,z,qw,qx,qy,qz,grip\n");
    for (long k = 0; k < 2000000; ++k) {
      const double t = k * 1e-3, a = 2 * M_PI * 0.02 * t;  // 0.02 Hz circle of 5 cm: 6 mm/s.
      std::fprintf(f, "%.3f,%.9f,%.9f,%.9f,1,0,0,0,1\n", t, c.x() + 0.05 * std::cos(a) - 0.05, c.y() + 0.05 * std::sin(a), c.z());
    }
    std::fclose(f);
    return path;
  }();
  const int mode = static_cast<int>(st.range(0));
  double peak_mb = 0;
  for (auto _ : st) {
    const pid_t child = ::fork();
    if (child == 0) {
      Result<teach::AnalysisResult> r = Status::Internal("unset");
      if (mode == 2) {
        r = teach::Analyze(p.scene.scene, p.scene.sha256, io::ReadDemoFile(csv).value(), {});
      } else {
        auto reader = io::DemoCsvReader::Open(csv).value();
        r = teach::AnalyzeStream(p.scene.scene, p.scene.sha256, *reader, {}, mode == 1);
      }
      ::_exit(r.ok() && r->samples == 2000000 ? 0 : 3);
    }
    int status = 0;
    rusage usage{};
    ::wait4(child, &status, 0, &usage);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) st.SkipWithError("the analysis failed");
    peak_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;
  }
  st.counters["peak_MB"] = peak_mb;
}
BENCHMARK(BM_AnalyzeLongDemoPeakMemory)->DenseRange(0, 2)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

BENCHMARK(BM_AnalyzePaperDemoFarObjects)->Arg(100)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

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

struct Percentiles {
  double p50{0}, p99{0}, max{0};
};
Percentiles Summarize(std::vector<double> v) {
  if (v.empty()) return {};
  std::sort(v.begin(), v.end());
  return {v[v.size() / 2], v[std::min(v.size() - 1, v.size() * 99 / 100)], v.back()};
}
double Micros(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
}

// Accuracy of a solver setting, reported next to its time: the static tip drop of a clamped
// steel cantilever (1 m, r = 5 mm) against Euler-Bernoulli, relative error after 0.8 s.
double CantileverError(int segments, dlo::ElasticOptions o) {
  world::DloSpec spec;
  spec.model = "elastic";
  spec.length = 1.0;
  spec.radius = 0.005;
  spec.density = 7850;
  spec.youngs_modulus = 2e11;
  spec.poisson = 0.3;
  spec.segments = segments;
  spec.grasp = 0.0;
  o.coupling = false;
  o.damping = 20.0;
  const dlo::DloModel model = dlo::DloModel::FromSpec(spec, o).value();
  const world::Scene free_space = world::Scene::Make("free", {0, 0, -9.81}, {}, spec).value();
  dlo::DloState state = dlo::MakeInitialState(model, geometry::Pose::Identity());
  for (int i = 0; i < 800; ++i) dlo::Step(model, dlo::StepInput{geometry::Pose::Identity(), true, 1e-3, &free_space}, &state);
  const double A = M_PI * spec.radius * spec.radius, I = M_PI * std::pow(spec.radius, 4) / 4;
  const double reference = spec.density * A * 9.81 * std::pow(spec.length, 4) / (8 * spec.youngs_modulus * I);
  return std::abs(-state.p_WN.back().z() / reference - 1.0);
}

// One 1 ms frame of a free elastic cable (0.5 m, the paper's material) held by the coupled
// gripper, which sways sideways, in a scene without objects (no contacts). Per-frame p50/p99
// as counters (the work per frame is constant, so p99 / p50 is the machine's timing jitter),
// and the solver setting's cantilever error (tip_error) next to its time.
void DloFrameFree(benchmark::State& st, const dlo::ElasticOptions& options) {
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
  std::vector<double> frames;
  frames.reserve(1 << 16);
  for (auto _ : st) {
    const geometry::Pose X = geometry::MakePose({0, 0.05 * std::sin(0.005 * i++), 0});
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(dlo::Step(model, dlo::StepInput{X, true, 1e-3, &free_space}, &state));
    if (frames.size() < frames.capacity()) frames.push_back(Micros(t0));
  }
  const Percentiles p = Summarize(std::move(frames));
  st.counters["p50_us"] = p.p50;
  st.counters["p99_us"] = p.p99;
  st.counters["tip_error"] = CantileverError(spec.segments, options);
}
void BM_DloFrameFree(benchmark::State& st) { DloFrameFree(st, {}); }
// Baseline side by side: Gauss-Seidel XPBD with range(1) substeps. At the budget it used before
// the direct solver (20) it does not converge for stiff rods; at equal accuracy (400 at N = 20,
// 2500 at N = 50: a budget growing like N^2) its cost is shown with its error.
void BM_DloFrameFreeGaussSeidel(benchmark::State& st) {
  dlo::ElasticOptions o;
  o.solver = dlo::RodSolver::kGaussSeidel;
  o.substeps = static_cast<int>(st.range(1));
  DloFrameFree(st, o);
}
BENCHMARK(BM_DloFrameFree)->Arg(20)->Arg(50)->Arg(100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DloFrameFreeGaussSeidel)
    ->Args({20, 20})->Args({20, 400})->Args({50, 20})->Args({50, 2500})->Unit(benchmark::kMicrosecond);

// The contact-heavy frame: a stiff cable (0.5 m, r = 3 mm, E = 6 GPa, range(0) segments) lying
// on a box, pressed with ten times its weight through the coupling, held (range(1) = 0: every
// node in contact, sticking) or swayed +-range(1) mm along itself at 0.5 Hz (stick-slip: a
// dragged node sticks when it stops and slips again, two solves per substep). Settled for 1.5 s
// untimed, then timed per frame; `undone` counts the frames the solver gave up on while timed (a time built on
// them is not a peer's).
void BM_DloFramePressed(benchmark::State& st) {
  const world::DloSpec spec = testing::ElasticCable(0.5, 0.003, 6e9, static_cast<int>(st.range(0)));
  const world::Scene scene = world::Scene::Make("box", {0, 0, -9.81}, {testing::Box(7, {0.6, 0.3, 0.1}, {0, 0, 0})}, spec).value();
  const dlo::DloModel model = dlo::DloModel::FromSpec(spec).value();
  const double rest = 0.05 + spec.radius;
  const double press = 10 * model.mass() * 9.81 / model.options().coupling_stiffness;
  const auto at = [&](long i) {
    const double t = i * 1e-3;
    const double sway = 1e-3 * static_cast<double>(st.range(1));
    return geometry::MakePose({0.25 + sway * std::sin(2 * M_PI * 0.5 * std::max(0.0, t - 1.5)), 0,
                               rest - press * std::min(1.0, t / 0.5)});
  };
  dlo::DloState state = dlo::MakeInitialState(model, at(0));
  long i = 0;
  for (; i < 1500; ++i) dlo::Step(model, dlo::StepInput{at(i), true, 1e-3, &scene}, &state);
  std::vector<double> frames;
  frames.reserve(1 << 16);
  long undone = 0;
  for (auto _ : st) {
    const auto t0 = std::chrono::steady_clock::now();
    const dlo::StepOutput out = dlo::Step(model, dlo::StepInput{at(i++), true, 1e-3, &scene}, &state);
    if (frames.size() < frames.capacity()) frames.push_back(Micros(t0));
    undone += out.recovered;
    benchmark::DoNotOptimize(out);
  }
  const Percentiles p = Summarize(std::move(frames));
  st.counters["p50_us"] = p.p50;
  st.counters["p99_us"] = p.p99;
  st.counters["undone"] = static_cast<double>(undone);
}
BENCHMARK(BM_DloFramePressed)->Args({50, 0})->Args({50, 10})->Unit(benchmark::kMicrosecond)->Iterations(5000);

world::Scene PaperElastic(int segments) {
  auto scene = io::ReadSceneFile(testing::SourcePath("deploy/scenes/paper-fig4-elastic.json")).value();
  world::DloSpec spec = scene.scene.dlo();
  spec.segments = segments;
  return world::Scene::Make("paper_elastic", scene.scene.gravity(), scene.scene.objects(), spec).value();
}

// One DLO frame (simulation only: contacts, friction, coupling) on the paper scene, the elastic
// cable replaying the paper demonstration: counters p50/p99 over the frames with contacts and
// over all frames, and the share of frames with contacts.
void BM_DloFramePaper(benchmark::State& st) {
  const world::Scene scene = PaperElastic(static_cast<int>(st.range(0)));
  const dlo::DloModel model = dlo::DloModel::FromSpec(scene.dlo()).value();
  const Paper& p = GetPaper();
  dlo::DloState state = dlo::MakeInitialState(model, scene.dlo().initial_gripper);
  std::vector<double> all, touching;
  all.reserve(p.demo.samples.size());
  touching.reserve(p.demo.samples.size());
  size_t i = 0;
  for (auto _ : st) {
    const auto& s = p.demo.samples[i];
    const auto t0 = std::chrono::steady_clock::now();
    const dlo::StepOutput out = dlo::Step(model, dlo::StepInput{s.X_WD, s.grip, 1e-3, &scene}, &state);
    const double us = Micros(t0);
    benchmark::DoNotOptimize(out);
    all.push_back(us);
    if (out.contacts > 0) touching.push_back(us);
    if (++i == p.demo.samples.size()) {
      i = 0;
      state = dlo::MakeInitialState(model, scene.dlo().initial_gripper);
    }
  }
  const double share = all.empty() ? 0.0 : static_cast<double>(touching.size()) / all.size();
  const Percentiles a = Summarize(std::move(all)), c = Summarize(std::move(touching));
  st.counters["p50_us"] = a.p50;
  st.counters["p99_us"] = a.p99;
  st.counters["contact_p50_us"] = c.p50;
  st.counters["contact_p99_us"] = c.p99;
  st.counters["contact_share"] = share;
}
BENCHMARK(BM_DloFramePaper)->Arg(20)->Arg(50)->Unit(benchmark::kMicrosecond)->Iterations(14201);

// One DLO frame on the paper scene with the gripper held still at its initial pose (the cable
// resting on the block, grasped): the load of virep-bench-net's capacity run per session.
void BM_DloFramePaperHeld(benchmark::State& st) {
  const world::Scene scene = PaperElastic(static_cast<int>(st.range(0)));
  const dlo::DloModel model = dlo::DloModel::FromSpec(scene.dlo()).value();
  dlo::DloState state = dlo::MakeInitialState(model, scene.dlo().initial_gripper);
  std::vector<double> all;
  all.reserve(st.max_iterations);
  int contacts = 0;
  for (auto _ : st) {
    const auto t0 = std::chrono::steady_clock::now();
    const dlo::StepOutput out = dlo::Step(model, dlo::StepInput{scene.dlo().initial_gripper, true, 1e-3, &scene}, &state);
    all.push_back(Micros(t0));
    contacts = out.contacts;
    benchmark::DoNotOptimize(out);
  }
  const Percentiles a = Summarize(std::move(all));
  st.counters["p50_us"] = a.p50;
  st.counters["p99_us"] = a.p99;
  st.counters["contacts"] = contacts;
}
BENCHMARK(BM_DloFramePaperHeld)->Arg(20)->Arg(50)->Unit(benchmark::kMicrosecond)->Iterations(3000);

// The same frame of range(1) held cables stepped in turn on one thread, as one core of a server
// with 2 x range(1) sessions runs them: each frame finds the caches holding the other cables'
// working sets (16 sessions on this 2-core machine make 8 per core). Per-frame p50/p99.
void BM_DloFramePaperHeldInTurn(benchmark::State& st) {
  const world::Scene scene = PaperElastic(static_cast<int>(st.range(0)));
  const dlo::DloModel model = dlo::DloModel::FromSpec(scene.dlo()).value();
  std::vector<dlo::DloState> states;
  for (int k = 0; k < st.range(1); ++k) states.push_back(dlo::MakeInitialState(model, scene.dlo().initial_gripper));
  std::vector<double> all;
  all.reserve(st.max_iterations);
  size_t i = 0;
  for (auto _ : st) {
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(dlo::Step(model, dlo::StepInput{scene.dlo().initial_gripper, true, 1e-3, &scene}, &states[i]));
    all.push_back(Micros(t0));
    i = (i + 1) % states.size();
  }
  const Percentiles a = Summarize(std::move(all));
  st.counters["p50_us"] = a.p50;
  st.counters["p99_us"] = a.p99;
}
BENCHMARK(BM_DloFramePaperHeldInTurn)->Args({50, 1})->Args({50, 8})->Unit(benchmark::kMicrosecond)->Iterations(8000);

std::string FreshDb(const char* name);

// The whole server tick on the paper demonstration, as virep-server runs it: the teaching
// session's step (DLO with contacts, detection, classification, selection, trace, clamp of the
// rendered force) + the state formatted for the recorder + the push into a live recorder
// (its writer thread commits to a WAL file meanwhile). Counters: tick p50/p99/max, and the
// stages measured separately on the same samples (dlo_, select_, record_ p50).
void HapticTick(benchmark::State& st, const world::Scene& scene) {
  const Paper& p = GetPaper();
  auto session = teach::TeachingSession::Create(scene, "", teach::ReplayOptions(p.demo, {})).value();
  const std::string path = FreshDb("tick");
  auto control = storage::OpenSqliteStore(path).value();
  storage::NewDemonstration nd;
  nd.scene_id = control->PutScene("bench", "{}", "bench").value();
  auto recorder = storage::Recorder::Start(storage::OpenSqliteStore(path).value(), {16384, 0.05}).value();
  storage::RecorderStream* stream = recorder->AddStream(control->CreateDemonstration(nd).value()).value();
  storage::RecordedSample rec;
  std::vector<double> ticks;
  ticks.reserve(p.demo.samples.size());
  size_t i = 0;
  for (auto _ : st) {
    const auto& s = p.demo.samples[i];
    const auto t0 = std::chrono::steady_clock::now();
    const teach::TeachOutput out = session->Step(teach::TeachInput{s.t, s.X_WD, s.grip});
    rec.seq = out.index;
    rec.t = s.t;
    for (int k = 0; k < 3; ++k) rec.wrench[k] = out.dlo.device.force[k];
    contact::FormatState(*out.state, rec.state, sizeof(rec.state));
    stream->Push(rec);
    ticks.push_back(Micros(t0));
    if (++i == p.demo.samples.size()) {
      i = 0;
      session->Reset();
    }
  }
  (void)recorder->Finish(stream, storage::DemoStatus::kComplete, 0);
  const Percentiles t = Summarize(std::move(ticks));
  st.counters["p50_us"] = t.p50;
  st.counters["p99_us"] = t.p99;
  st.counters["max_us"] = t.max;
  // Stages, one after the other on the same samples.
  const dlo::DloModel model = dlo::DloModel::FromSpec(scene.dlo()).value();
  dlo::DloState state = dlo::MakeInitialState(model, scene.dlo().initial_gripper);
  contact::ContactSelector selector(scene, model, contact::ContactParams{});
  std::vector<double> dlo_us, select_us, record_us;
  for (const auto& s : p.demo.samples) {
    auto t0 = std::chrono::steady_clock::now();
    dlo::Step(model, dlo::StepInput{s.X_WD, s.grip, 1e-3, &scene}, &state);
    dlo_us.push_back(Micros(t0));
    t0 = std::chrono::steady_clock::now();
    const contact::ContactState& cs = selector.Update(state.p_WN);
    select_us.push_back(Micros(t0));
    t0 = std::chrono::steady_clock::now();
    contact::FormatState(cs, rec.state, sizeof(rec.state));
    benchmark::DoNotOptimize(rec);
    record_us.push_back(Micros(t0));
  }
  st.counters["dlo_p50_us"] = Summarize(std::move(dlo_us)).p50;
  st.counters["select_p50_us"] = Summarize(std::move(select_us)).p50;
  st.counters["format_p50_us"] = Summarize(std::move(record_us)).p50;
}
void BM_HapticTickElastic(benchmark::State& st) { HapticTick(st, PaperElastic(50)); }

// The teaching session's step on the paper scene (50 segments), the gripper held still at its
// initial pose (virep-bench-net's capacity load: the cable rests on the block, grasped). Arg 1
// paces the steps at 1 kHz as the server's loop does (the thread sleeps between them): the step
// then finds its caches and core cold; arg 0 runs them back to back.
void BM_HapticTickHeld(benchmark::State& st) {
  const world::Scene scene = PaperElastic(50);
  auto session = teach::TeachingSession::Create(scene, "", teach::SessionOptions{}).value();
  const geometry::Pose X = scene.dlo().initial_gripper;
  std::vector<double> ticks;
  ticks.reserve(st.max_iterations);
  long k = 0;
  auto next = std::chrono::steady_clock::now();
  for (auto _ : st) {
    if (st.range(0) != 0) std::this_thread::sleep_until(next += std::chrono::milliseconds(1));
    const auto t0 = std::chrono::steady_clock::now();
    const teach::TeachOutput out = session->Step(teach::TeachInput{1e-3 * static_cast<double>(k++), X, true});
    ticks.push_back(Micros(t0));
    benchmark::DoNotOptimize(out);
  }
  const Percentiles t = Summarize(std::move(ticks));
  st.counters["p50_us"] = t.p50;
  st.counters["p99_us"] = t.p99;
}
BENCHMARK(BM_HapticTickHeld)
    ->Name("BM_HapticTick/paper_elastic_held")
    ->ArgName("paced")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMicrosecond)
    ->Iterations(3000)
    ->UseRealTime();
void BM_HapticTickRigid(benchmark::State& st) { HapticTick(st, GetPaper().scene.scene); }
BENCHMARK(BM_HapticTickElastic)->Name("BM_HapticTick/paper_elastic")->Unit(benchmark::kMicrosecond)->Iterations(14201);
BENCHMARK(BM_HapticTickRigid)->Name("BM_HapticTick/paper_rigid")->Unit(benchmark::kMicrosecond)->Iterations(14201);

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
// Mean rows per commit of the last BM_RecorderIngest run: the raw baseline batches the same.
double g_recorder_batch_rows = 0;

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
    if (stats.batches > 0) g_recorder_batch_rows = static_cast<double>(stats.committed) / stats.batches;
    recorder.reset();
    st.ResumeTiming();
  }
  st.SetItemsProcessed(st.iterations() * kIngestSamples);
  st.counters["commit_p99_s"] = p99;
  st.counters["ring_high_water"] = high;
  st.counters["batch_rows"] = g_recorder_batch_rows;
}
BENCHMARK(BM_RecorderIngest)->Unit(benchmark::kMillisecond)->UseRealTime();

// Baseline: plain SQLite on the producer thread, the same 25-column row, prepared insert, WAL
// and synchronous=NORMAL like the archive. Arg: rows per transaction; 0 = exactly the
// recorder's mean batch of its last BM_RecorderIngest run (run that first), 50 = one commit per
// 50 ms at 1 kHz.
struct RawDb {
  sqlite3* db{nullptr};
  sqlite3_stmt* ins{nullptr};
  explicit RawDb(const std::string& path) {
    sqlite3_open(path.c_str(), &db);
    sqlite3_exec(db, "PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL;"
                     "CREATE TABLE samples (demonstration_id INTEGER, seq INTEGER, t REAL,"
                     "dx REAL, dy REAL, dz REAL, dqw REAL, dqx REAL, dqy REAL, dqz REAL,"
                     "px REAL, py REAL, pz REAL, pqw REAL, pqx REAL, pqy REAL, pqz REAL,"
                     "fx REAL, fy REAL, fz REAL, mx REAL, my REAL, mz REAL, buttons INTEGER, state TEXT,"
                     "PRIMARY KEY (demonstration_id, seq)) WITHOUT ROWID;",
                 nullptr, nullptr, nullptr);
    sqlite3_prepare_v2(db, "INSERT INTO samples VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)", -1, &ins, nullptr);
  }
  ~RawDb() {
    sqlite3_finalize(ins);
    sqlite3_close(db);
  }
  void Insert(const storage::RecordedSample& r) {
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
};

void BM_RawSqliteIngest(benchmark::State& st) {
  const int batch = st.range(0) > 0 ? static_cast<int>(st.range(0))
                                     : std::max(1, static_cast<int>(std::lround(g_recorder_batch_rows)));
  for (auto _ : st) {
    st.PauseTiming();
    auto db = std::make_unique<RawDb>(FreshDb("raw"));
    st.ResumeTiming();
    for (int i = 0; i < kIngestSamples; i += batch) {
      sqlite3_exec(db->db, "BEGIN", nullptr, nullptr, nullptr);
      for (int k = i; k < std::min(kIngestSamples, i + batch); ++k) db->Insert(BenchSample(k));
      sqlite3_exec(db->db, "COMMIT", nullptr, nullptr, nullptr);
    }
    st.PauseTiming();
    db.reset();
    st.ResumeTiming();
  }
  st.SetItemsProcessed(st.iterations() * kIngestSamples);
  st.counters["batch_rows"] = batch;
}
BENCHMARK(BM_RawSqliteIngest)->Arg(0)->Arg(50)->Unit(benchmark::kMillisecond)->UseRealTime();

// Paced at 1 kHz for 2 s, one stream: what the haptic thread pays per sample (p50/p99/max of
// the producer's time per sample, us). The recorder: a push into its ring. The baseline: the
// same rows inserted by the haptic thread itself, committed every 50 rows (50 ms).
constexpr int kPacedSamples = 2000;
template <typename PerSample>
void Paced(benchmark::State& st, PerSample per_sample) {
  std::vector<double> cost;
  cost.reserve(kPacedSamples);
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < kPacedSamples; ++i) {
    const auto sample = BenchSample(i);
    const auto t0 = std::chrono::steady_clock::now();
    per_sample(i, sample);
    cost.push_back(Micros(t0));
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
  }
  const Percentiles p = Summarize(std::move(cost));
  st.counters["per_sample_p50_us"] = p.p50;
  st.counters["per_sample_p99_us"] = p.p99;
  st.counters["per_sample_max_us"] = p.max;
}

void BM_RecorderPaced(benchmark::State& st) {
  for (auto _ : st) {
    const std::string path = FreshDb("paced");
    auto control = storage::OpenSqliteStore(path).value();
    storage::NewDemonstration d;
    d.scene_id = control->PutScene("bench", "{}", "bench").value();
    auto recorder = storage::Recorder::Start(storage::OpenSqliteStore(path).value(), {4096, 0.05}).value();
    storage::RecorderStream* stream = recorder->AddStream(control->CreateDemonstration(d).value()).value();
    Paced(st, [&](int, const storage::RecordedSample& r) { stream->Push(r); });
    storage::StreamStats stats;
    (void)recorder->Finish(stream, storage::DemoStatus::kComplete, 0, &stats);
    st.counters["dropped"] = static_cast<double>(stats.dropped);
  }
}
BENCHMARK(BM_RecorderPaced)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

void BM_RawSqlitePaced(benchmark::State& st) {
  for (auto _ : st) {
    RawDb db(FreshDb("raw-paced"));
    sqlite3_exec(db.db, "BEGIN", nullptr, nullptr, nullptr);
    Paced(st, [&](int i, const storage::RecordedSample& r) {
      db.Insert(r);
      if (i % 50 == 49) sqlite3_exec(db.db, "COMMIT; BEGIN", nullptr, nullptr, nullptr);
    });
    sqlite3_exec(db.db, "COMMIT", nullptr, nullptr, nullptr);
  }
}
BENCHMARK(BM_RawSqlitePaced)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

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
