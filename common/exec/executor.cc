#include "common/exec/executor.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <random>

#include <Eigen/Geometry>

#include "common/exec/cell.h"
#include "common/program/emit.h"

namespace virep::exec {

namespace {

using geometry::Pose;

constexpr double kTick = SimCell::kTick;

// S = alpha . (F, M / lever) (tool frame).
double Signal(const program::DetectSpec& d, const Vec6& w) { return program::DetectSignal(d, w.head<3>(), w.tail<3>()); }

// A tool path, u in [0, 1].
using Path = std::function<Pose(double)>;

// Straight: position and orientation interpolated together.
Path Line(const Pose& a, const Pose& b) {
  return [a, b](double u) {
    Pose X = Pose::Identity();
    X.translation() = a.translation() + u * (b.translation() - a.translation());
    X.linear() = Eigen::Quaterniond(a.linear()).slerp(u, Eigen::Quaterniond(b.linear())).toRotationMatrix();
    return X;
  };
}

// A turn about the pivot p (tool frame of `start`): start * T(p) R(u turn) T(-p).
Path Arc(const Pose& start, const Eigen::AngleAxisd& turn, const Eigen::Vector3d& p) {
  return [start, turn, p](double u) {
    Pose rel = Pose::Identity();
    rel.linear() = Eigen::AngleAxisd(u * turn.angle(), turn.axis()).toRotationMatrix();
    rel.translation() = p - rel.linear() * p;
    return Pose(start * rel);
  };
}

struct MoveResult {
  double travel{0.0};
  bool stopped{false};    // `stop` said so.
  bool timed_out{false};
};

// Along `path` (length m) at speed v, accelerating at the robot's acceleration; with `arrive`
// it slows down to arrive at rest. When `stop` returns true the robot decelerates at
// stop_deceleration (and may overshoot).
MoveResult Move(SimCell& cell, const Path& path, double length, double v, double timeout, bool arrive,
                const std::function<bool()>& stop) {
  const ExecOptions& o = cell.options();
  MoveResult r;
  double speed = 0, s = 0;
  const double t0 = cell.time();
  bool braking = false;
  while (s < length && !cell.over_time()) {
    if (braking) {
      speed -= o.stop_deceleration * kTick;
      if (speed <= 0) break;
    } else {
      const double to_go = length - s;
      const double limit = arrive ? std::sqrt(2.0 * o.acceleration * to_go) : v;
      speed = std::min({v, speed + o.acceleration * kTick, std::max(limit, o.acceleration * kTick)});
    }
    s = std::min(length, s + speed * kTick);
    cell.Tick(path(s / length));
    if (!braking && stop && stop()) {
      r.stopped = braking = true;
    } else if (!braking && cell.time() - t0 > timeout) {
      r.timed_out = braking = true;
    }
  }
  r.travel = s;
  return r;
}

// A straight move by `rel` (tool frame), arriving at rest.
void MoveBy(SimCell& cell, const Pose& rel, double v) {
  const double length = std::max(rel.translation().norm(), 1e-6);
  Move(cell, Line(cell.pose(), cell.pose() * rel), length, v, 1e9, true, {});
}

// The demonstrated end of a turn, adapted to the face as the sensor sees it: while the DLO
// touches by its end, the contact force points along the face's normal (object to DLO), so the
// turn that brought the DLO to its demonstrated angle against the demonstrated face brings it
// to the same angle against the face that is there (a cell set up again, a turned part).
Eigen::Matrix3d AdaptedTurnEnd(const SimCell& cell, const program::Step& step) {
  const Eigen::Matrix3d R_end = step.approach.linear();  // The demonstrated orientation at the transition.
  const Eigen::Vector3d f_W = cell.pose().linear() * cell.Average().head<3>();
  const Eigen::Vector3d n_demo = step.X_WF.linear().col(2);
  if (!(f_W.norm() > program::TurnAdaptForce(step.detect))) return R_end;  // Too little load to tell the normal.
  const Eigen::Vector3d n = f_W.normalized();
  if (n.dot(n_demo) < std::cos(20.0 * M_PI / 180.0)) return R_end;  // Not that face (friction, another contact).
  return Eigen::Quaterniond::FromTwoVectors(n_demo, n).toRotationMatrix() * R_end;
}

// The detection of a guarded move, read once per cycle at `done` m of travel: nothing before
// the ramp's end; a coming contact ("rise") tared again there; with confirm_travel a rise above
// the need must go on rising by half the need over that travel (the contact), else it is
// friction and becomes the baseline. A turn watches |F| against its supervision.
class Detector {
 public:
  Detector(const program::Step& step, const Vec6& tare, double ramp, bool turn_rule, SkillReport* rep)
      : step_(step), tare_(tare), ramp_(ramp), turn_(turn_rule), retared_(step.detect.rule != "rise"), rep_(rep) {}

  bool operator()(double done, const Vec6& average) {
    if (done < ramp_) {
      // An unload is tared at rest: its record starts there (its load often goes in the ramp).
      if (step_.detect.rule == "unload") Record(done, Signal(step_.detect, average - tare_));
      return false;
    }
    if (!retared_) {
      tare_ = average;
      retared_ = true;
    }
    const Vec6 w = average - tare_;
    rep_->peak_force = std::max(rep_->peak_force, w.head<3>().norm());
    const double s = turn_ ? w.head<3>().norm() : Signal(step_.detect, w);
    rep_->signal = std::max(rep_->signal, s);
    if (!turn_) Record(done, s + offset_);
    if (!(s > rep_->needed)) {
      confirm_from_ = -1.0;
      return false;
    }
    if (step_.detect.confirm_travel <= 0) return true;
    if (confirm_from_ < 0) {
      confirm_from_ = done;
      confirm_s_ = s;
    } else if (done - confirm_from_ >= step_.detect.confirm_travel) {
      if (s >= confirm_s_ + 0.5 * rep_->needed) return true;  // Still rising: the contact.
      offset_ += Signal(step_.detect, average - tare_);  // The record stays continuous.
      tare_ = average;  // Level: friction; it is the baseline from here.
      confirm_from_ = -1.0;
    }
    return false;
  }

  /// L(a,b,c,d) of S over the travel read so far (a change within 1 mm is a step, of at least
  /// what the rule needed).
  FeatureFit Fit() const { return FitFeature(lambda_, s_, 1e-3, rep_->needed); }

 private:
  void Record(double done, double s) {
    lambda_.push_back(done);
    s_.push_back(s);
  }

  const program::Step& step_;
  // Travel and S for the feature fit (continued across re-tares): an unload from its start, a
  // coming contact from the ramp's end.
  std::vector<double> lambda_, s_;
  double offset_{0.0};
  Vec6 tare_;
  double ramp_;
  bool turn_, retared_;
  SkillReport* rep_;
  double confirm_from_{-1.0}, confirm_s_{0.0};  // Travel and S where S first exceeded the need.
};

SkillReport Guarded(SimCell& cell, const program::Step& step) {
  SkillReport rep;
  const double t0 = cell.time();
  const Pose rel = program::internal::SearchRelative(step);
  const Eigen::AngleAxisd turn(rel.linear());
  const Eigen::Vector3d& pivot = step.rotation_pivot_T;
  const Eigen::Vector3d arm = pivot - pivot.dot(turn.axis()) * turn.axis();
  // The tool's path length: along M, or around the pivot (the arc, not its chord).
  const double length = std::max(step.has_rotation ? std::abs(turn.angle()) * arm.norm() : rel.translation().norm(), 1e-6);
  rep.signal = -std::numeric_limits<double>::infinity();
  const bool turn_rule = step.detect.rule == "turn";
  for (int attempt = 0; attempt <= step.on_fail.retries && !cell.over_time(); ++attempt) {
    rep.attempts = attempt + 1;
    cell.Hold(cell.options().settle);
    const Vec6 tare = cell.Average();
    rep.needed = step.detect.threshold;
    if (step.detect.rule == "unload") {
      const double load = -Signal(step.detect, tare);
      if (!program::UnloadSensed(load, step.detect.threshold)) {  // Too little to sense: the demonstrated way.
        rep.signal = load;
        rep.sensed = false;
        rep.detected = true;
        Pose away = Pose::Identity();
        rep.travel = program::UnsensedReleaseTravel(step);
        away.translation() = rel.translation().normalized() * rep.travel;
        MoveBy(cell, away, step.speed);
        break;
      }
      rep.needed = std::max(rep.needed, program::kUnloadFraction * load);
    }
    Path path = step.has_rotation ? Arc(cell.pose(), turn, pivot) : Line(cell.pose(), cell.pose() * rel);
    double path_length = length;
    if (turn_rule) {
      rep.needed = program::kSupervisionFactor * step.detect.threshold;
      Eigen::AngleAxisd adapted(cell.pose().linear().transpose() * AdaptedTurnEnd(cell, step));
      adapted.angle() += step.turn_margin;  // As TurnRelative: inside the new state.
      path = Arc(cell.pose(), adapted, pivot);
      path_length = std::max(std::abs(adapted.angle()) * (pivot - pivot.dot(adapted.axis()) * adapted.axis()).norm(), 1e-6);
    }
    // While the robot accelerates, the sensor also reads the gripper's inertia (a 0.1 kg
    // gripper at 0.5 m/s^2: 0.05 N, half a light cable's weight): a load change then is not a
    // transition, nor while the gripper and the sensor's average settle after it (a soft
    // cable's threshold is 0.02 N). The emitted code waits the same ramp.
    // A coming contact is tared again at the end of the ramp, in motion: the friction of the
    // contacts the DLO slides on is then part of the baseline (it rose above a soft cable's
    // threshold lowering it past a post). An unload keeps the tare at rest (it is mostly done
    // by then).
    const Eigen::Vector3d p0 = cell.pose().translation();
    const double ramp = 0.5 * step.speed * step.speed / cell.options().acceleration + step.speed * program::kRampSettle;
    Detector detect(step, tare, turn_rule ? 0.0 : ramp, turn_rule, &rep);
    const MoveResult m = Move(cell, path, path_length, step.speed, step.timeout, turn_rule,
                              [&] { return detect((cell.pose().translation() - p0).norm(), cell.Average()); });
    rep.travel = m.travel;
    if (turn_rule) {  // Complete: done; stopped by the supervision or the timeout: abort, as vr_turn does.
      rep.detected = !m.stopped && !m.timed_out;
      break;
    }
    if (m.stopped) {
      rep.detected = true;
      rep.feature = detect.Fit();
      rep.feature_signs = ExpectedSigns(rep.feature, step.detect.rule);
      if (step.detect.rule == "unload") {
        Pose clear = Pose::Identity();
        clear.translation() = rel.translation().normalized() * step.detect.release_travel;
        MoveBy(cell, clear, step.speed);
      }
      break;
    }
    // Failure routine: back along -M, then search again.
    Pose back = Pose::Identity();
    back.translation() = -rel.translation().normalized() * step.on_fail.retract_distance;
    MoveBy(cell, back, step.speed);
  }
  cell.Hold(cell.options().settle);
  rep.reached = cell.State();
  rep.outcome = !rep.detected ? Outcome::kNotDetected
                              : (rep.reached == step.to_state ? Outcome::kOk : Outcome::kWrongState);
  rep.time = cell.time() - t0;
  return rep;
}

// One segment of a transfer; true when it arrived without an unexpected contact.
bool Segment(SimCell& cell, const Pose& goal, const program::Step& step, const Vec6& tare, SkillReport* rep) {
  const Pose start = cell.pose();
  const double angle = Eigen::AngleAxisd(start.linear().transpose() * goal.linear()).angle();
  // The DLO's far end moves no faster than the tool: 0.2 m of path per radian of turn.
  const double length = std::max({(goal.translation() - start.translation()).norm(), 0.2 * angle, 1e-6});
  const MoveResult m = Move(cell, Line(start, goal), length, step.speed, 1e9, true, [&] {
    const double f = (cell.Average() - tare).head<3>().norm();
    rep->peak_force = std::max(rep->peak_force, f);
    rep->signal = std::max(rep->signal, f);
    return f > rep->needed;
  });
  rep->travel += m.travel;
  return !m.stopped && m.travel >= length;
}

// Through the waypoints to the goal, watched for an unexpected contact (|F| change above the
// threshold, the sensor tared at the start).
SkillReport Transfer(SimCell& cell, const program::Step& step) {
  SkillReport rep;
  const double t0 = cell.time();
  const Vec6 tare = cell.Average();
  rep.needed = step.detect.threshold;
  rep.attempts = 1;
  rep.detected = true;
  for (size_t i = 0; i <= step.waypoints.size() && rep.detected && !cell.over_time(); ++i) {
    rep.detected = Segment(cell, i < step.waypoints.size() ? step.waypoints[i] : step.goal, step, tare, &rep);
  }
  cell.Hold(cell.options().settle);
  if (rep.detected) cell.ZeroSensor();  // At rest in free space (vr_transfer's zero_ftsensor).
  rep.reached = cell.State();
  rep.outcome = !rep.detected ? Outcome::kUnexpectedContact
                              : (rep.reached == step.to_state ? Outcome::kOk : Outcome::kWrongState);
  rep.time = cell.time() - t0;
  return rep;
}

}  // namespace

teach::SessionOptions RobotSessionOptions() {
  teach::SessionOptions o;
  dlo::ElasticOptions& d = o.params.dlo;
  d = dlo::ElasticOptions{};  // A robot's gripper, not a haptic device's coupling.
  d.coupling_stiffness = 5.0e3;   // N/m
  d.coupling_damping = 2.0 * std::sqrt(d.coupling_stiffness * d.gripper_mass);  // critical
  d.coupling_rot_stiffness = 500.0;  // N m/rad
  d.coupling_rot_damping = 2.0;
  d.max_force = 200.0;
  return o;
}

const char* ToString(Outcome outcome) {
  switch (outcome) {
    case Outcome::kOk: return "ok";
    case Outcome::kNotDetected: return "not_detected";
    case Outcome::kWrongState: return "wrong_state";
    case Outcome::kUnexpectedContact: return "unexpected_contact";
    case Outcome::kTimeLimit: return "time_limit";
    case Outcome::kSkipped: return "skipped";
  }
  return "?";
}

Result<ExecResult> Execute(const world::Scene& scene, const program::Program& program, const ExecOptions& options) {
  VIREP_RETURN_IF_ERROR(program::ValidateProgram(program));
  if (program.steps.empty()) return Status::InvalidArgument("the program has no steps");
  auto cell = SimCell::Create(scene, options);
  if (!cell.ok()) return cell.status();
  SimCell& c = **cell;
  c.Hold(options.initial_settle);  // The DLO comes to rest in the gripper at the scene's initial pose.
  ExecResult r;
  r.expected_final = program.steps.back().to_state;
  for (const program::Step& step : program.steps) {
    SkillReport rep = program::internal::Guarded(step) ? Guarded(c, step) : Transfer(c, step);
    rep.step = step.index;
    rep.skill = step.skill;
    rep.expected = step.to_state;
    if (c.over_time()) rep.outcome = Outcome::kTimeLimit;
    const bool ok = rep.outcome == Outcome::kOk;
    if (!ok && r.failure.empty()) {
      r.failure = "step " + std::to_string(step.index) + " (" + step.skill + "): " + ToString(rep.outcome) +
                  ", expected " + step.to_state + ", reached " + rep.reached;
    }
    r.skills.push_back(std::move(rep));
    if (!ok) break;  // on_unexpected_state / then: stop and report, abort.
  }
  for (size_t i = r.skills.size(); i < program.steps.size(); ++i) {
    SkillReport skipped;
    skipped.step = program.steps[i].index;
    skipped.skill = program.steps[i].skill;
    skipped.expected = program.steps[i].to_state;
    r.skills.push_back(std::move(skipped));
  }
  r.final_state = c.State();
  r.success = r.failure.empty() && r.final_state == r.expected_final;
  if (r.failure.empty() && !r.success) r.failure = "final state " + r.final_state + ", expected " + r.expected_final;
  r.time = c.time();
  r.undone = c.undone();
  return r;
}

Result<ExecResult> ReplayPoses(const world::Scene& scene, const teach::Demonstration& demo,
                               const std::string& expected_final, const ExecOptions& options) {
  if (demo.samples.empty()) return Status::InvalidArgument("the demonstration has no samples");
  teach::SessionOptions so = options.session;
  so.per_sample_output = false;
  so.limits.max_samples = static_cast<long>(demo.samples.size()) + 10;
  auto session = teach::TeachingSession::Create(scene, "", so);
  if (!session.ok()) return session.status();
  ExecResult r;
  r.expected_final = expected_final;
  std::string state = "N";
  for (const teach::DemoSample& s : demo.samples) {
    const teach::TeachOutput out = (*session)->Step({s.t, s.X_WD, s.grip});
    if (out.dlo.recovered) ++r.undone;
    if (&s == &demo.samples.back()) state = out.state ? out.state->ToString() : "N";
  }
  r.final_state = state;
  r.success = state == expected_final;
  if (!r.success) r.failure = "final state " + state + ", expected " + expected_final;
  r.time = demo.samples.back().t - demo.samples.front().t;
  return r;
}

Result<world::Scene> Perturb(const world::Scene& scene, const Perturbation& p) {
  if (!(p.shift >= 0) || p.shift > 1.0 || !(p.turn >= 0) || p.turn > M_PI) {
    return Status::InvalidArgument("perturbation: shift in [0, 1] m and turn in [0, 180] degrees");
  }
  const Eigen::Vector3d up = scene.gravity().norm() > 0 ? Eigen::Vector3d(-scene.gravity().normalized())
                                                        : Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d ex = up.unitOrthogonal(), ey = up.cross(ex);
  std::mt19937_64 rng(p.seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // One rigid motion per composed object (its parts stay together), in order of appearance.
  std::map<std::string, Pose> moves;
  std::vector<world::SceneObject> objects = scene.objects();
  for (size_t i = 0; i < objects.size(); ++i) {
    const std::string key = objects[i].group.empty() ? "#" + std::to_string(objects[i].id) : objects[i].group;
    if (!moves.count(key)) {
      geometry::Aabb box = objects[i].shape.aabb();
      for (const auto& o : objects) {
        if (!objects[i].group.empty() && o.group == objects[i].group) {
          box.lo = box.lo.cwiseMin(o.shape.aabb().lo);
          box.hi = box.hi.cwiseMax(o.shape.aabb().hi);
        }
      }
      const Eigen::Vector3d c = 0.5 * (box.lo + box.hi);
      const double dx = p.shift * u(rng), dy = p.shift * u(rng), th = p.turn * u(rng);
      Pose X = Pose::Identity();
      X.linear() = Eigen::AngleAxisd(th, up).toRotationMatrix();
      X.translation() = c - X.linear() * c + dx * ex + dy * ey;
      moves[key] = X;
    }
    objects[i].shape = objects[i].shape.Transformed(moves[key]);
  }
  return world::Scene::Make(scene.name(), scene.gravity(), std::move(objects), scene.dlo(),
                            scene.explicit_workspace() ? std::optional<geometry::Aabb>(scene.workspace()) : std::nullopt);
}

}  // namespace virep::exec
