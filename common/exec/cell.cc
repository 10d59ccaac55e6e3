#include "common/exec/cell.h"

#include <algorithm>
#include <cmath>

namespace virep::exec {

Result<std::unique_ptr<SimCell>> SimCell::Create(const world::Scene& scene, const ExecOptions& options) {
  if (!(options.max_time > 0) || !std::isfinite(options.max_time) || options.max_time > 3600) {
    return Status::InvalidArgument("max_time must be in (0, 3600] s");
  }
  teach::SessionOptions so = options.session;
  so.per_sample_output = false;
  so.limits.max_samples = static_cast<long>(options.max_time / kTick) + 10;
  auto session = teach::TeachingSession::Create(scene, "", so);
  if (!session.ok()) return session.status();
  return std::unique_ptr<SimCell>(new SimCell(*std::move(session), options));
}

SimCell::SimCell(std::unique_ptr<teach::TeachingSession> session, const ExecOptions& options)
    : session_(std::move(session)), o_(options), rng_(options.seed), window_(std::max(1, options.sensor.average)) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 3; ++i) bias_[i] = o_.sensor.force_bias * u(rng_);
  for (int i = 3; i < 6; ++i) bias_[i] = o_.sensor.torque_bias * u(rng_);
  X_ = session_->scene().dlo().initial_gripper;
  const auto& m = session_->model();
  com_T_ = Eigen::Vector3d(0.5 * m.length() - m.grasp(), 0, 0);
  mass_ = m.mass();
}

void SimCell::Tick(const geometry::Pose& X) {
  t_ += kTick;
  X_ = X;
  const teach::TeachOutput out = session_->Step({t_, X, true});
  state_ = out.state;
  if (out.dlo.recovered) ++undone_;
  const Vec6 r = Read(out.dlo.device);
  sum_ += r - (filled_ == window_.size() ? window_[next_] : Vec6::Zero());
  window_[next_] = r;
  next_ = (next_ + 1) % window_.size();
  filled_ = std::min(filled_ + 1, window_.size());
}

void SimCell::Hold(double seconds) {
  for (double end = t_ + seconds; t_ < end - 0.5 * kTick;) Tick(X_);
}

// What the sensor reads: the wrench on the flange, payload-compensated, plus bias and noise.
Vec6 SimCell::Read(const dlo::Wrench& device) {
  const dlo::Wrench c = dlo::PayloadCompensated(X_, device, mass_, com_T_, session_->scene().gravity());
  std::normal_distribution<double> nf(0.0, o_.sensor.force_noise), nm(0.0, o_.sensor.torque_noise);
  Vec6 r;
  r.head<3>() = c.force;
  r.tail<3>() = c.torque;
  for (int i = 0; i < 3; ++i) r[i] += bias_[i] + nf(rng_);
  for (int i = 3; i < 6; ++i) r[i] += bias_[i] + nm(rng_);
  return r;
}

}  // namespace virep::exec
