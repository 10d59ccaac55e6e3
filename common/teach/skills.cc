#include "common/teach/skills.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/base/check.h"
#include "common/dlo/dlo.h"

namespace virep::teach {

namespace {

using Eigen::Vector3d;

const char* KindName(contact::FeatureKind k) {
  switch (k) {
    case contact::FeatureKind::kFace: return "face";
    case contact::FeatureKind::kEdge: return "edge";
    case contact::FeatureKind::kVertex: return "vertex";
  }
  return "?";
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

// The force a held elastic DLO carries at a contact `a` (m) from the gripper along unit n at
// angle phi to the chord: along it until it buckles (Euler's clamped-free column,
// pi^2 EI / 4 a^2), across it until its end turns by kCarryTurn (a cantilever's end slope,
// P a^2 / 2 EI), combined as compliances: 1 / P = |cos phi| / P_along + |sin phi| / P_across.
constexpr double kCarryTurn = 5.0 * M_PI / 180.0;  // rad: well inside a contact class (theta_n 10 deg)
double CarriedForce(const world::DloSpec& d, double a, double cos_phi) {
  const double EI = d.youngs_modulus * M_PI * std::pow(d.radius, 4) / 4.0;
  a = std::max(a, d.radius);
  const double along = M_PI * M_PI * EI / (4.0 * a * a), across = 2.0 * EI * kCarryTurn / (a * a);
  const double c = std::min(1.0, std::abs(cos_phi)), s = std::sqrt(1.0 - c * c);
  return 1.0 / (c / along + s / across);
}

// S = alpha . (F, M / ell) of what the DLO exerts on the gripper at sample k, in the tool frame
// and payload-compensated, as the robot's wrist sensor reads it (common/exec/cell.h).
double SensedSignal(const world::Scene& scene, const DemoTrace& trace, long k, const program::DetectSpec& d) {
  const world::DloSpec& spec = scene.dlo();
  const double mass = spec.density * M_PI * spec.radius * spec.radius * spec.length;  // as DloModel's
  const dlo::Wrench w = dlo::PayloadCompensated(trace.X_WG(k), trace.clamp()[k], mass,
                                                Vector3d(0.5 * spec.length - spec.grasp, 0, 0), scene.gravity());
  return program::DetectSignal(d, w.force, w.torque);
}

// An unload's travel after its detection, from the demonstration: along M from where the load
// along alpha was kUnloadFraction gone to the release (sample ti), the move starting at the
// lowest point along M of the from run. When no load above the threshold unloads (a cable
// lying against a face with next to no force), nothing can be sensed: the whole demonstrated
// travel to the release. 0 when the model computes no forces.
double DemonstratedReleaseTravel(const world::Scene& scene, const DemoTrace& trace, long run_start, long ti,
                                 const program::Step& s) {
  if (scene.dlo().model != "elastic" || ti <= run_start || trace.clamp().size() <= static_cast<size_t>(ti)) return 0.0;
  const Vector3d& M = s.direction_W;
  long k0 = ti;
  for (long k = ti; k >= run_start; --k) {
    if (M.dot(trace.position(k)) < M.dot(trace.position(k0)) - 1e-7) k0 = k;
  }
  const double s0 = SensedSignal(scene, trace, k0, s.detect);
  const double load = SensedSignal(scene, trace, ti, s.detect) - s0;
  if (!(load > s.detect.threshold)) return std::max(0.0, M.dot(trace.position(ti) - trace.position(k0)));
  long k80 = k0;
  while (k80 < ti && SensedSignal(scene, trace, k80, s.detect) - s0 < program::kUnloadFraction * load) ++k80;
  return std::max(0.0, M.dot(trace.position(ti) - trace.position(k80)));
}

}  // namespace

std::string SkillFor(const Transition& t) {
  using C = contact::ContactClass;
  if (t.changes.empty()) return "TransferTo";
  const ContactChange& a = t.changes.front();
  if (t.first_step_changes >= t.changes.size()) {
    // One contact event; several changes only on the parts of one group, touched or left together.
    const auto all = [&](auto pred) { return std::all_of(t.changes.begin(), t.changes.end(), pred); };
    if (all([](const ContactChange& c) { return !c.before; })) return "EstablishContact";
    if (all([](const ContactChange& c) { return !c.after; })) return "ReleaseContact";
    if (t.changes.size() > 1) return "ChangeContact";
    const MaybeClass from = a.before_class(), to = a.after_class();
    if (from == C::kVF && to == C::kEF) return "LayDown";
    if (from == C::kEF && to == C::kVF) return "LiftUp";
    if (from == C::kEF && to == C::kEE2) return "MoveToEdge";
    if (from == C::kEE2 && to == C::kEF) return "LayDown";
    return "ChangeContact";
  }
  const ContactChange& b = t.changes.back();
  const MaybeClass from = a.before_class(), mid = a.after_class(), to = b.after_class();
  if (!from) return "EstablishContact";
  if (from == C::kVF && mid == C::kVE && !to) return "MoveToEdge";
  if (from == C::kVF && mid == C::kVE && to == C::kVF) return "MoveAroundEdge";
  if (from == C::kVF && mid == C::kVE && to == C::kEE2) return "DrawOverEdge";
  if (from == C::kEE2 && mid == C::kVE && (!to || to == C::kVF)) return "PullOffEdge";
  if (from == C::kEE2 && mid == C::kEV) return "SlideAlongEdge";
  if (!to) return "ReleaseContact";
  return "ChangeContact";
}

namespace {

// Gripper path length between samples a <= b.
double PathLength(const DemoTrace& trace, long a, long b) {
  double s = 0;
  for (long k = a; k < b; ++k) s += (trace.position(k + 1) - trace.position(k)).norm();
  return s;
}

// Stage 1: what the transition says (skill, states, where in the demonstration, goal).
program::Step StepHeader(const DemoTrace& trace, const Transition& t) {
  program::Step s;
  s.skill = t.skill;
  s.from_state = t.from.ToString();
  if (t.via) s.via_state = t.via->ToString();
  s.to_state = t.to.ToString();
  s.demo_sample = t.first;
  s.demo_time = trace.t(t.first);
  s.valid = t.valid;
  s.note = t.note;
  s.goal = trace.X_WG(t.to_first);
  return s;
}

// Stage 2: motion direction M = mean gripper displacement over the last motion_window of path
// before the transition. The window stops at a pause (the operator's intent starts with the
// motion after it) and at the start of the from run; speed is path over moving time.
void SetMotion(const DemoTrace& trace, const Transition& t, long run_start, const SkillParams& params,
               program::Step* s) {
  constexpr double kStill = 1e-6;    // m per sample: below this the hand is at rest.
  constexpr double kPause = 0.05;    // s of rest that separates two motions.
  constexpr double kMinMotion = 5e-4;  // m: less net displacement gives no direction.
  const long ti = t.first;
  long back = ti;
  double travelled = 0, moving_time = 0, resting = 0;
  while (back > run_start && travelled < params.motion_window) {
    const double step = (trace.position(back) - trace.position(back - 1)).norm();
    const double dt = trace.t(back) - trace.t(back - 1);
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
  const Vector3d disp = trace.position(ti) - trace.position(back);
  if (disp.norm() <= kMinMotion) {
    s->speed = params.min_speed;
    s->max_travel = 2.0 * params.approach_distance;
    s->approach = trace.X_WG(run_start);
    return;
  }
  s->has_direction = true;
  s->direction_W = disp.normalized();
  s->speed = std::clamp(moving_time > 0 ? travelled / moving_time : params.min_speed, params.min_speed,
                        params.max_speed);
  // From free space a TransferTo brings the gripper to the approach pose first, so the search
  // is 2 d_app; in contact the skill may need the demonstrated travel and more.
  const double along = (trace.position(ti) - trace.position(run_start)).dot(s->direction_W);
  s->max_travel = t.from.empty() ? 2.0 * params.approach_distance
                                 : std::max(2.0 * params.approach_distance, 1.5 * along);
  s->rotation_travel = std::clamp(along, 1e-3, s->max_travel);  // A turn is made as demonstrated.
  s->approach = trace.X_WG(ti);
  s->approach.translation() -= params.approach_distance * s->direction_W;
}

// Stage 3: LayDown / LiftUp are rotations: their axis and angle over the from run.
void SetRotation(const DemoTrace& trace, long ti, long run_start, program::Step* s) {
  constexpr double kMinAngle = 1.0 * M_PI / 180.0;
  const double travel = s->rotation_travel;
  s->rotation_travel = 0;
  if (s->skill != "LayDown" && s->skill != "LiftUp") return;
  const Eigen::AngleAxisd rot(trace.X_WG(ti).linear() * trace.X_WG(run_start).linear().transpose());
  if (std::abs(rot.angle()) <= kMinAngle) return;
  s->rotation_travel = travel;
  s->has_rotation = true;
  s->rotation_axis_W = rot.axis().normalized();
  s->rotation_angle = rot.angle();
}

// The last sample of the run that starts at `first` (`first` itself if none does).
long RunEnding(const std::vector<Run>& runs, long first) {
  for (const Run& r : runs) {
    if (r.first == first) return r.last;
  }
  return first;
}

// The turn the demonstration made on about the skill's axis, beyond the transition, while it
// stayed in the new state (samples from .. to), bounded by params.
double DemonstratedTurnMargin(const DemoTrace& trace, long from, long to, const program::Step& s,
                              const SkillParams& params) {
  const Eigen::Matrix3d R0 = trace.X_WG(from).linear();
  const Vector3d axis = std::copysign(1.0, s.rotation_angle) * s.rotation_axis_W;
  double most = 0;
  for (long i = from; i <= to; ++i) {
    const Eigen::AngleAxisd on(trace.X_WG(i).linear() * R0.transpose());
    most = std::max(most, on.angle() * on.axis().dot(axis));
  }
  return std::clamp(most, params.min_turn_margin, params.max_turn_margin);
}

// Stage 4: feature frame, features and detection, from the changing contact after (or before)
// the transition.
void SetFeaturesAndDetection(const world::Scene& scene, const DemoTrace& trace, const Transition& t,
                             long run_start, const SkillParams& params, program::Step* s) {
  const double ell = scene.dlo().length;
  const long ti = t.first;
  const ContactChange& first_change = t.changes.front();
  const ContactChange& last_change = t.changes.back();
  const contact::SingleContact* before =
      ti > 0 && first_change.before ? trace.ContactOn(ti - 1, first_change.object_id) : nullptr;
  const contact::SingleContact* after =
      last_change.after ? trace.ContactOn(t.to_first, last_change.object_id) : nullptr;
  if (const contact::SingleContact* frame_contact = after ? after : before) {
    s->X_WF = FeatureFrame(scene, *frame_contact);
    s->frame_feature =
        program::FeatureRef{frame_contact->object_id, KindName(frame_contact->kind), frame_contact->feature};
    if (s->has_direction) s->direction_F = s->X_WF.linear().transpose() * s->direction_W;
    s->orientation_F = geometry::QuaternionWxyz(
        geometry::MakePose(Vector3d::Zero(), s->X_WF.linear().transpose() * trace.X_WG(ti).linear()));
  }
  for (const auto* c : {before, after}) {
    if (!c) continue;
    program::FeatureRef ref{c->object_id, KindName(c->kind), c->feature};
    if (std::find(s->features.begin(), s->features.end(), ref) == s->features.end()) s->features.push_back(ref);
  }
  // A turn lays the DLO down about where it touched: that point (tool frame) is the pivot, and
  // what comes is the new contact's wrench (the touching end, turned about, carries none).
  const bool turning = s->has_rotation && before && after;
  if (turning) s->rotation_pivot_T = trace.X_WG(ti - 1).inverse() * before->p_WX;
  Eigen::Matrix<double, 6, 1> delta = Eigen::Matrix<double, 6, 1>::Zero();
  if (after) delta += UnitWrench(*after, trace.X_WG(t.to_first), ell);
  if (before && !turning) delta -= UnitWrench(*before, trace.X_WG(ti - 1), ell);
  if (delta.norm() > 1e-9) {
    delta.normalize();
    for (int i = 0; i < 6; ++i) s->detect.alpha[i] = delta[i];
  }
  s->detect.lever_length = ell;
  const bool unload = s->skill == "ReleaseContact" || s->skill == "PullOffEdge";
  s->detect.rule = turning ? "turn" : (unload ? "unload" : "rise");
  s->detect.threshold = unload ? params.release_threshold : params.force_threshold;
  s->detect.shape = (t.via && !last_change.after) ? "step" : "kink";
  s->detect.source = "geometric: unit contact-wrench change (the rigid RLO computes no forces)";
  if (scene.dlo().model == "elastic") {
    // A soft cable bends away before it pushes 2 N; what it leaves stays touched until its sag
    // is lifted (the paper's elastic cable: 0.045 N across at its end, 12 mm).
    char note[200];
    if (unload) {
      s->detect.release_travel += DemonstratedReleaseTravel(scene, trace, run_start, t.first, *s);
      std::snprintf(note, sizeof note, "geometric alpha; elastic DLO: release travel %.1f mm from the demonstration",
                    1000 * s->detect.release_travel);
    } else if (after) {
      const geometry::Pose X = trace.X_WG(t.to_first);
      const Vector3d chord = after->p_WX - X.translation();
      const double carried = CarriedForce(scene.dlo(), chord.norm(), chord.normalized().dot(after->n_W.normalized()));
      s->detect.threshold = std::clamp(params.carry_share * carried, params.release_threshold, s->detect.threshold);
      // Kept contacts slide while it moves: their friction can rise like the coming contact.
      if (!turning && trace.ContactsAt(t.to_first).size() > 1) s->detect.confirm_travel = params.confirm_travel;
      std::snprintf(note, sizeof note, "geometric alpha; elastic DLO: threshold %.0f %% of the %.3g N it carries at the contact (noise floor %.3g N)",
                    100 * params.carry_share, carried, params.release_threshold);
    }
    s->detect.source = note;
  }
  s->on_fail.retract_distance = params.approach_distance;
}

// Stage 5 (`contact-states.md` §5.4): alpha becomes the matched filter of the expected change
// delta (the unit alpha so far) against the sensor's noise, alpha = Sigma^-1 delta / |...|
// with Sigma = diag(sigma_F^2 x3, (sigma_M / ell)^2 x3) in w = (F, M / ell): it maximises
// alpha.delta / sqrt(alpha' Sigma alpha). The threshold is scaled by alpha.delta, so the
// contact force at which the move stops stays the one chosen above. Turns read |F| instead.
void MatchToSensorNoise(const SkillParams& params, program::Step* s) {
  program::DetectSpec& d = s->detect;
  if (d.rule != "rise" && d.rule != "unload") return;
  Eigen::Matrix<double, 6, 1> delta, alpha;
  for (int i = 0; i < 6; ++i) delta[i] = d.alpha[i];
  if (std::abs(delta.norm() - 1.0) > 1e-9) return;  // No expected change: alpha stays.
  const double var_f = params.sensor_force_noise * params.sensor_force_noise;
  const double var_m = std::pow(params.sensor_torque_noise / d.lever_length, 2);
  for (int i = 0; i < 6; ++i) alpha[i] = delta[i] / (i < 3 ? var_f : var_m);
  alpha.normalize();
  const double gain = alpha.dot(delta);
  for (int i = 0; i < 6; ++i) d.alpha[i] = alpha[i];
  d.threshold *= gain;
  char note[80];
  std::snprintf(note, sizeof note, "; matched to the sensor noise (threshold x %.3f)", gain);
  d.source += note;
}

// Douglas-Peucker on the gripper positions of samples [a, b]: the indices strictly between
// them that keep the path within `tol`.
void Simplify(const DemoTrace& trace, long a, long b, double tol, std::vector<long>* keep) {
  if (b - a < 2) return;
  const Vector3d pa = trace.position(a), d = trace.position(b) - pa;
  const double len2 = d.squaredNorm();
  long worst = -1;
  double worst_dist = tol;
  for (long i = a + 1; i < b; ++i) {
    const Vector3d v = trace.position(i) - pa;
    const double u = len2 > 0 ? std::clamp(v.dot(d) / len2, 0.0, 1.0) : 0.0;
    const double dist = (v - u * d).norm();
    if (dist > worst_dist) {
      worst_dist = dist;
      worst = i;
    }
  }
  if (worst < 0) return;
  Simplify(trace, a, worst, tol, keep);
  keep->push_back(worst);
  Simplify(trace, worst, b, tol, keep);
}

// The demonstrated path of a transfer from sample `first` up to where the gripper was last
// farther than the approach distance from sample `until` (the goal is the approach pose
// there), simplified to waypoints.
std::vector<geometry::Pose> TransferPath(const DemoTrace& trace, long first, long until, const SkillParams& params) {
  long end = until;
  while (end > first && (trace.position(end) - trace.position(until)).norm() < params.approach_distance) --end;
  std::vector<long> keep;
  Simplify(trace, first, end, params.transfer_tolerance, &keep);
  if (end > first && end < until) keep.push_back(end);
  if (keep.size() > program::kMaxWaypoints) keep.resize(program::kMaxWaypoints);
  std::vector<geometry::Pose> out;
  for (long i : keep) out.push_back(trace.X_WG(i));
  return out;
}

// A free motion from sample `first` to `goal` under position control through the
// demonstrated path up to sample `until`; an unexpected contact stops it.
program::Step TransferTo(const DemoTrace& trace, long first, long until, const geometry::Pose& goal,
                         const SkillParams& params) {
  program::Step tr;
  tr.skill = "TransferTo";
  tr.from_state = tr.to_state = "N";
  tr.demo_sample = first;
  tr.demo_time = trace.t(first);
  tr.goal = goal;
  tr.approach = trace.X_WG(first);
  tr.waypoints = TransferPath(trace, first, until, params);
  const Vector3d d = tr.goal.translation() - tr.approach.translation();
  if (d.norm() > 1e-6) {
    tr.has_direction = true;
    tr.direction_W = d.normalized();
  }
  tr.speed = params.max_speed * 4.0;  // Free motion: position control.
  double path = 0;  // Along the waypoints to the goal.
  Vector3d at = tr.approach.translation();
  for (const auto& w : tr.waypoints) {
    path += (w.translation() - at).norm();
    at = w.translation();
  }
  path += (tr.goal.translation() - at).norm();
  tr.max_travel = std::max(path, 1e-3);
  tr.detect.shape = "none";
  tr.detect.rule = "none";
  tr.detect.release_travel = 0;  // Nothing to leave (and a short transfer goes less than 2 mm).
  tr.detect.threshold = params.force_threshold;
  tr.detect.alpha = {0, 0, 0, 0, 0, 0};
  tr.detect.source = "unexpected contact stops a transfer";
  tr.on_fail.on_no_transition = "none";
  tr.on_fail.on_unexpected_state = "stop_and_report";
  return tr;
}

// The time a skill may take: twice its travel at its speed (acceleration, a slower robot) plus
// the settling time, so a timeout means the motion stalled, never that it was slow.
double TimeoutFor(const program::Step& s, const SkillParams& params) {
  return 2.0 * s.max_travel / s.speed + params.settle_time;
}

// Stage 5: a TransferTo before the first skill out of an N run with motion (to the skill's
// approach pose) and at the end if the demonstration ends with such a move. Transitions split
// from one run boundary follow each other with no free motion and get none between them.
std::vector<program::Step> WithTransfers(const DemoTrace& trace, const std::vector<Run>& runs,
                                         const std::vector<Transition>& transitions,
                                         std::vector<program::Step> steps, const SkillParams& params) {
  std::vector<program::Step> out;
  int last_from_run = -1;
  for (size_t i = 0; i < steps.size(); ++i) {
    const Transition& t = transitions[i];
    const Run& from = runs[t.from_run];
    if (from.state.empty() && t.from_run != last_from_run &&
        PathLength(trace, from.first, t.first) > params.transfer_distance) {
      out.push_back(TransferTo(trace, from.first, t.first, steps[i].approach, params));
    }
    last_from_run = t.from_run;
    out.push_back(std::move(steps[i]));
  }
  if (!runs.empty() && runs.back().state.empty() &&
      PathLength(trace, runs.back().first, runs.back().last) > params.transfer_distance) {
    SkillParams last = params;
    last.approach_distance = 0;  // The goal is the demonstration's last pose itself.
    out.push_back(TransferTo(trace, runs.back().first, runs.back().last, trace.X_WG(runs.back().last), last));
  }
  for (size_t i = 0; i < out.size(); ++i) out[i].index = static_cast<int>(i);
  return out;
}

}  // namespace

program::Program GenerateProgram(const world::Scene& scene, const DemoTrace& trace,
                                 const std::vector<Run>& runs, std::vector<Transition>* transitions,
                                 const SkillParams& params) {
  VIREP_THROW_UNLESS(transitions != nullptr);
  VIREP_THROW_UNLESS(runs.empty() || runs.back().last < trace.size());
  program::Program prog;
  prog.dlo = {scene.dlo().model, scene.dlo().length, scene.dlo().radius, scene.dlo().grasp};
  std::vector<program::Step> steps;
  for (Transition& t : *transitions) {
    t.skill = SkillFor(t);
    const long run_start = runs[t.from_run].first;
    program::Step s = StepHeader(trace, t);
    SetMotion(trace, t, run_start, params, &s);
    SetRotation(trace, t.first, run_start, &s);
    if (s.has_rotation) s.turn_margin = DemonstratedTurnMargin(trace, t.first, RunEnding(runs, t.to_first), s, params);
    SetFeaturesAndDetection(scene, trace, t, run_start, params, &s);
    MatchToSensorNoise(params, &s);
    steps.push_back(std::move(s));
  }
  prog.steps = WithTransfers(trace, runs, *transitions, std::move(steps), params);
  for (program::Step& s : prog.steps) s.timeout = TimeoutFor(s, params);
  return prog;
}

}  // namespace virep::teach
