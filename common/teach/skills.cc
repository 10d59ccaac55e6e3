#include "common/teach/skills.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace virep::teach {

namespace {

using Eigen::Vector3d;

std::string Cls(const std::string& c) { return c.empty() ? "N" : c; }

const char* KindName(contact::FeatureKind k) {
  switch (k) {
    case contact::FeatureKind::kFace: return "face";
    case contact::FeatureKind::kEdge: return "edge";
    case contact::FeatureKind::kVertex: return "vertex";
  }
  return "?";
}

const contact::SingleContact* ContactOn(const contact::ContactState& s, int object_id) {
  for (const auto& c : s.contacts) {
    if (c.object_id == object_id) return &c;
  }
  return nullptr;
}

// Unit wrench (F, M / ell) exerted on the gripper by a unit contact force along n at x.
Eigen::Matrix<double, 6, 1> UnitWrench(const contact::SingleContact& c, const geometry::Pose& X_WG,
                                       double ell) {
  const Eigen::Matrix3d R_GW = X_WG.linear().transpose();
  Eigen::Matrix<double, 6, 1> w;
  w.head<3>() = R_GW * c.n_W;
  w.tail<3>() = R_GW * ((c.p_WX - X_WG.translation()).cross(c.n_W)) / ell;
  return w;
}

geometry::Pose FeatureFrame(const world::Scene& scene, const contact::SingleContact& c) {
  const auto& poly = scene.objects()[c.object_index].shape;
  const Vector3d z = c.n_W.normalized();
  Vector3d x;
  if (c.kind == contact::FeatureKind::kEdge) {
    x = poly.EdgeDirection(c.feature);
  } else if (c.kind == contact::FeatureKind::kFace) {
    x = poly.EdgeDirection(poly.faces()[c.feature].edges[0]);
  } else {
    x = z.unitOrthogonal();
  }
  x = (x - x.dot(z) * z);
  if (x.norm() < 1e-9) x = z.unitOrthogonal();
  x.normalize();
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  return geometry::MakePose(c.p_WY, R);
}

}  // namespace

std::string SkillFor(const Transition& t) {
  if (t.changes.empty()) return "TransferTo";
  const ContactChange& a = t.changes.front();
  if (t.changes.size() == 1) {
    if (a.before.empty()) return "EstablishContact";
    if (a.after.empty()) return "ReleaseContact";
    if (a.before == "V/F" && a.after == "E/F") return "LayDown";
    if (a.before == "E/F" && a.after == "V/F") return "LiftUp";
    if (a.before == "E/F" && a.after == "E/E-2") return "MoveToEdge";
    if (a.before == "E/E-2" && a.after == "E/F") return "LayDown";
    return "ChangeContact";
  }
  const ContactChange& b = t.changes.back();
  const std::string from = Cls(a.before), mid = Cls(a.after), to = Cls(b.after);
  if (from == "N") return "EstablishContact";
  if (from == "V/F" && mid == "V/E" && to == "N") return "MoveToEdge";
  if (from == "V/F" && mid == "V/E" && to == "V/F") return "MoveAroundEdge";
  if (from == "V/F" && mid == "V/E" && to == "E/E-2") return "DrawOverEdge";
  if (from == "E/E-2" && mid == "V/E" && (to == "N" || to == "V/F")) return "PullOffEdge";
  if (from == "E/E-2" && mid == "E/V") return "SlideAlongEdge";
  if (to == "N") return "ReleaseContact";
  return "ChangeContact";
}

program::Program GenerateProgram(const world::Scene& scene, const std::vector<SampleRecord>& samples,
                                 const std::vector<Run>& runs, std::vector<Transition>* transitions,
                                 const SkillParams& params) {
  VIREP_THROW_UNLESS(transitions != nullptr);
  VIREP_THROW_UNLESS(runs.empty() || runs.back().last < static_cast<long>(samples.size()));
  program::Program prog;
  const double ell = scene.dlo().length;
  prog.dlo = {scene.dlo().model, scene.dlo().length, scene.dlo().radius, scene.dlo().grasp};

  auto position = [&](long k) -> Vector3d { return samples[k].X_WG.translation(); };
  // Gripper path length between samples a <= b.
  auto path = [&](long a, long b) {
    double s = 0;
    for (long k = a; k < b; ++k) s += (position(k + 1) - position(k)).norm();
    return s;
  };

  std::vector<program::Step> steps;
  for (Transition& t : *transitions) {
    t.skill = SkillFor(t);
    program::Step s;
    s.skill = t.skill;
    s.from_state = t.from;
    s.via_state = t.via;
    s.to_state = t.to;
    s.demo_sample = t.first;
    s.demo_time = samples[t.first].t;
    s.valid = t.valid;
    s.note = t.note;
    const long ti = t.first;
    const long run_start = runs[t.from_run].first;
    s.goal = samples[t.to_first].X_WG;

    // Motion direction M: mean gripper displacement over the last motion_window of path. The
    // window stops at a pause (the operator's intent starts with the motion after it) and at
    // the start of the from run; speed is path over moving time.
    constexpr double kStill = 1e-6;    // m per sample: below this the hand is at rest.
    constexpr double kPause = 0.05;    // s of rest that separates two motions.
    long back = ti;
    double travelled = 0, moving_time = 0, resting = 0;
    while (back > run_start && travelled < params.motion_window) {
      const double step = (position(back) - position(back - 1)).norm();
      const double dt = samples[back].t - samples[back - 1].t;
      if (step < kStill) {
        resting += dt;
        if (resting >= kPause && travelled > 0) break;
      } else {
        resting = 0;
        travelled += step;
        moving_time += dt;
      }
      --back;
    }
    const Vector3d disp = position(ti) - position(back);
    const bool from_free = t.from == "N";
    if (disp.norm() > 5e-4) {
      s.has_direction = true;
      s.direction_W = disp.normalized();
      s.speed = std::clamp(moving_time > 0 ? travelled / moving_time : params.min_speed,
                           params.min_speed, params.max_speed);
      // From free space a TransferTo brings the gripper to the approach pose first, so the
      // search is 2 d_app; in contact the skill may need the demonstrated travel and more.
      const double along = (position(ti) - position(run_start)).dot(s.direction_W);
      s.max_travel = from_free ? 2.0 * params.approach_distance
                               : std::max(2.0 * params.approach_distance, 1.5 * along);
      s.approach = samples[ti].X_WG;
      s.approach.translation() -= params.approach_distance * s.direction_W;
    } else {
      s.speed = params.min_speed;
      s.max_travel = 2.0 * params.approach_distance;
      s.approach = samples[run_start].X_WG;
    }

    // LayDown / LiftUp are rotations: their axis and angle over the from run.
    if (s.skill == "LayDown" || s.skill == "LiftUp") {
      const Eigen::AngleAxisd rot(samples[ti].X_WG.linear() *
                                  samples[run_start].X_WG.linear().transpose());
      if (std::abs(rot.angle()) > 1.0 * M_PI / 180.0) {
        s.has_rotation = true;
        s.rotation_axis_W = rot.axis().normalized();
        s.rotation_angle = rot.angle();
      }
    }

    // Feature frame, features, detection: from the changing contact, after (or before) it.
    const ContactChange& first_change = t.changes.front();
    const ContactChange& last_change = t.changes.back();
    const contact::SingleContact* before =
        ti > 0 ? ContactOn(samples[ti - 1].state, first_change.object_id) : nullptr;
    const contact::SingleContact* after =
        ContactOn(samples[std::min<long>(t.to_first, samples.size() - 1)].state,
                  last_change.object_id);
    if (first_change.before.empty()) before = nullptr;
    if (last_change.after.empty()) after = nullptr;
    const contact::SingleContact* frame_contact = after ? after : before;
    if (frame_contact) {
      s.X_WF = FeatureFrame(scene, *frame_contact);
      s.frame_feature = program::FeatureRef{frame_contact->object_id,
                                            KindName(frame_contact->kind), frame_contact->feature};
      if (s.has_direction) s.direction_F = s.X_WF.linear().transpose() * s.direction_W;
      s.orientation_F = geometry::QuaternionWxyz(
          geometry::MakePose(Vector3d::Zero(), s.X_WF.linear().transpose() *
                                                   samples[ti].X_WG.linear()));
    }
    for (const auto* c : {before, after}) {
      if (!c) continue;
      program::FeatureRef ref{c->object_id, KindName(c->kind), c->feature};
      if (std::find(s.features.begin(), s.features.end(), ref) == s.features.end()) {
        s.features.push_back(ref);
      }
    }
    Eigen::Matrix<double, 6, 1> delta = Eigen::Matrix<double, 6, 1>::Zero();
    if (after) delta += UnitWrench(*after, samples[t.to_first].X_WG, ell);
    if (before) delta -= UnitWrench(*before, samples[ti - 1].X_WG, ell);
    if (delta.norm() > 1e-9) {
      delta.normalize();
      for (int i = 0; i < 6; ++i) s.detect.alpha[i] = delta[i];
    }
    s.detect.lever_length = ell;
    s.detect.threshold = params.force_threshold;
    s.detect.shape = (t.via && last_change.after.empty()) ? "step" : "kink";
    s.detect.source = "geometric: unit contact-wrench change (the rigid RLO computes no forces)";
    s.on_fail.retract_distance = params.approach_distance;
    steps.push_back(std::move(s));
  }

  // TransferTo before skills that start from a moving N run, to the skill's approach pose, and
  // at the end if the demonstration ends with such a move.
  auto transfer = [&](long first, const geometry::Pose& goal) {
    program::Step tr;
    tr.skill = "TransferTo";
    tr.from_state = tr.to_state = "N";
    tr.demo_sample = first;
    tr.demo_time = samples[first].t;
    tr.goal = goal;
    tr.approach = samples[first].X_WG;
    const Vector3d d = tr.goal.translation() - tr.approach.translation();
    if (d.norm() > 1e-6) {
      tr.has_direction = true;
      tr.direction_W = d.normalized();
    }
    tr.speed = params.max_speed * 4.0;  // Free motion: position control.
    tr.max_travel = std::max(d.norm(), 1e-3);
    tr.detect.shape = "none";
    tr.detect.threshold = params.force_threshold;
    tr.detect.alpha = {0, 0, 0, 0, 0, 0};
    tr.detect.source = "unexpected contact stops a transfer";
    tr.on_fail.on_no_transition = "none";
    tr.on_fail.on_unexpected_state = "stop_and_report";
    return tr;
  };
  std::vector<program::Step> with_transfers;
  for (size_t i = 0; i < steps.size(); ++i) {
    const Run& from = runs[(*transitions)[i].from_run];
    if (from.state == "N" && path(from.first, (*transitions)[i].first) > params.transfer_distance) {
      with_transfers.push_back(transfer(from.first, steps[i].approach));
    }
    with_transfers.push_back(std::move(steps[i]));
  }
  if (!runs.empty() && runs.back().state == "N" &&
      path(runs.back().first, runs.back().last) > params.transfer_distance) {
    with_transfers.push_back(transfer(runs.back().first, samples[runs.back().last].X_WG));
  }
  for (size_t i = 0; i < with_transfers.size(); ++i) with_transfers[i].index = static_cast<int>(i);
  prog.steps = std::move(with_transfers);
  return prog;
}

}  // namespace virep::teach
