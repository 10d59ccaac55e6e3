// KUKA KRL for KR C4 / KSS 8.x (robot-programs-and-ecosystem.md §3.3): the main program
// (.src/.dat) and the skill library vr_skills (.src/.dat). A guarded move is a LIN to the
// tool-relative search end, abandoned by an interrupt on the contact input (raised by the F/T
// electronics or an RSI context while alpha . w > threshold; the parameters go to
// $SEN_PREA[1..8]) or on a timer: BRAKE F, $POS_INT, RESUME. The interrupts are declared in
// vr_search, one level above the motion (RESUME returns there), with $ADVANCE = 0. Positions
// mm, angles degrees (A about Z, B about Y, C about X), $VEL.CP in m/s.
#include <cmath>

#include <Eigen/Geometry>

#include "common/program/emit.h"

namespace virep::program::internal {

namespace {

// {X, Y, Z, A, B, C} with R = Rz(A) Ry(B) Rx(C).
std::string Frame(const geometry::Pose& X) {
  const Eigen::Matrix3d& R = X.linear();
  const double b = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  const double a = std::atan2(R(1, 0), R(0, 0));
  const double c = std::atan2(R(2, 1), R(2, 2));
  const Eigen::Vector3d p = 1000.0 * X.translation();
  constexpr double kDeg = 180.0 / M_PI;
  return "{X " + Fixed(p.x(), 2) + ", Y " + Fixed(p.y(), 2) + ", Z " + Fixed(p.z(), 2) + ", A " + Fixed(a * kDeg, 4) +
         ", B " + Fixed(b * kDeg, 4) + ", C " + Fixed(c * kDeg, 4) + "}";
}

constexpr const char* kLibDat = R"(DEFDAT vr_skills PUBLIC
  ; PLACEHOLDERS (commissioning): the signals of the F/T electronics or the RSI context. The
  ; contact logic runs on the parameters of vr_arm from a pulse on VR_ARM (it tares the sensor
  ; then) and raises VR_CONTACT when the rule sees the transition, or VR_UNSENSED for an unload
  ; too small to sense; a pulse on VR_ZERO takes the reading as zero.
  SIGNAL VR_CONTACT $IN[17]
  SIGNAL VR_UNSENSED $IN[18]
  SIGNAL VR_ARM $OUT[17]
  SIGNAL VR_ZERO $OUT[18]
  DECL GLOBAL BOOL vr_hit = FALSE
  DECL GLOBAL BOOL vr_timed_out = FALSE
  DECL GLOBAL E6POS vr_hit_pos
  DECL GLOBAL INT vr_failed_step = -1
ENDDAT
)";

constexpr const char* kLibSrc = R"(DEF vr_skills( )
END

; The search parameters for the contact logic: alpha1..6, lever (m), threshold (N), rule
; (1 rise: tared S above the threshold; 2 unload: 80 % of the untared, payload-compensated
; start value gone and at least the threshold; an unload whose 80 % is under twice the
; threshold raises VR_UNSENSED instead), ramp (s without a transition from the VR_ARM pulse
; while the robot accelerates and the sensor settles; a rise is tared again at its end),
; confirm (s: a rise above the threshold must go on rising by half of it over this time, else
; it is the friction of kept contacts and is tared away; 0: none).
GLOBAL DEF vr_arm(a1:IN, a2:IN, a3:IN, a4:IN, a5:IN, a6:IN, lever:IN, fth:IN, rule:IN, ramp:IN, confirm:IN)
  DECL REAL a1, a2, a3, a4, a5, a6, lever, fth, ramp, confirm
  DECL INT rule
  $SEN_PREA[1] = a1
  $SEN_PREA[2] = a2
  $SEN_PREA[3] = a3
  $SEN_PREA[4] = a4
  $SEN_PREA[5] = a5
  $SEN_PREA[6] = a6
  $SEN_PREA[7] = lever
  $SEN_PREA[8] = fth
  $SEN_PREA[9] = rule
  $SEN_PREA[10] = ramp
  $SEN_PREA[11] = confirm
END

; At rest in free space after a transfer: the electronics take the reading as zero (the
; sensor's offset and what the payload compensation leaves of a sagging cable are as large as
; a soft cable's contact forces).
GLOBAL DEF vr_zero( )
  WAIT SEC 0.05
  PULSE(VR_ZERO, TRUE, 0.1)
  WAIT SEC 0.1
END

; A free motion to a pose in the scene frame ($BASE).
GLOBAL DEF vr_transfer(step:IN, goal:IN, v:IN)
  DECL INT step
  DECL FRAME goal
  DECL REAL v
  $VEL.CP = v
  LIN goal
END

; A turn (LayDown/LiftUp) about where the DLO touches: CIRC through start : mid to
; start : rel (the demonstrated turn and a margin; this library does not adapt it to the
; measured face).
GLOBAL DEF vr_turn(step:IN, mid:IN, rel:IN, v:IN)
  DECL INT step
  DECL FRAME mid, rel
  DECL REAL v
  DECL E6POS start, aux, target
  start = $POS_ACT
  aux = start : mid
  target = start : rel
  $VEL.CP = v
  $ORI_TYPE = #VAR
  CIRC aux, target
END

; A guarded move with its failure routine: retract along -M and retry, then stop with
; vr_failed_step set. Each attempt starts the contact logic at rest (it tares the sensor).
; After an unload the robot moves on by clear; an unload too small to sense moves unsensed.
GLOBAL DEF vr_guarded(step:IN, rel:IN, v:IN, timeout:IN, unload:IN, clear:IN, unsensed:IN, back:IN, retries:IN)
  DECL INT step, retries, attempt
  DECL FRAME rel, clear, unsensed, back
  DECL REAL v, timeout
  DECL BOOL unload
  attempt = 0
  WHILE attempt <= retries
    WAIT SEC 0.05
    PULSE(VR_ARM, TRUE, 0.1)
    WAIT SEC 0.1
    IF unload AND VR_UNSENSED THEN
      $VEL.CP = v
      LIN_REL unsensed #TOOL
      RETURN
    ENDIF
    vr_search(rel, v, timeout)
    IF vr_hit THEN
      $VEL.CP = v
      LIN_REL clear #TOOL
      RETURN
    ENDIF
    $VEL.CP = v
    LIN_REL back #TOOL
    attempt = attempt + 1
  ENDWHILE
  vr_failed_step = step
  HALT
END

; One search: the interrupts live at this level, the motion one level below (RESUME returns
; after the call of vr_search_move).
DEF vr_search(rel:IN, v:IN, timeout:IN)
  DECL FRAME rel
  DECL REAL v, timeout
  DECL E6POS start, target
  INTERRUPT DECL 21 WHEN VR_CONTACT == TRUE DO vr_on_contact( )
  INTERRUPT DECL 22 WHEN $TIMER_FLAG[1] == TRUE DO vr_on_timeout( )
  $ADVANCE = 0
  vr_hit = FALSE
  vr_timed_out = FALSE
  start = $POS_ACT
  target = start : rel
  $VEL.CP = v
  $TIMER_STOP[1] = TRUE
  $TIMER[1] = -1000.0 * timeout
  $TIMER_STOP[1] = FALSE
  INTERRUPT ON 21
  INTERRUPT ON 22
  vr_search_move(target)
  INTERRUPT OFF 21
  INTERRUPT OFF 22
  $TIMER_STOP[1] = TRUE
END

DEF vr_search_move(target:IN)
  DECL E6POS target
  LIN target
END

DEF vr_on_contact( )
  INTERRUPT OFF 21
  INTERRUPT OFF 22
  BRAKE F
  vr_hit_pos = $POS_INT
  vr_hit = TRUE
  RESUME
END

DEF vr_on_timeout( )
  INTERRUPT OFF 21
  INTERRUPT OFF 22
  BRAKE F
  vr_timed_out = TRUE
  RESUME
END
)";

std::string Attributes(bool main) {
  std::string s = "&ACCESS RVP\n&REL 1\n";
  if (main) s += "&PARAM TEMPLATE = C:\\KRC\\Roboter\\Template\\vorgabe\n&PARAM EDITMASK = *\n";
  return s;
}

std::string Call(const Step& s) {
  const std::string step = std::to_string(s.index);
  if (!Guarded(s)) {  // Through the demonstrated path: a straight line may cut through an obstacle.
    std::string out;
    for (const geometry::Pose& X : WithGoal(s)) out += "  vr_transfer(" + step + ", " + Frame(X) + ", " + Fixed(s.speed, 4) + ")\n";
    return out + "  vr_zero( )\n";
  }
  if (s.detect.rule == "turn") {
    return "  vr_turn(" + step + ", " + Frame(TurnRelative(s, 0.5)) + ", " + Frame(TurnRelative(s, 1.0)) + ", " +
           Fixed(s.speed, 4) + ")\n";
  }
  const geometry::Pose rel = SearchRelative(s);
  const auto along = [&](double d) { return Frame(AlongSearch(s, d)); };
  const bool unload = s.detect.rule == "unload";
  std::string arm = "  vr_arm(";
  for (int i = 0; i < 6; ++i) arm += Fixed(s.detect.alpha[i], 6) + ", ";
  arm += Fixed(s.detect.lever_length, 4) + ", " + Fixed(s.detect.threshold, 3) + ", " + (unload ? "2" : "1") + ", " +
         Fixed(RampTime(s), 3) + ", " + Fixed(s.detect.confirm_travel / s.speed, 3) + ")\n";
  return arm + "  vr_guarded(" + step + ", " + Frame(rel) + ", " + Fixed(s.speed, 4) + ", " + Fixed(s.timeout, 3) + ", " +
         (unload ? "TRUE" : "FALSE") + ", " + along(unload ? s.detect.release_travel : 0.0) + ", " +
         along(unload ? UnsensedReleaseTravel(s) : 0.0) + ", " + along(-s.on_fail.retract_distance) + ", " +
         std::to_string(s.on_fail.retries) + ")\n";
}

}  // namespace

std::vector<CodeFile> EmitKrl(const Program& program, const std::vector<std::string>& header, const std::string& name) {
  std::string head;
  for (const std::string& line : header) head += "; " + line + "\n";
  head += "; units: mm, degrees, $VEL.CP in m/s, N, N m\n";
  std::string src = Attributes(true) + head + "DEF " + name + "( )\n  ;FOLD INI\n  BAS(#INITMOV, 0)\n  ;ENDFOLD\n";
  src += "  ; PLACEHOLDERS (commissioning): the gripper TCP and the scene frame W.\n";
  src += "  $TOOL = TOOL_DATA[1]\n  $BASE = BASE_DATA[1]\n  PTP $AXIS_ACT\n";
  for (const Step& s : program.steps) {
    src += "  ; " + StepComment(s) + "\n";
    src += Call(s);
  }
  src += "END\n";
  const std::string dat = Attributes(false) + head + "DEFDAT " + name + "\nENDDAT\n";
  const std::string lib_head = "; ---- ViRep skill library krl " + std::string(kSkillLibraryVersion) + " ----\n";
  return {{name + ".src", src},
          {name + ".dat", dat},
          {"vr_skills.src", Attributes(false) + head + lib_head + kLibSrc},
          {"vr_skills.dat", Attributes(false) + head + lib_head + kLibDat}};
}

}  // namespace virep::program::internal
