#include "common/teach/pipeline.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace virep::teach {

namespace {
// The trace keeps at most this many raw runs per replay (a state change every sample of a
// long demonstration is noise, not a demonstration).
constexpr long kMaxReplayRuns = 1L << 20;
// Contacts stored per raw run, on average, before the trace reports overflow.
constexpr long kReplayContactsPerRun = 8;
// The first sample should be where the scene's DLO rests (m).
constexpr double kStartTolerance = 0.01;
}  // namespace

namespace {
// What the input itself deserves a word about, first in the warnings.
void AddInputWarnings(const world::Scene& scene, const DemoSample& first, const std::vector<std::string>& rate_warnings,
                      AnalysisResult* out) {
  const double start_offset = (first.X_WD.translation() - scene.dlo().initial_gripper.translation()).norm();
  if (start_offset > kStartTolerance) {
    std::ostringstream w;
    w << "the first sample is " << start_offset << " m from the scene's initial_gripper; the DLO is picked up there";
    out->warnings.insert(out->warnings.begin(), w.str());
  }
  out->warnings.insert(out->warnings.begin(), rate_warnings.begin(), rate_warnings.end());
}
}  // namespace

Status CheckDemo(const Demonstration& demo) {
  if (demo.samples.empty()) return Status::InvalidArgument("the demonstration has no samples");
  for (size_t i = 0; i < demo.samples.size(); ++i) {
    if (!std::isfinite(demo.samples[i].t)) {
      return Status::InvalidArgument("sample " + std::to_string(i) + ": time is not finite");
    }
    if (i > 0 && !(demo.samples[i].t > demo.samples[i - 1].t)) {
      return Status::InvalidArgument("sample " + std::to_string(i) + ": time does not increase");
    }
    if (!demo.samples[i].X_WD.matrix().allFinite()) {
      return Status::InvalidArgument("sample " + std::to_string(i) + ": pose is not finite");
    }
  }
  return Status::Ok();
}

SessionOptions ReplayOptions(const Demonstration& demo, const PipelineParams& params) {
  return ReplayOptions(static_cast<long>(demo.samples.size()), params);
}

SessionOptions ReplayOptions(long samples, const PipelineParams& params) {
  SessionOptions o;
  o.params = params;
  const long n = std::max<long>(1, samples);
  o.limits.max_samples = n;
  o.limits.max_runs = std::min(n, kMaxReplayRuns);
  o.limits.max_run_contacts = o.limits.max_runs * kReplayContactsPerRun;
  o.limits.keep_clamp = true;
  return o;
}

Result<AnalysisResult> Analyze(const world::Scene& scene, const std::string& scene_sha256,
                               const Demonstration& demo, const PipelineParams& params) {
  return Analyze(scene, scene_sha256, demo, params, StepObserver{});
}

Result<AnalysisResult> Analyze(const world::Scene& scene, const std::string& scene_sha256,
                               const Demonstration& demo, const PipelineParams& params,
                               const StepObserver& observe) {
  VIREP_RETURN_IF_ERROR(CheckDemo(demo));
  std::vector<std::string> rate_warnings;
  VIREP_RETURN_IF_ERROR(CheckPlausible(demo, scene.workspace(), MotionLimits{}, &rate_warnings));
  auto session = TeachingSession::Create(scene, scene_sha256, ReplayOptions(demo, params));
  if (!session.ok()) return session.status();
  for (const DemoSample& s : demo.samples) {
    const TeachInput in{s.t, s.X_WD, s.grip};
    const TeachOutput out = (*session)->Step(in);
    if (observe) observe(in, out, **session);
  }
  Result<AnalysisResult> out = (*session)->Finish(demo.name, demo.sha256);
  if (!out.ok()) return out;
  AddInputWarnings(scene, demo.samples.front(), rate_warnings, &*out);
  return out;
}

Result<AnalysisResult> AnalyzeStream(const world::Scene& scene, const std::string& scene_sha256, DemoStream& demo,
                                     const PipelineParams& params, bool per_sample) {
  const MotionLimits limits;
  VIREP_RETURN_IF_ERROR(ValidateMotionLimits(limits));
  PlausibilityChecker check(scene.workspace(), limits, demo.name());
  DemoSample s, first;
  for (;;) {
    Result<bool> more = demo.Next(&s);
    if (!more.ok()) return more.status();
    if (!*more) break;
    if (check.samples() == 0) first = s;
    VIREP_RETURN_IF_ERROR(check.Add(s, demo.line()));
  }
  if (check.samples() == 0) return Status::InvalidArgument("the demonstration has no samples");
  std::vector<std::string> rate_warnings;
  check.Finish(&rate_warnings);
  const std::string sha = demo.sha256();
  VIREP_RETURN_IF_ERROR(demo.Rewind());
  SessionOptions o = ReplayOptions(check.samples(), params);
  o.limits.keep_clamp = per_sample;
  o.per_sample_output = per_sample;
  auto session = TeachingSession::Create(scene, scene_sha256, o);
  if (!session.ok()) return session.status();
  for (long k = 0; k < check.samples(); ++k) {
    Result<bool> more = demo.Next(&s);
    if (!more.ok()) return more.status();
    if (!*more) return Status::InvalidArgument(demo.name() + ": changed while it was read");
    (*session)->Step(TeachInput{s.t, s.X_WD, s.grip});
  }
  Result<AnalysisResult> out = (*session)->Finish(demo.name(), sha);
  if (!out.ok()) return out;
  AddInputWarnings(scene, first, rate_warnings, &*out);
  return out;
}

}  // namespace virep::teach
