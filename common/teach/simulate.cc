#include "common/teach/simulate.h"

#include "common/teach/pipeline.h"

namespace virep::teach {

Result<std::vector<SimFrame>> Simulate(const world::Scene& scene, const Demonstration& demo, long every,
                                       const dlo::ElasticOptions& options) {
  if (every < 0) return Status::InvalidArgument("--every must be >= 0");
  VIREP_RETURN_IF_ERROR(CheckDemo(demo));
  VIREP_RETURN_IF_ERROR(CheckPlausible(demo, scene.workspace(), MotionLimits{}, nullptr));
  PipelineParams params;
  params.dlo = options;
  SessionOptions so = ReplayOptions(demo, params);
  so.limits.keep_clamp = false;
  auto session = TeachingSession::Create(scene, "", so);
  if (!session.ok()) return session.status();
  std::vector<SimFrame> frames;
  const long n = static_cast<long>(demo.samples.size());
  for (long i = 0; i < n; ++i) {
    const DemoSample& s = demo.samples[i];
    const TeachOutput out = (*session)->Step(TeachInput{s.t, s.X_WD, s.grip});
    const bool report = every > 0 ? (i % every == 0 || i == n - 1) : i == n - 1;
    if (!report) continue;
    const dlo::DloState& st = (*session)->dlo_state();
    frames.push_back(SimFrame{i, s.t, st.p_WN, st.X_WG, out.dlo.clamp, out.dlo.contacts, out.dlo.recovered,
                               out.dlo.contacts_unsettled});
  }
  return frames;
}

}  // namespace virep::teach
