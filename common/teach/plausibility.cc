#include "common/teach/plausibility.h"

#include <cmath>
#include <cstdio>

namespace virep::teach {

namespace {

bool Inside(const geometry::Aabb& box, const Eigen::Vector3d& p) {
  return (p.array() >= box.lo.array()).all() && (p.array() <= box.hi.array()).all();
}

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

Status ValidateMotionLimits(const MotionLimits& m) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (!positive(m.max_speed) || !positive(m.max_angular_speed)) {
    return Status::InvalidArgument("motion limits: max_speed and max_angular_speed must be positive");
  }
  if (!positive(m.min_nominal_step) || !(m.min_nominal_step < m.max_nominal_step) || !(m.max_nominal_step <= m.max_step) ||
      !std::isfinite(m.max_step)) {
    return Status::InvalidArgument("motion limits: need 0 < min_nominal_step < max_nominal_step <= max_step");
  }
  if (!(std::isfinite(m.hold_glitch) && m.hold_glitch >= 0) || !positive(m.catch_up_speed) || !positive(m.catch_up_rate) ||
      !(m.catch_up_speed < m.max_speed) || !(m.catch_up_rate < m.max_angular_speed)) {
    return Status::InvalidArgument(
        "motion limits: need hold_glitch >= 0, 0 < catch_up_speed < max_speed, 0 < catch_up_rate < max_angular_speed");
  }
  return Status::Ok();
}

geometry::Pose StepTowards(const geometry::Pose& from, const geometry::Pose& to, double max_distance,
                           double max_angle, std::array<double, 4>* wxyz) {
  const Eigen::Vector3d d = to.translation() - from.translation();
  const double dist = d.norm();
  const Eigen::Vector3d p = dist > max_distance ? Eigen::Vector3d(from.translation() + d * (max_distance / dist))
                                                : Eigen::Vector3d(to.translation());
  const Eigen::Quaterniond qa(from.linear()), qb(to.linear());
  const double angle = qa.angularDistance(qb);
  Eigen::Quaterniond q = angle > max_angle ? qa.slerp(max_angle / angle, qb) : qb;
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  *wxyz = {q.w(), q.x(), q.y(), q.z()};
  return geometry::PoseFromPositionQuaternion(p, *wxyz).value();
}

const char* ToString(PoseVerdict v) {
  switch (v) {
    case PoseVerdict::kOk: return "ok";
    case PoseVerdict::kNotFinite: return "not finite";
    case PoseVerdict::kOutsideWorkspace: return "outside the workspace";
    case PoseVerdict::kTooFast: return "faster than a hand";
    case PoseVerdict::kTurnsTooFast: return "turning faster than a hand";
  }
  return "?";
}

PoseVerdict PoseGate::Check(double t, const geometry::Pose& X, double* rate) const {
  if (!std::isfinite(t) || !X.matrix().allFinite()) return PoseVerdict::kNotFinite;
  if (!Inside(workspace_, X.translation())) return PoseVerdict::kOutsideWorkspace;
  if (!has_reference_ || !(t > t_ref_)) return PoseVerdict::kOk;
  const double dt = t - t_ref_;
  const double speed = (X.translation() - X_ref_.translation()).norm() / dt;
  if (speed > limits_.max_speed) {
    if (rate) *rate = speed;
    return PoseVerdict::kTooFast;
  }
  const Eigen::AngleAxisd turn(X_ref_.linear().transpose() * X.linear());
  const double angular = std::abs(turn.angle()) / dt;
  if (angular > limits_.max_angular_speed) {
    if (rate) *rate = angular;
    return PoseVerdict::kTurnsTooFast;
  }
  return PoseVerdict::kOk;
}

void PoseGate::Use(double t, const geometry::Pose& X) {
  has_reference_ = true;
  t_ref_ = t;
  X_ref_ = X;
}

PlausibilityChecker::PlausibilityChecker(const geometry::Aabb& workspace, const MotionLimits& limits,
                                         std::string source)
    : gate_(workspace, limits), limits_(limits), source_(std::move(source)) {}

// "demo.csv: sample 99 (line 102, t = 0.099 s)"
std::string PlausibilityChecker::Where(long index, double t, long line, bool with_source) const {
  char buf[96];
  if (line >= 0) {
    std::snprintf(buf, sizeof buf, "sample %ld (line %ld, t = %.6g s)", index, line, t);
  } else {
    std::snprintf(buf, sizeof buf, "sample %ld (t = %.6g s)", index, t);
  }
  return (source_.empty() || !with_source ? "" : source_ + ": ") + buf;
}

Status PlausibilityChecker::Add(const DemoSample& s, long line) {
  // Steps are differences of sample times: a step of exactly a limit may round beyond it.
  constexpr double kRoundOff = 1e-9;  // relative
  const long i = n_++;
  if (i > 0) {
    const double dt = s.t - t_prev_;
    if (dt > limits_.max_step * (1 + kRoundOff)) {
      return Status::InvalidArgument(Where(i, s.t, line) + ": a gap of " + Number(dt) + " s after the previous sample (more than " +
                                     Number(limits_.max_step) + " s): split the demonstration there");
    }
    if ((dt < limits_.min_nominal_step * (1 - kRoundOff) || dt > limits_.max_nominal_step * (1 + kRoundOff)) &&
        off_rate_++ == 0) {
      first_off_ = i;
      first_off_line_ = line;
      first_off_t_ = s.t;
    }
  }
  t_prev_ = s.t;
  double rate = 0.0;
  const PoseVerdict v = gate_.Check(s.t, s.X_WD, &rate);
  if (v == PoseVerdict::kOutsideWorkspace) {
    const Eigen::Vector3d& p = s.X_WD.translation();
    return Status::InvalidArgument(Where(i, s.t, line) + ": device position (" + Number(p.x()) + ", " + Number(p.y()) + ", " +
                                   Number(p.z()) + ") m is outside the scene's workspace");
  }
  if (v == PoseVerdict::kTooFast || v == PoseVerdict::kTurnsTooFast) {
    return Status::InvalidArgument(Where(i, s.t, line) + ": the device moves " + Number(rate) +
                                   (v == PoseVerdict::kTooFast ? " m/s (limit " + Number(limits_.max_speed) + " m/s)"
                                                               : " rad/s (limit " + Number(limits_.max_angular_speed) + " rad/s)") +
                                   ", faster than a hand");
  }
  if (v == PoseVerdict::kNotFinite) return Status::InvalidArgument(Where(i, s.t, line) + ": pose is not finite");
  gate_.Use(s.t, s.X_WD);
  return Status::Ok();
}

void PlausibilityChecker::Finish(std::vector<std::string>* warnings) const {
  if (off_rate_ == 0 || !warnings) return;
  warnings->push_back(std::to_string(off_rate_) + " of " + std::to_string(n_ - 1) + " time steps are outside " +
                      Number(limits_.min_nominal_step * 1e3) + "-" + Number(limits_.max_nominal_step * 1e3) +
                      " ms (nominal 1 ms), first at " + Where(first_off_, first_off_t_, first_off_line_, false) +
                      ": the simulation and the time windows depend on the step");
}

Status CheckPlausible(const Demonstration& demo, const geometry::Aabb& workspace, const MotionLimits& limits,
                      std::vector<std::string>* warnings) {
  VIREP_RETURN_IF_ERROR(ValidateMotionLimits(limits));
  PlausibilityChecker checker(workspace, limits, demo.name);
  for (size_t i = 0; i < demo.samples.size(); ++i) {
    VIREP_RETURN_IF_ERROR(checker.Add(demo.samples[i], i < demo.lines.size() ? demo.lines[i] : -1));
  }
  checker.Finish(warnings);
  return Status::Ok();
}

}  // namespace virep::teach
