// The whole off-line pipeline: demonstration -> DLO shape -> contact states -> runs ->
// transitions -> skill program, as a loop over the incremental teaching session (the server's
// haptic loop drives the same session one step at a time).
#pragma once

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

/// Checks what replay requires of a recorded demonstration: at least one sample, finite and
/// strictly increasing times, finite poses (a live session records the pose it held instead
/// of a non-finite one, so a stored demonstration never has one).
Status CheckDemo(const Demonstration& demo);

}  // namespace virep::teach
