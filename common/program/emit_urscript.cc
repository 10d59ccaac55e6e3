// URScript (robot-programs-and-ecosystem.md §3.1): one `def` with the skill library first.
// Motion stays in the main thread (CB3 allows no movel/stopl in a secondary thread): a guarded
// move re-issues speedl every cycle (idiom A) and checks alpha . w on a software-tared
// get_tcp_force() (idiom B's feature, also on CB3); a transfer is a movel watched by a thread
// that stops the program on an unexpected contact.
#include <Eigen/Geometry>

#include "common/program/emit.h"

namespace virep::program::internal {

namespace {

std::string Vec(const Eigen::Vector3d& v, int d) {
  return Fixed(v.x(), d) + ", " + Fixed(v.y(), d) + ", " + Fixed(v.z(), d);
}

// p[x, y, z, rx, ry, rz]: position (m) and rotation vector (rad).
std::string UrPose(const geometry::Pose& X) {
  const Eigen::AngleAxisd aa(X.linear());
  return "p[" + Vec(X.translation(), 6) + ", " + Vec(aa.axis() * aa.angle(), 6) + "]";
}

std::string Alpha(const DetectSpec& d) {
  std::string s = "[";
  for (int i = 0; i < 6; ++i) s += (i ? ", " : "") + Fixed(d.alpha[i], 6);
  return s + "]";
}

constexpr const char* kLibrary = R"(  # ---- ViRep skill library urscript 1.0.0 ----
  global vr_W = p[0.0, 0.0, 0.0, 0.0, 0.0, 0.0]  # set below: the scene frame W in the base frame
  global vr_watch_th = 0.0
  global vr_watching = False
  global vr_settle = 0.05  # s at rest before a tare: a stop's deceleration still shows in the sensor
  # v (3 numbers) from tool axes to base axes (pose's rotation), and back.
  def vr_rot(pose, v):
    local r = pose_trans(p[0, 0, 0, pose[3], pose[4], pose[5]], p[v[0], v[1], v[2], 0, 0, 0])
    return [r[0], r[1], r[2]]
  end
  def vr_unrot(pose, v):
    local r = pose_trans(pose_inv(p[0, 0, 0, pose[3], pose[4], pose[5]]), p[v[0], v[1], v[2], 0, 0, 0])
    return [r[0], r[1], r[2]]
  end
  # S = alpha . (F, M / lever) in the tool frame, relative to the tare w0 (base axes).
  def vr_signal(alpha, lever, w0):
    local tcp = get_actual_tcp_pose()
    local w = get_tcp_force()
    local f = vr_unrot(tcp, [w[0] - w0[0], w[1] - w0[1], w[2] - w0[2]])
    local m = vr_unrot(tcp, [w[3] - w0[3], w[4] - w0[4], w[5] - w0[5]])
    return alpha[0] * f[0] + alpha[1] * f[1] + alpha[2] * f[2] + (alpha[3] * m[0] + alpha[4] * m[1] + alpha[5] * m[2]) / lever
  end
  def vr_abort(name, why):
    stopl(2.0)
    textmsg(str_cat(name, why))
    popup(str_cat(name, why), title="ViRep: program aborted", error=True, blocking=True)
    halt
  end
  # Stops the program when the force changes by more than vr_watch_f during a transfer (no
  # stopl here: CB3 allows no motion command in a secondary thread; halt stops the arm).
  global vr_watch_f = 2.0
  global vr_watch_name = ""
  thread vr_watch():
    local w0 = get_tcp_force()
    while vr_watching:
      local w = get_tcp_force()
      if norm([w[0] - w0[0], w[1] - w0[1], w[2] - w0[2]]) > vr_watch_f:
        textmsg(str_cat(vr_watch_name, ": unexpected contact during a transfer"))
        popup(str_cat(vr_watch_name, ": unexpected contact during a transfer"), title="ViRep: program aborted", error=True, blocking=False)
        halt
      end
      sync()
    end
  end
  # A free motion to goal (scene frame), stopped by an unexpected contact.
  def vr_transfer(name, goal_W, v, f_th):
    vr_watch_name = name
    vr_watch_f = f_th
    vr_watching = True
    local th = run vr_watch()
    movel(pose_trans(vr_W, goal_W), a=0.5, v=v)
    vr_watching = False
    join th
  end
  # At rest in free space after a transfer: the sensor is zeroed (its bias, and what the payload
  # compensation leaves of a cable that sags, are as large as a soft cable's contact forces).
  def vr_zero():
    sleep(vr_settle)
    zero_ftsensor()
  end
  # One search relative to the tool: 1 when S (tared at the start) rose above what the rule
  # needs, 0 at the end of the travel or the timeout. "rise" (unload False): f_th; "unload": the
  # load along alpha at the start (untared, payload-compensated) is 80 % gone, and at least
  # f_th. speedl is re-issued every cycle (its short time is the loop's clock).
  def vr_search(rel, dist, over, v, omega_T, timeout, alpha, lever, f_th, unload, confirm):
    sleep(vr_settle)  # the gripper on its mount and the sensor settle after the last motion
    local p0 = get_actual_tcp_pose()
    local need = f_th
    if unload:
      local load = -0.8 * vr_signal(alpha, lever, [0, 0, 0, 0, 0, 0])
      if load > need:
        need = load
      end
    end
    local w0 = get_tcp_force()
    local d = vr_rot(p0, [rel[0] / dist, rel[1] / dist, rel[2] / dist])
    local w = vr_rot(p0, omega_T)
    local xd = [v * d[0], v * d[1], v * d[2], w[0], w[1], w[2]]
    local t = 0.0
    # While accelerating (a = 0.5: v^2 / 2a of travel) and 50 ms after, the sensor reads the
    # gripper's inertia too: no detection.
    local ramp = v * v + 0.05 * v
    # A coming contact is tared again at the end of the ramp, in motion: the friction of the
    # contacts the DLO slides on is then part of the baseline.
    local retared = unload
    # With `confirm` > 0 a rise must go on rising by half the need over that travel (a contact);
    # level, it is the friction of contacts the DLO slides on: tared away, the search goes on.
    local confirm_from = -1.0
    local confirm_s = 0.0
    while True:
      local done = point_dist(get_actual_tcp_pose(), p0)
      if done >= ramp and not retared:
        w0 = get_tcp_force()
        retared = True
      end
      local s = 0.0
      if done >= ramp:
        s = vr_signal(alpha, lever, w0)
      end
      if done >= ramp and s > need:
        if confirm <= 0:
          stopl(2.0)
          return 1
        end
        if confirm_from < 0:
          confirm_from = done
          confirm_s = s
        elif done - confirm_from >= confirm:
          if s >= confirm_s + 0.5 * need:
            stopl(2.0)
            return 1
          end
          w0 = get_tcp_force()
          confirm_from = -1.0
        end
      else:
        confirm_from = -1.0
      end
      if done >= dist or t > timeout:
        stopl(2.0)
        return 0
      end
      if done >= over:
        xd = [xd[0], xd[1], xd[2], 0.0, 0.0, 0.0]  # the turn is complete
      end
      speedl(xd, 0.5, 0.008)
      t = t + get_steptime()
    end
    return 0
  end
  # A guarded move with its failure routine: retract along -M and retry, then abort.
  def vr_guarded(name, rel, dist, over, v, omega_T, timeout, alpha, lever, f_th, unload, clear, unsensed, confirm, back, retries):
    local attempt = 0
    while attempt <= retries:
      # A release too small to sense (80 % of the load under twice the threshold): the
      # demonstrated release travel, unsensed.
      if unload:
        sleep(vr_settle)
        if -0.8 * vr_signal(alpha, lever, [0, 0, 0, 0, 0, 0]) < 2 * f_th:
          textmsg(str_cat(name, ": too little load to sense the release, moving the demonstrated travel"))
          local c0 = unsensed / dist
          movel(pose_trans(get_actual_tcp_pose(), p[c0 * rel[0], c0 * rel[1], c0 * rel[2], 0, 0, 0]), a=0.5, v=v)
          return True
        end
      end
      if vr_search(rel, dist, over, v, omega_T, timeout, alpha, lever, f_th, unload, confirm) == 1:
        # After an unload: clear of the surface it left (`clear` m on), not just touching it.
        if unload:
          local c = clear / dist
          movel(pose_trans(get_actual_tcp_pose(), p[c * rel[0], c * rel[1], c * rel[2], 0, 0, 0]), a=0.5, v=v)
        end
        return True
      end
      textmsg(str_cat(name, ": transition not detected, retracting"))
      movel(pose_trans(get_actual_tcp_pose(), back), a=0.5, v=v)
      attempt = attempt + 1
    end
    vr_abort(name, ": the expected transition was not detected")
    return False
  end
  # A turn (LayDown/LiftUp) about where the DLO touches (pivot, tool frame) to the
  # demonstrated end orientation end_W (scene frame) and `margin` on, adapted to the face the
  # sensor sees when it reads more than f_adapt: the contact force points along the face normal,
  # n_W when demonstrated. A force change above f_sup stops it and aborts the program.
  def vr_turn(name, pivot, end_W, n_W, margin, v, timeout, f_adapt, f_sup):
    sleep(vr_settle)
    local p0 = get_actual_tcp_pose()
    local w0 = get_tcp_force()
    local r_end = pose_trans(vr_W, end_W)
    local n_d = vr_rot(vr_W, n_W)
    local fn = norm([w0[0], w0[1], w0[2]])
    if fn > f_adapt:
      local n = [w0[0] / fn, w0[1] / fn, w0[2] / fn]
      local c = n_d[0] * n[0] + n_d[1] * n[1] + n_d[2] * n[2]
      local ax = [n_d[1] * n[2] - n_d[2] * n[1], n_d[2] * n[0] - n_d[0] * n[2], n_d[0] * n[1] - n_d[1] * n[0]]
      local s = norm(ax)
      if c > cos(d2r(20)) and s > 1e-9:
        local a = atan2(s, c) / s
        r_end = pose_trans(p[0, 0, 0, a * ax[0], a * ax[1], a * ax[2]], p[0, 0, 0, r_end[3], r_end[4], r_end[5]])
      end
    end
    local rel = pose_trans(pose_inv(p[0, 0, 0, p0[3], p0[4], p0[5]]), p[0, 0, 0, r_end[3], r_end[4], r_end[5]])
    local ang = norm([rel[3], rel[4], rel[5]])
    if ang < 1e-9:
      return True
    end
    local ax_T = [rel[3] / ang, rel[4] / ang, rel[5] / ang]
    ang = ang + margin
    local along = pivot[0] * ax_T[0] + pivot[1] * ax_T[1] + pivot[2] * ax_T[2]
    local arm = norm([pivot[0] - along * ax_T[0], pivot[1] - along * ax_T[1], pivot[2] - along * ax_T[2]])
    local omega = v / arm
    local ax = vr_rot(p0, ax_T)
    local piv = pose_trans(p0, p[pivot[0], pivot[1], pivot[2], 0, 0, 0])
    local t = 0.0
    while omega * t < ang:
      local w = get_tcp_force()
      if norm([w[0] - w0[0], w[1] - w0[1], w[2] - w0[2]]) > f_sup:
        vr_abort(name, ": force beyond the supervision while turning")
      end
      if t > timeout:
        vr_abort(name, ": the turn timed out")
      end
      local tcp = get_actual_tcp_pose()
      local r = [tcp[0] - piv[0], tcp[1] - piv[1], tcp[2] - piv[2]]
      local wv = [omega * ax[0], omega * ax[1], omega * ax[2]]
      speedl([wv[1] * r[2] - wv[2] * r[1], wv[2] * r[0] - wv[0] * r[2], wv[0] * r[1] - wv[1] * r[0], wv[0], wv[1], wv[2]], 0.5, 0.008)
      t = t + get_steptime()
    end
    stopl(2.0)
    return True
  end
  # ---- end of the skill library ----
)";

std::string Call(const Step& s) {
  const std::string name = "\"step " + std::to_string(s.index) + " " + s.skill + "\"";
  if (!Guarded(s)) {  // Through the demonstrated path: a straight line may cut through an obstacle.
    std::string out;
    for (const geometry::Pose& X : WithGoal(s)) {
      out += "  vr_transfer(" + name + ", " + UrPose(X) + ", " + Fixed(s.speed, 4) + ", " + Fixed(s.detect.threshold, 3) + ")\n";
    }
    return out + "  vr_zero()\n";
  }
  if (s.detect.rule == "turn") {
    geometry::Pose end = geometry::Pose::Identity();
    end.linear() = s.approach.linear();  // The demonstrated orientation at the transition.
    return "  vr_turn(" + name + ", [" + Vec(s.rotation_pivot_T, 6) + "], " + UrPose(end) + ", [" +
           Vec(s.X_WF.linear().col(2), 6) + "], " + Fixed(s.turn_margin, 6) + ", " + Fixed(s.speed, 4) + ", " +
           Fixed(s.timeout, 3) + ", " + Fixed(TurnAdaptForce(s.detect), 3) + ", " +
           Fixed(kSupervisionFactor * s.detect.threshold, 3) + ")\n";
  }
  const geometry::Pose rel = SearchRelative(s);
  const Eigen::AngleAxisd turn(rel.linear());
  const double dist = rel.translation().norm(), over = TurnTravel(s);
  // The turn is made over `over` of the travel (all of it): omega = angle * v / over (tool axes).
  const Eigen::Vector3d omega_T = turn.axis() * (turn.angle() * s.speed / over);
  geometry::Pose back = geometry::Pose::Identity();
  back.translation() = -rel.translation().normalized() * s.on_fail.retract_distance;
  return "  vr_guarded(" + name + ", " + UrPose(rel) + ", " + Fixed(dist, 6) + ", " + Fixed(over, 6) + ", " + Fixed(s.speed, 4) +
         ", [" + Vec(omega_T, 6) + "], " + Fixed(s.timeout, 3) + ", " + Alpha(s.detect) + ", " +
         Fixed(s.detect.lever_length, 4) + ", " + Fixed(s.detect.threshold, 3) + ", " +
         (s.detect.rule == "unload" ? "True" : "False") + ", " + Fixed(s.detect.release_travel, 4) + ", " +
         Fixed(UnsensedReleaseTravel(s), 4) + ", " + Fixed(s.detect.confirm_travel, 4) + ", " + UrPose(back) + ", " +
         std::to_string(s.on_fail.retries) + ")\n";
}

}  // namespace

std::string EmitUrscript(const Program& program, const std::vector<std::string>& header, const std::string& name) {
  std::string out;
  for (const std::string& line : header) out += "# " + line + "\n";
  out += "# units: m, s, rad, N, N m; get_tcp_force() is tared in software at the start of every move\n";
  out += "def " + name + "():\n";
  out += kLibrary;
  out += "  # PLACEHOLDER: the scene frame W in the robot base frame, measured at commissioning.\n";
  out += "  vr_W = p[0.0, 0.0, 0.0, 0.0, 0.0, 0.0]\n";
  for (const Step& s : program.steps) {
    out += "  # " + StepComment(s) + "\n";
    out += Call(s);
  }
  out += "  textmsg(\"" + name + ": " + std::to_string(program.steps.size()) + " skills done\")\n";
  out += "end\n";
  return out;
}

}  // namespace virep::program::internal
