#include "common/program/emit.h"

#include <cmath>
#include <cctype>
#include <cstdio>

#include <Eigen/Geometry>

namespace virep::program {

namespace {

struct TargetRow {
  Target target;
  const char* name;
  const char* controller;
};

constexpr TargetRow kTargets[] = {
    {Target::kUrscript, "urscript", "PolyScope 5.25 (e-Series)"},
    {Target::kRapid, "rapid", "RobotWare 6.15 (IRC5)"},
    {Target::kRapidFc, "rapid-fc", "RobotWare 6.15 (IRC5) with Force Control 3.x"},
    {Target::kKrl, "krl", "KSS 8.6 (KR C4)"},
    {Target::kJson, "json", "any (virep-program/1)"},
};

const TargetRow& Row(Target t) {
  for (const TargetRow& r : kTargets) {
    if (r.target == t) return r;
  }
  return kTargets[4];
}

// No force code without supervision: every guarded move has a threshold, a travel bound
// (ValidateProgram) and a timeout; an invalid transition is never turned into motion.
Status CheckExportable(const Program& program) {
  VIREP_RETURN_IF_ERROR(ValidateProgram(program));
  if (program.steps.empty()) return Status::InvalidArgument("the program has no steps");
  for (const Step& s : program.steps) {
    const std::string where = "steps[" + std::to_string(s.index) + "] (" + s.skill + ")";
    if (!s.valid) return Status::InvalidArgument(where + " is marked invalid: " + s.note);
    if (!(s.timeout > 0)) return Status::InvalidArgument(where + " has no timeout (re-analyse the demonstration)");
    if (internal::Guarded(s)) {
      if (!s.has_direction) return Status::InvalidArgument(where + " has no motion direction");
      if (!(s.detect.threshold > 0) || !std::isfinite(s.detect.threshold)) {
        return Status::InvalidArgument(where + " has no force threshold");
      }
    }
  }
  return Status::Ok();
}

const char* CommentPrefix(Target t) {
  switch (t) {
    case Target::kUrscript: return "# ";
    case Target::kRapid:
    case Target::kRapidFc: return "! ";
    case Target::kKrl: return "; ";
    case Target::kJson: return "// ";
  }
  return "# ";
}

}  // namespace

Result<Target> ParseTarget(std::string_view name) {
  for (const TargetRow& r : kTargets) {
    if (name == r.name) return r.target;
  }
  return Status::InvalidArgument("unknown target \"" + std::string(name.substr(0, 40)) +
                                 "\": expected urscript, rapid, rapid-fc, krl or json");
}

const char* TargetName(Target target) { return Row(target).name; }
const char* DefaultControllerVersion(Target target) { return Row(target).controller; }

std::string Artifact::Joined() const {
  if (files.size() == 1) return files[0].text;
  std::string out;
  for (const CodeFile& f : files) {
    out += std::string(CommentPrefix(target)) + "==== file: " + f.name + " ====\n";
    out += f.text;
  }
  return out;
}

Result<Artifact> Emit(const Program& program, Target target, const ExportInfo& info, const std::string& ir_json) {
  VIREP_RETURN_IF_ERROR(CheckExportable(program));
  if (target == Target::kRapid || target == Target::kRapidFc || target == Target::kKrl) {
    // Not silently dropped: a soft cable's confirmed detection exists in URScript and the IR only.
    for (const Step& s : program.steps) {
      if (s.detect.confirm_travel > 0) {
        return Status::InvalidArgument(std::string("step ") + std::to_string(s.index) + " (" + s.skill +
                                       ") confirms its contact over " + internal::Fixed(1000 * s.detect.confirm_travel, 1) +
                                       " mm (an elastic DLO's program), which the " + TargetName(target) +
                                       " skill library does not implement yet: export urscript or json");
      }
    }
  }
  Artifact a;
  a.target = target;
  a.controller_version = info.controller_version.empty() ? DefaultControllerVersion(target) : info.controller_version;
  a.skill_lib_version = target == Target::kJson ? "" : kSkillLibraryVersion;
  const std::vector<std::string> header = internal::HeaderLines(program, target, info, a.controller_version);
  const std::string name = internal::Identifier(info);
  switch (target) {
    case Target::kUrscript:
      a.files.push_back({name + ".script", internal::EmitUrscript(program, header, name)});
      break;
    case Target::kRapid:
    case Target::kRapidFc:
      a.files = internal::EmitRapid(program, header, name, target == Target::kRapidFc);
      break;
    case Target::kKrl:
      a.files = internal::EmitKrl(program, header, name);
      break;
    case Target::kJson:
      if (ir_json.empty()) return Status::InvalidArgument("the json target needs the IR text");
      // JSON has no comments: the IR carries its own provenance; the header travels in the
      // archive's artifact record.
      a.files.push_back({name + ".json", ir_json.back() == '\n' ? ir_json : ir_json + "\n"});
      break;
  }
  return a;
}

namespace internal {

std::string Fixed(double v, int decimals) {
  const int n = std::snprintf(nullptr, 0, "%.*f", decimals, v);
  std::string s(static_cast<size_t>(n), '\0');
  std::snprintf(s.data(), s.size() + 1, "%.*f", decimals, v);
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

std::vector<std::string> HeaderLines(const Program& program, Target target, const ExportInfo& info,
                                     const std::string& controller) {
  const Provenance& p = program.provenance;
  std::vector<std::string> h;
  h.push_back("Generated by ViRep from a demonstration - edit the demonstration, not this file.");
  h.push_back("program: " + (info.program.empty() ? std::string("(file)") : info.program) +
              (info.version > 0 ? " version " + std::to_string(info.version) : std::string()) + " \"" + program.name + "\"");
  h.push_back("scene: " + p.scene_name + " sha256 " + p.scene_sha256);
  h.push_back("demonstration: " + (info.demonstration.empty() ? p.demonstration : info.demonstration) + " sha256 " +
              p.demonstration_sha256 + " (" + std::to_string(p.samples) + " samples)");
  h.push_back("generator: " + p.generator + " " + p.generator_version + "; skill library " + TargetName(target) + " " +
              kSkillLibraryVersion);
  h.push_back("target: " + std::string(TargetName(target)) + " for " + controller);
  h.push_back("DLO: " + program.dlo.model + ", length " + Fixed(program.dlo.length, 4) + " m, radius " +
              Fixed(program.dlo.radius, 4) + " m, gripped at " + Fixed(program.dlo.grasp, 4) + " m");
  h.push_back("frames: poses are gripper TCP poses in the scene frame W (work object / base placeholder below);");
  h.push_back("  guarded moves go relative to the tool; force S = alpha . (F, M/lever) in the tool frame");
  return h;
}

std::string StepComment(const Step& s) {
  return "step " + std::to_string(s.index) + ": " + s.skill + "  " + s.from_state + " -> " + s.to_state +
         "  (demonstrated at t = " + Fixed(s.demo_time, 3) + " s)";
}

std::string Identifier(const ExportInfo& info) {
  std::string id = "virep_" + (info.program.empty() ? std::string("file") : info.program);
  if (info.version > 0) id += "_v" + std::to_string(info.version);
  for (char& c : id) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return id.substr(0, 24);  // KRL names: at most 24 characters.
}

double TurnTravel(const Step& step) { return SearchRelative(step).translation().norm(); }

std::vector<geometry::Pose> WithGoal(const Step& step) {
  std::vector<geometry::Pose> out = step.waypoints;
  out.push_back(step.goal);
  return out;
}

geometry::Pose TurnRelative(const Step& step, double fraction) {
  const Eigen::Matrix3d R_WT = step.approach.linear();
  const double angle = step.rotation_angle + std::copysign(step.turn_margin, step.rotation_angle);
  const Eigen::Vector3d& p = step.rotation_pivot_T;
  geometry::Pose rel = geometry::Pose::Identity();
  rel.linear() = Eigen::AngleAxisd(fraction * angle, R_WT.transpose() * step.rotation_axis_W).toRotationMatrix();
  rel.translation() = p - rel.linear() * p;
  return rel;
}

geometry::Pose SearchRelative(const Step& step) {
  if (step.has_rotation) return TurnRelative(step, 1.0);
  geometry::Pose rel = geometry::Pose::Identity();
  rel.translation() = step.approach.linear().transpose() * (step.max_travel * step.direction_W);
  return rel;
}

}  // namespace internal
}  // namespace virep::program
