// The whole off-line pipeline: demonstration -> DLO shape -> contact states -> runs ->
// transitions -> skill program. `virep analyze` and the server's end-of-demonstration step
// both call Analyze().
#pragma once

#include <string>
#include <vector>

#include "common/base/status.h"
#include "common/contact/contact.h"
#include "common/dlo/dlo.h"
#include "common/program/program.h"
#include "common/teach/demonstration.h"
#include "common/teach/runs.h"
#include "common/teach/skills.h"
#include "common/teach/transitions.h"
#include "common/world/scene.h"

namespace virep::teach {

struct PipelineParams {
  dlo::ElasticOptions dlo;  ///< Simulation settings (the scene's own settings override them).
  contact::ContactParams contact;
  double flicker_window{0.1};  ///< s; A,B,A runs with B shorter than this are tremor.
  SkillParams skill;
};

struct AnalysisResult {
  long samples{0};
  std::vector<std::string> states;  ///< Selected state per sample (before flicker removal).
  std::vector<geometry::Pose> gripper;  ///< Simulated gripper (proxy) pose per sample.
  std::vector<dlo::Wrench> clamp;       ///< What the DLO exerts on the gripper per sample.
  std::vector<Run> runs;            ///< After flicker removal.
  std::vector<Transition> transitions;
  program::Program program;
  std::vector<std::string> warnings;
};

/// Runs the pipeline. `scene_sha256` is recorded in the program's provenance.
/// @returns InvalidArgument for an empty demonstration, non-increasing time or a non-finite
///          pose (naming the sample), or an unsupported DLO model.
Result<AnalysisResult> Analyze(const world::Scene& scene, const std::string& scene_sha256,
                               const Demonstration& demo, const PipelineParams& params);

}  // namespace virep::teach
