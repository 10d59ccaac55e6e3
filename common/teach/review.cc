#include "common/teach/review.h"

#include <algorithm>
#include <cmath>

#include "common/contact/composite.h"

namespace virep::teach {

namespace {

ViewFrame MakeFrame(long index, const TeachInput& in, const TeachOutput& out, const TeachingSession& session) {
  ViewFrame f;
  f.index = index;
  f.t = in.t;
  const dlo::DloState& dlo = session.dlo_state();
  f.nodes.assign(dlo.p_WN.begin(), dlo.p_WN.end());
  f.X_WG = dlo.X_WG;
  f.X_WD = out.X_WD_used;
  f.force = out.dlo.device.force;
  if (out.state != nullptr) {
    for (const contact::SingleContact& c : out.state->contacts) f.contacts.push_back({c.p_WY, c.n_W, c.cls, c.object_id});
    f.state = out.state->ToString();
  }
  return f;
}

// The first time of the grid next + k * period (k >= 1) after t >= next.
double NextAfter(double next, double t, double period) { return next + period * (std::floor((t - next) / period) + 1.0); }

}  // namespace

Result<Review> BuildReview(const world::Scene& scene, const std::string& scene_sha256, const Demonstration& demo,
                           const PipelineParams& params, const ReviewOptions& options) {
  if (!(options.frame_period > 0.0) || !std::isfinite(options.frame_period) || !(options.force_period > 0.0) ||
      !std::isfinite(options.force_period) || options.max_frames < 2) {
    return Status::InvalidArgument("review: frame and force periods must be positive and finite, max_frames >= 2");
  }
  VIREP_RETURN_IF_ERROR(CheckDemo(demo));
  const long n = static_cast<long>(demo.samples.size());
  const double duration = demo.samples.back().t - demo.samples.front().t;
  Review review;
  // A longer demonstration gets sparser frames, never more than max_frames (plus the last).
  review.frame_period = std::max(options.frame_period, duration / static_cast<double>(options.max_frames - 1));
  const double force_period = std::max(options.force_period, duration / static_cast<double>(options.max_frames));
  long k = 0;
  double next_frame = demo.samples.front().t, next_force = next_frame;
  auto observe = [&](const TeachInput& in, const TeachOutput& out, const TeachingSession& session) {
    if (in.t >= next_frame || k == n - 1) {
      review.frames.push_back(MakeFrame(k, in, out, session));
      next_frame = NextAfter(next_frame, in.t, review.frame_period);
    }
    if (in.t >= next_force) {
      review.force_t.push_back(in.t);
      review.force_norm.push_back(out.dlo.device.force.norm());
      next_force = NextAfter(next_force, in.t, force_period);
    }
    ++k;
  };
  Result<AnalysisResult> analysis = Analyze(scene, scene_sha256, demo, params, observe);
  if (!analysis.ok()) return analysis.status();
  review.analysis = std::move(*analysis);
  return review;
}

}  // namespace virep::teach
