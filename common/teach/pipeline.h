// The whole off-line pipeline: demonstration -> DLO shape -> contact states -> runs ->
// transitions -> skill program, as a loop over the incremental teaching session (the server's
// haptic loop drives the same session one step at a time).
#pragma once

#include <functional>
#include <string>

#include "common/base/status.h"
#include "common/teach/demonstration.h"
#include "common/teach/session.h"
#include "common/world/scene.h"

namespace virep::teach {

/// The session options that replay `demo` exactly: the trace sized to the demonstration, the
/// clamp wrench kept per sample.
SessionOptions ReplayOptions(const Demonstration& demo, const PipelineParams& params);

/// Runs the pipeline. `scene_sha256` is recorded in the program's provenance.
/// @returns InvalidArgument for an empty demonstration, non-increasing or non-finite time, a
///          non-finite pose, a pose outside the scene's workspace or faster than a hand, a gap
///          (CheckPlausible; naming the sample and line), or an unusable DLO spec. Steps off the
///          nominal 1 ms are a warning of the result.
Result<AnalysisResult> Analyze(const world::Scene& scene, const std::string& scene_sha256,
                               const Demonstration& demo, const PipelineParams& params);

/// Sees every step of a replay, after the step (views, traces).
using StepObserver = std::function<void(const TeachInput&, const TeachOutput&, const TeachingSession&)>;

/// Analyze that shows every step to `observe` (same result).
Result<AnalysisResult> Analyze(const world::Scene& scene, const std::string& scene_sha256,
                               const Demonstration& demo, const PipelineParams& params,
                               const StepObserver& observe);

/// Analyze for a demonstration read as a stream (two passes: the checks of Analyze, then the
/// replay), never held in memory: with `per_sample` false the result has no per-sample states,
/// gripper poses or clamp wrenches, and memory grows with the runs and the session's trace
/// (64 bytes a sample) only. Same result as Analyze otherwise.
Result<AnalysisResult> AnalyzeStream(const world::Scene& scene, const std::string& scene_sha256, DemoStream& demo,
                                     const PipelineParams& params, bool per_sample);

/// The session options that replay a demonstration of `samples` samples exactly.
SessionOptions ReplayOptions(long samples, const PipelineParams& params);

/// Checks what replay requires of a recorded demonstration: at least one sample, finite and
/// strictly increasing times, finite poses (a live session records the pose it held instead
/// of a non-finite one, so a stored demonstration never has one).
Status CheckDemo(const Demonstration& demo);

}  // namespace virep::teach
