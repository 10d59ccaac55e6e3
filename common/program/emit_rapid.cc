// ABB RAPID (robot-programs-and-ecosystem.md §3.2): a main module plus the system module
// VrSkillLib. Without Force Control a guarded move is `SearchL \SStop` on the contact input
// the F/T electronics raise while alpha . w > threshold (armed per move by vrArmContact); with
// Force Control (rapid-fc) it runs under FCAct with a force reference along M, reads
// FCGetForce every 4 ms and stops on alpha . w > threshold, with FCSupvForce/FCSupvTCPSpeed as
// supervision (FC disables collision detection and world zones). Positions mm, angles
// degrees, speeds mm/s, forces N.
#include <cmath>

#include <Eigen/Geometry>

#include "common/program/emit.h"

namespace virep::program::internal {

namespace {

std::string Mm(const Eigen::Vector3d& v) {
  return "[" + Fixed(1000 * v.x(), 2) + "," + Fixed(1000 * v.y(), 2) + "," + Fixed(1000 * v.z(), 2) + "]";
}

std::string Quat(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // One sign: deterministic text.
  return "[" + Fixed(q.w(), 6) + "," + Fixed(q.x(), 6) + "," + Fixed(q.y(), 6) + "," + Fixed(q.z(), 6) + "]";
}

std::string RapidPose(const geometry::Pose& X) { return "[" + Mm(X.translation()) + "," + Quat(X.linear()) + "]"; }

// robtarget with placeholder configuration and external axes (the controller resolves conf
// with ConfL \Off in the library).
std::string RobTarget(const geometry::Pose& X) {
  return "[" + Mm(X.translation()) + "," + Quat(X.linear()) + ",[0,0,0,0],[9E9,9E9,9E9,9E9,9E9,9E9]]";
}

std::string Alpha(const DetectSpec& d) {
  std::string s = "[";
  for (int i = 0; i < 6; ++i) s += (i ? "," : "") + Fixed(d.alpha[i], 6);
  return s + "]";
}

constexpr const char* kCommon = R"(  ! PLACEHOLDERS, set at commissioning: the gripper TCP with the held DLO's load, and the
  ! scene frame W as a work object. Never run with these values.
  PERS tooldata tVrGripper := [TRUE,[[0,0,0],[1,0,0,0]],[0.5,[0,0,50],[1,0,0,0],0,0,0]];
  PERS wobjdata wobjVrScene := [FALSE,TRUE,"",[[0,0,0],[1,0,0,0]],[[0,0,0],[1,0,0,0]]];
  PERS num nVrFailedStep := -1;

  PROC vrAbort(num step, string why)
    StopMove;
    nVrFailedStep := step;
    ErrWrite "ViRep: step " + NumToStr(step,0), why;
    TPWrite "ViRep: step " + NumToStr(step,0) + " aborted: " + why;
    EXIT;
  ENDPROC

  ! A free motion to a pose in the scene frame.
  PROC vrTransfer(num step, robtarget goal, speeddata v)
    ConfL \Off;
    MoveL goal, v, fine, tVrGripper \WObj:=wobjVrScene;
  ENDPROC

  ! A turn (LayDown/LiftUp) about where the DLO touches: a circular move through start * mid
  ! to start * rel (the demonstrated turn and a margin; this library does not adapt it to the
  ! measured face). Supervised by the controller's collision detection.
  PROC vrTurn(num step, pose mid, pose rel, speeddata v)
    VAR robtarget pStart;
    pStart := CRobT(\Tool:=tVrGripper \WObj:=wobjVrScene);
    MoveC vrRelative(pStart, mid), vrRelative(pStart, rel), v, fine, tVrGripper \WObj:=wobjVrScene;
  ENDPROC

  ! The end of a search relative to the tool: start * rel.
  FUNC robtarget vrRelative(robtarget start, pose rel)
    VAR pose p;
    VAR robtarget t;
    p := PoseMult([start.trans, start.rot], rel);
    t := start;
    t.trans := p.trans;
    t.rot := p.rot;
    RETURN t;
  ENDFUNC
)";

constexpr const char* kSearch = R"(  ! The contact input diVrContact: high when S = alpha . (F, M / lever) in the tool frame rose
  ! above what the rule needs, computed by the F/T sensor electronics (PLACEHOLDER: map to the
  ! installed sensor). vrArmContact sends the parameters and tares the sensor; the logic reads
  ! no transition for `ramp` s (the robot accelerates, the gripper and the average settle),
  ! then tares a coming contact again (unload FALSE: S above the threshold; with confirm > 0 s
  ! a rise must go on rising by half the threshold over that time, else it is the friction of
  ! kept contacts and is tared away), or (unload TRUE) sees 80 % of the untared,
  ! payload-compensated start value gone and at least the threshold. For an unload whose 80 % is
  ! under twice the threshold it raises diVrUnsensed instead (too little load to sense).
  PROC vrArmContact(num alpha{*}, num lever, num threshold, bool unload, num ramp, num confirm)
    ! PLACEHOLDER: write the parameters to the sensor box and tare it, e.g. over group
    ! outputs. Until then the controller stops here.
    ErrWrite "ViRep", "vrArmContact: connect the F/T sensor box first";
    EXIT;
  ENDPROC

  ! At rest in free space after a transfer: the sensor box takes its reading as zero (the
  ! sensor's offset and what the payload compensation leaves of a sagging cable are as large
  ! as a soft cable's contact forces). doVrZero: PLACEHOLDER signal of the I/O configuration.
  PROC vrZero()
    WaitTime 0.05;
    PulseDO \PLength:=0.1, doVrZero;
    WaitTime 0.1;
  ENDPROC

  ! A guarded move with its failure routine: retract along -M and retry, then abort. The
  ! search ends at start * rel (SearchL's ToPoint), so it is bounded by max travel and lasts
  ! at most dist / v, below the step's timeout. After an unload the robot moves on by
  ! `clear`; an unload too small to sense moves `unsensed` instead.
  PROC vrGuarded(num step, pose rel, speeddata v, num alpha{*}, num lever, num threshold, bool unload, num ramp, num confirm, pose clear, pose unsensed, pose back, num retries)
    VAR robtarget pStart;
    VAR robtarget pHit;
    VAR num attempt := 0;
    VAR bool hit;
    WHILE attempt <= retries DO
      WaitTime 0.05;
      pStart := CRobT(\Tool:=tVrGripper \WObj:=wobjVrScene);
      vrArmContact alpha, lever, threshold, unload, ramp, confirm;
      IF unload AND diVrUnsensed = 1 THEN
        TPWrite "ViRep: step " + NumToStr(step,0) + ": too little load to sense the release, moving the demonstrated travel";
        MoveL vrRelative(pStart, unsensed), v, fine, tVrGripper \WObj:=wobjVrScene;
        RETURN;
      ENDIF
      hit := TRUE;
      SearchL \SStop, diVrContact, pHit, vrRelative(pStart, rel), v, tVrGripper \WObj:=wobjVrScene;
      IF hit THEN
        IF unload MoveL vrRelative(CRobT(\Tool:=tVrGripper \WObj:=wobjVrScene), clear), v, fine, tVrGripper \WObj:=wobjVrScene;
        RETURN;
      ENDIF
      MoveL vrRelative(CRobT(\Tool:=tVrGripper \WObj:=wobjVrScene), back), v, fine, tVrGripper \WObj:=wobjVrScene;
      attempt := attempt + 1;
    ENDWHILE
    vrAbort step, "the expected transition was not detected";
  ERROR
    IF ERRNO = ERR_WHLSEARCH THEN
      hit := FALSE;
      TRYNEXT;
    ENDIF
    RAISE;
  ENDPROC
)";

constexpr const char* kForceControl = R"(  ! The load of the gripper with the held DLO for FCCalib (PLACEHOLDER: identify with FCLoadId).
  PERS loaddata lVrGripperCable := [0.5,[0,0,50],[1,0,0,0],0,0,0];

  ! The sensor calibrated with that load (its offset removed): at rest in free space after a
  ! transfer (the offset and what the compensation leaves of a sagging cable are as large as a
  ! soft cable's contact forces), and where the program starts.
  PROC vrZero()
    WaitTime 0.05;
    FCCalib lVrGripperCable;
  ENDPROC

  FUNC num vrSignal(num alpha{*}, num lever, fcforcevector f0)
    VAR fcforcevector f;
    f := FCGetForce(\Tool:=tVrGripper \ContactForce);
    RETURN alpha{1} * (f.xforce - f0.xforce) + alpha{2} * (f.yforce - f0.yforce) + alpha{3} * (f.zforce - f0.zforce)
      + (alpha{4} * (f.xtorque - f0.xtorque) + alpha{5} * (f.ytorque - f0.ytorque) + alpha{6} * (f.ztorque - f0.ztorque)) / lever;
  ENDFUNC

  ! One search under Force Control: a force reference of fref along M (tool frame) drives the
  ! robot, its speed capped by FCSupvTCPSpeed (vmax mm/s); dist in mm. 1 when S rose above what
  ! the rule needs, 0 after dist or the timeout, 2 for an unload too small to sense (80 % of the
  ! untared load under twice the threshold). No transition is read over the first `ramp` mm; a
  ! coming contact is tared again there; with confirm > 0 mm a rise above the need must go on
  ! rising by half the need over that travel (a contact), else it is the friction of kept
  ! contacts and becomes the baseline.
  FUNC num vrSearchFC(pose rel, num dist, num vmax, num timeout, num alpha{*}, num lever, num threshold, bool unload, num ramp, num confirm)
    VAR robtarget pStart;
    VAR fcforcevector f0;
    VAR fcforcevector fZero := [0,0,0,0,0,0];
    VAR clock c;
    VAR num fref;
    VAR num need;
    VAR num done := 0;
    VAR num s;
    VAR num confirmFrom := -1;
    VAR num confirmS := 0;
    VAR bool retared;
    VAR num result := 0;
    WaitTime 0.05;
    pStart := CRobT(\Tool:=tVrGripper \WObj:=wobjVrScene);
    fref := 0.5 * threshold;
    need := threshold;
    retared := unload;
    FCAct tVrGripper;
    FCSupvForce \Fx:=[-4 * threshold, 4 * threshold] \Fy:=[-4 * threshold, 4 * threshold] \Fz:=[-4 * threshold, 4 * threshold];
    FCSupvTCPSpeed vmax * 1.2;
    FCRefForce \Fx:=fref * rel.trans.x / dist \Fy:=fref * rel.trans.y / dist \Fz:=fref * rel.trans.z / dist;
    FCRefStart;
    IF unload THEN
      need := -0.8 * vrSignal(alpha, lever, fZero);
      IF need < 2 * threshold result := 2;
      IF need < threshold need := threshold;
    ENDIF
    f0 := FCGetForce(\Tool:=tVrGripper \ContactForce);
    ClkReset c;
    ClkStart c;
    WHILE result = 0 AND done < dist AND ClkRead(c) < timeout DO
      done := Distance(CPos(\Tool:=tVrGripper \WObj:=wobjVrScene), pStart.trans);
      IF done >= ramp THEN
        IF NOT retared THEN
          f0 := FCGetForce(\Tool:=tVrGripper \ContactForce);
          retared := TRUE;
        ENDIF
        s := vrSignal(alpha, lever, f0);
        IF s <= need THEN
          confirmFrom := -1;
        ELSEIF confirm <= 0 THEN
          result := 1;
        ELSEIF confirmFrom < 0 THEN
          confirmFrom := done;
          confirmS := s;
        ELSEIF done - confirmFrom >= confirm THEN
          IF s >= confirmS + 0.5 * need THEN
            result := 1;
          ELSE
            f0 := FCGetForce(\Tool:=tVrGripper \ContactForce);
            confirmFrom := -1;
          ENDIF
        ENDIF
      ENDIF
      WaitTime 0.004;
    ENDWHILE
    FCRefStop;
    FCDeact;
    RETURN result;
  ENDFUNC

  ! A guarded move under Force Control with its failure routine: retract along -M and retry,
  ! then abort. After an unload the robot moves on by `clear`; an unload too small to sense
  ! moves `unsensed` instead.
  PROC vrGuardedFC(num step, pose rel, num dist, num vmax, num timeout, num alpha{*}, num lever, num threshold, bool unload, num ramp, num confirm, pose clear, pose unsensed, pose back, num retries)
    VAR num attempt := 0;
    VAR num r;
    WHILE attempt <= retries DO
      r := vrSearchFC(rel, dist, vmax, timeout, alpha, lever, threshold, unload, ramp, confirm);
      IF r = 2 THEN
        TPWrite "ViRep: step " + NumToStr(step,0) + ": too little load to sense the release, moving the demonstrated travel";
        MoveL vrRelative(CRobT(\Tool:=tVrGripper \WObj:=wobjVrScene), unsensed), [vmax,30,5000,1000], fine, tVrGripper \WObj:=wobjVrScene;
        RETURN;
      ENDIF
      IF r = 1 THEN
        IF unload MoveL vrRelative(CRobT(\Tool:=tVrGripper \WObj:=wobjVrScene), clear), [vmax,30,5000,1000], fine, tVrGripper \WObj:=wobjVrScene;
        RETURN;
      ENDIF
      MoveL vrRelative(CRobT(\Tool:=tVrGripper \WObj:=wobjVrScene), back), [vmax,30,5000,1000], fine, tVrGripper \WObj:=wobjVrScene;
      attempt := attempt + 1;
    ENDWHILE
    vrAbort step, "the expected transition was not detected";
  ENDPROC
)";

std::string Speed(double v) { return "[" + Fixed(1000 * v, 1) + ",30,5000,1000]"; }

std::string Call(const Step& s, bool fc) {
  if (!Guarded(s)) {  // Through the demonstrated path: a straight line may cut through an obstacle.
    std::string out;
    for (const geometry::Pose& X : WithGoal(s)) {
      out += "    vrTransfer " + std::to_string(s.index) + ", " + RobTarget(X) + ", " + Speed(s.speed) + ";\n";
    }
    return out + "    vrZero;\n";
  }
  if (s.detect.rule == "turn") {
    return "    vrTurn " + std::to_string(s.index) + ", " + RapidPose(TurnRelative(s, 0.5)) + ", " +
           RapidPose(TurnRelative(s, 1.0)) + ", " + Speed(s.speed) + ";\n";
  }
  const geometry::Pose rel = SearchRelative(s);
  const auto along = [&](double d) { return RapidPose(AlongSearch(s, d)); };
  const bool unload = s.detect.rule == "unload";
  // The sensor box counts time; the FC library reads travel (mm).
  const std::string rule = fc ? Fixed(1000 * RampTravel(s), 2) + ", " + Fixed(1000 * s.detect.confirm_travel, 2)
                              : Fixed(RampTime(s), 3) + ", " + Fixed(s.detect.confirm_travel / s.speed, 3);
  const std::string common = Alpha(s.detect) + ", " + Fixed(s.detect.lever_length, 4) + ", " +
                             Fixed(s.detect.threshold, 3) + ", " + (unload ? "TRUE" : "FALSE") + ", " + rule + ", " +
                             along(unload ? s.detect.release_travel : 0.0) + ", " +
                             along(unload ? UnsensedReleaseTravel(s) : 0.0) + ", " + along(-s.on_fail.retract_distance) +
                             ", " + std::to_string(s.on_fail.retries) + ";\n";
  if (fc) {
    return "    vrGuardedFC " + std::to_string(s.index) + ", " + RapidPose(rel) + ", " +
           Fixed(1000 * rel.translation().norm(), 2) + ", " + Fixed(1000 * s.speed, 1) + ", " + Fixed(s.timeout, 3) +
           ", " + common;
  }
  return "    vrGuarded " + std::to_string(s.index) + ", " + RapidPose(rel) + ", " + Speed(s.speed) + ", " + common;
}

std::string Header(const std::vector<std::string>& header, bool fc) {
  std::string out;
  for (const std::string& line : header) out += "! " + line + "\n";
  out += "! units: mm, degrees, mm/s, N, N m (the IR's SI values converted)\n";
  if (fc) out += "! Force Control: collision detection and world zones are off while FC is active (see FCSupv*)\n";
  return out;
}

}  // namespace

std::vector<CodeFile> EmitRapid(const Program& program, const std::vector<std::string>& header, const std::string& name,
                                bool fc) {
  std::string main = Header(header, fc) + "MODULE " + name + "\n  PROC main()\n";
  // Force Control reads forces only after a calibration (where the program starts).
  if (fc) main += "    vrZero;\n";
  for (const Step& s : program.steps) {
    main += "    ! " + StepComment(s) + "\n";
    main += Call(s, fc);
  }
  main += "    TPWrite \"" + name + ": " + std::to_string(program.steps.size()) + " skills done\";\n";
  main += "  ENDPROC\nENDMODULE\n";
  std::string lib = Header(header, fc) + "MODULE VrSkillLib(SYSMODULE)\n  ! ---- ViRep skill library " +
                    std::string(fc ? "rapid-fc " : "rapid ") + kSkillLibraryVersion + " ----\n" + kCommon + "\n" +
                    (fc ? kForceControl : kSearch) + "ENDMODULE\n";
  return {{name + ".mod", main}, {"VrSkillLib.sys", lib}};
}

}  // namespace virep::program::internal
