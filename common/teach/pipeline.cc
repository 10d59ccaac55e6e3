#include "common/teach/pipeline.h"

#include <cmath>
#include <sstream>

#include "common/contact/selection.h"
#include "common/dlo/dlo.h"

namespace virep::teach {

Result<AnalysisResult> Analyze(const world::Scene& scene, const std::string& scene_sha256,
                               const Demonstration& demo, const PipelineParams& params) {
  if (demo.samples.empty()) return Status::InvalidArgument("the demonstration has no samples");
  for (size_t i = 0; i < demo.samples.size(); ++i) {
    if (!std::isfinite(demo.samples[i].t) || !demo.samples[i].X_WD.matrix().allFinite()) {
      return Status::InvalidArgument("sample " + std::to_string(i) + " is not finite");
    }
    if (i > 0 && !(demo.samples[i].t > demo.samples[i - 1].t)) {
      return Status::InvalidArgument("sample " + std::to_string(i) + ": time does not increase");
    }
  }
  Result<dlo::DloModel> model = dlo::DloModel::FromSpec(scene.dlo(), params.dlo);
  if (!model.ok()) return model.status();

  AnalysisResult out;
  out.samples = static_cast<long>(demo.samples.size());
  const double start_offset = (demo.samples.front().X_WD.translation() -
                               scene.dlo().initial_gripper.translation()).norm();
  if (start_offset > 0.01) {
    std::ostringstream w;
    w << "the first sample is " << start_offset
      << " m from the scene's initial_gripper; the DLO is picked up there";
  out.warnings.push_back(w.str());
  }

  // Shape and contact state per sample, at the demonstration's own time steps.
  dlo::DloState state = dlo::MakeInitialState(*model, scene.dlo().initial_gripper);
  contact::ContactSelector selector(scene, *model, params.contact);
  std::vector<SampleRecord> records;
  records.reserve(demo.samples.size());
  out.gripper.reserve(demo.samples.size());
  out.clamp.reserve(demo.samples.size());
  std::vector<bool> stable;
  stable.reserve(demo.samples.size());
  std::vector<double> times;
  times.reserve(demo.samples.size());
  for (size_t i = 0; i < demo.samples.size(); ++i) {
    const DemoSample& s = demo.samples[i];
    const double dt = i == 0 ? 1e-3 : s.t - demo.samples[i - 1].t;
    const dlo::StepOutput step = dlo::Step(*model, dlo::StepInput{s.X_WD, s.grip, dt, &scene}, &state);
    const contact::ContactState& cs = selector.Update(state.p_WN);
    out.states.push_back(cs.ToString());
    out.gripper.push_back(state.X_WG);
    out.clamp.push_back(step.clamp);
    stable.push_back(cs.stable());
    times.push_back(s.t);
    records.push_back(SampleRecord{s.t, state.X_WG, cs});
  }

  out.runs = RemoveFlicker(BuildRuns(out.states, stable), times, params.flicker_window);
  out.transitions = ExtractTransitions(out.runs);
  out.program = GenerateProgram(scene, records, out.runs, &out.transitions, params.skill);
  out.program.name = scene.name() + (demo.name.empty() ? "" : " / " + demo.name);
  auto& prov = out.program.provenance;
  prov.scene_name = scene.name();
  prov.scene_sha256 = scene_sha256;
  prov.demonstration = demo.name;
  prov.demonstration_sha256 = demo.sha256;
  prov.samples = out.samples;
  prov.parameters = {{"delta_on", params.contact.delta_on},
                     {"delta_off", params.contact.delta_off},
                     {"theta_n", params.contact.theta_n},
                     {"theta_par", params.contact.theta_par},
                     {"mu", params.contact.mu},
                     {"flicker_window", params.flicker_window},
                     {"motion_window", params.skill.motion_window},
                     {"approach_distance", params.skill.approach_distance},
                     {"transfer_distance", params.skill.transfer_distance},
                     {"force_threshold", params.skill.force_threshold}};
  for (const auto& t : out.transitions) {
    if (!t.valid) out.warnings.push_back("transition at sample " + std::to_string(t.first) + ": " + t.note);
  }
  if (Status s = program::ValidateProgram(out.program); !s.ok()) {
    return Status::Internal("generated program is invalid: " + s.message());
  }
  return out;
}

}  // namespace virep::teach
