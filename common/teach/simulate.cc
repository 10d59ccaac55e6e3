#include "common/teach/simulate.h"

#include <cmath>

namespace virep::teach {

Result<std::vector<SimFrame>> Simulate(const world::Scene& scene, const Demonstration& demo, long every,
                                       const dlo::ElasticOptions& options) {
  if (demo.samples.empty()) return Status::InvalidArgument("the demonstration has no samples");
  if (every < 0) return Status::InvalidArgument("--every must be >= 0");
  Result<dlo::DloModel> model = dlo::DloModel::FromSpec(scene.dlo(), options);
  if (!model.ok()) return model.status();
  dlo::DloState state = dlo::MakeInitialState(*model, scene.dlo().initial_gripper);
  std::vector<SimFrame> frames;
  const long n = static_cast<long>(demo.samples.size());
  for (long i = 0; i < n; ++i) {
    const DemoSample& s = demo.samples[i];
    if (!std::isfinite(s.t) || (i > 0 && !(s.t > demo.samples[i - 1].t))) {
      return Status::InvalidArgument("sample " + std::to_string(i) + ": time does not increase");
    }
    const double dt = i == 0 ? 1e-3 : s.t - demo.samples[i - 1].t;
    const dlo::StepOutput out = dlo::Step(*model, dlo::StepInput{s.X_WD, s.grip, dt, &scene}, &state);
    const bool report = every > 0 ? (i % every == 0 || i == n - 1) : i == n - 1;
    if (report) frames.push_back(SimFrame{i, s.t, state.p_WN, state.X_WG, out.clamp, out.contacts, out.recovered});
  }
  return frames;
}

}  // namespace virep::teach
