#include "common/io/program_json.h"

#include <cstdint>
#include <limits>

#include "common/io/internal/json_util.h"

namespace virep::io {

using internal::CheckKeys;
using internal::Json;
using internal::PathError;

namespace {

// A required member `key` of `j`, read by `read` (one of the internal::Read* readers) at its path.
template <typename T, typename Read>
Status Required(const Json& j, const std::string& path, const char* key, Read read, T* out) {
  const std::string p = path + "." + key;
  if (!j.contains(key)) return PathError(p, "missing");
  Result<T> v = read(j[key], p);
  if (!v.ok()) return v.status();
  *out = *std::move(v);
  return Status::Ok();
}

Status Number(const Json& j, const std::string& path, const char* key, double* out) {
  return Required(j, path, key, internal::ReadNumber, out);
}
Status String(const Json& j, const std::string& path, const char* key, std::string* out) {
  return Required(j, path, key, internal::ReadString, out);
}
Status Vector(const Json& j, const std::string& path, const char* key, Eigen::Vector3d* out) {
  return Required(j, path, key, internal::ReadVector3, out);
}
Status PoseOf(const Json& j, const std::string& path, const char* key, geometry::Pose* out) {
  return Required(j, path, key, internal::ReadPose, out);
}

// An integer that fits I (an integer-valued double such as 1e3 is refused: the writer never
// writes one).
template <typename I>
Status Integer(const Json& j, const std::string& path, const char* key, I* out) {
  const std::string p = path + "." + key;
  if (!j.contains(key)) return PathError(p, "missing");
  if (!j[key].is_number_integer()) return PathError(p, "expected an integer");
  const double d = j[key].get<double>();
  if (d < static_cast<double>(std::numeric_limits<I>::min()) || d > static_cast<double>(std::numeric_limits<I>::max())) {
    return PathError(p, "out of range");
  }
  *out = static_cast<I>(j[key].get<std::int64_t>());
  return Status::Ok();
}

Status Bool(const Json& j, const std::string& path, const char* key, bool* out) {
  if (!j.contains(key) || !j[key].is_boolean()) return PathError(path + "." + key, "expected true or false");
  *out = j[key].get<bool>();
  return Status::Ok();
}

Result<program::FeatureRef> Feature(const Json& j, const std::string& path) {
  VIREP_RETURN_IF_ERROR(CheckKeys(j, path, {"object", "kind", "id"}));
  program::FeatureRef f;
  VIREP_RETURN_IF_ERROR(Integer(j, path, "object", &f.object_id));
  VIREP_RETURN_IF_ERROR(String(j, path, "kind", &f.kind));
  VIREP_RETURN_IF_ERROR(Integer(j, path, "id", &f.id));
  if (f.kind != "face" && f.kind != "edge" && f.kind != "vertex") return PathError(path + ".kind", "expected face, edge or vertex");
  return f;
}

Status Direction(const Json& j, const std::string& path, program::Step* s) {
  if (j.is_null()) return Status::Ok();
  VIREP_RETURN_IF_ERROR(CheckKeys(j, path, {"world", "feature"}));
  s->has_direction = true;
  VIREP_RETURN_IF_ERROR(Vector(j, path, "world", &s->direction_W));
  return Vector(j, path, "feature", &s->direction_F);
}

Status Rotation(const Json& j, const std::string& path, program::Step* s) {
  if (j.is_null()) return Status::Ok();
  VIREP_RETURN_IF_ERROR(CheckKeys(j, path, {"axis_world", "angle", "travel", "pivot_tool", "margin"}));
  if (j.contains("pivot_tool")) VIREP_RETURN_IF_ERROR(Vector(j, path, "pivot_tool", &s->rotation_pivot_T));
  if (j.contains("margin")) VIREP_RETURN_IF_ERROR(Number(j, path, "margin", &s->turn_margin));
  s->has_rotation = true;
  VIREP_RETURN_IF_ERROR(Vector(j, path, "axis_world", &s->rotation_axis_W));
  if (j.contains("travel")) VIREP_RETURN_IF_ERROR(Number(j, path, "travel", &s->rotation_travel));
  return Number(j, path, "angle", &s->rotation_angle);
}

Status FeatureFrame(const Json& j, const std::string& path, program::Step* s) {
  if (j.is_null()) return Status::Ok();
  VIREP_RETURN_IF_ERROR(CheckKeys(j, path, {"feature", "pose", "orientation"}));
  if (!j.contains("feature")) return PathError(path + ".feature", "missing");
  Result<program::FeatureRef> f = Feature(j["feature"], path + ".feature");
  if (!f.ok()) return f.status();
  s->frame_feature = *f;
  VIREP_RETURN_IF_ERROR(PoseOf(j, path, "pose", &s->X_WF));
  const std::string op = path + ".orientation";
  if (!j.contains("orientation") || !j["orientation"].is_array() || j["orientation"].size() != 4) {
    return PathError(op, "expected [w, x, y, z]");
  }
  for (size_t i = 0; i < 4; ++i) {
    Result<double> c = internal::ReadNumber(j["orientation"][i], op + "[" + std::to_string(i) + "]");
    if (!c.ok()) return c.status();
    s->orientation_F[i] = *c;
  }
  return Status::Ok();
}

Status Detect(const Json& j, const std::string& path, program::DetectSpec* d) {
  VIREP_RETURN_IF_ERROR(CheckKeys(j, path, {"alpha", "lever_length", "shape", "threshold", "rule", "abscissa", "source",
                                                 "release_travel", "confirm_travel"}));
  const std::string ap = path + ".alpha";
  if (!j.contains("alpha") || !j["alpha"].is_array() || j["alpha"].size() != 6) return PathError(ap, "expected 6 numbers");
  for (size_t i = 0; i < 6; ++i) {
    Result<double> c = internal::ReadNumber(j["alpha"][i], ap + "[" + std::to_string(i) + "]");
    if (!c.ok()) return c.status();
    d->alpha[i] = *c;
  }
  VIREP_RETURN_IF_ERROR(Number(j, path, "lever_length", &d->lever_length));
  VIREP_RETURN_IF_ERROR(String(j, path, "shape", &d->shape));
  if (d->shape != "kink" && d->shape != "step" && d->shape != "none") {
    return PathError(path + ".shape", "expected kink, step or none");
  }
  VIREP_RETURN_IF_ERROR(Number(j, path, "threshold", &d->threshold));
  if (j.contains("rule")) {
    VIREP_RETURN_IF_ERROR(String(j, path, "rule", &d->rule));
    if (d->rule != "rise" && d->rule != "unload" && d->rule != "turn" && d->rule != "none") {
      return PathError(path + ".rule", "expected rise, unload, turn or none");
    }
  } else {
    // Programs written before rules existed: what the generator of that time meant.
    d->rule = d->shape == "none" ? "none" : "rise";
  }
  // Written for "unload" rules since release travels were learned; before, the clearance.
  d->release_travel = program::kReleaseClearance;
  if (j.contains("release_travel")) VIREP_RETURN_IF_ERROR(Number(j, path, "release_travel", &d->release_travel));
  d->confirm_travel = 0.0;
  if (j.contains("confirm_travel")) VIREP_RETURN_IF_ERROR(Number(j, path, "confirm_travel", &d->confirm_travel));
  return String(j, path, "source", &d->source);
}

Status OnFail(const Json& j, const std::string& path, program::FailureRoutine* f) {
  VIREP_RETURN_IF_ERROR(CheckKeys(j, path, {"on_no_transition", "on_unexpected_state", "retract_distance", "retries", "then"}));
  VIREP_RETURN_IF_ERROR(String(j, path, "on_no_transition", &f->on_no_transition));
  VIREP_RETURN_IF_ERROR(String(j, path, "on_unexpected_state", &f->on_unexpected_state));
  VIREP_RETURN_IF_ERROR(Number(j, path, "retract_distance", &f->retract_distance));
  VIREP_RETURN_IF_ERROR(Integer(j, path, "retries", &f->retries));
  if (f->retries < 0 || f->retries > 100) return PathError(path + ".retries", "must be in [0, 100]");
  return String(j, path, "then", &f->then);
}

Result<program::Step> StepFrom(const Json& j, const std::string& path) {
  VIREP_RETURN_IF_ERROR(CheckKeys(j, path, {"index", "skill", "from", "via", "to", "demo", "goal", "approach", "waypoints", "direction",
                                            "rotation", "feature_frame", "speed", "max_travel", "timeout", "features", "detect",
                                            "on_fail", "valid", "note"}));
  program::Step s;
  VIREP_RETURN_IF_ERROR(Integer(j, path, "index", &s.index));
  VIREP_RETURN_IF_ERROR(String(j, path, "skill", &s.skill));
  VIREP_RETURN_IF_ERROR(String(j, path, "from", &s.from_state));
  if (j.contains("via") && !j["via"].is_null()) {
    std::string via;
    VIREP_RETURN_IF_ERROR(String(j, path, "via", &via));
    s.via_state = via;
  }
  VIREP_RETURN_IF_ERROR(String(j, path, "to", &s.to_state));
  if (!j.contains("demo")) return PathError(path + ".demo", "missing");
  VIREP_RETURN_IF_ERROR(CheckKeys(j["demo"], path + ".demo", {"sample", "t"}));
  VIREP_RETURN_IF_ERROR(Integer(j["demo"], path + ".demo", "sample", &s.demo_sample));
  VIREP_RETURN_IF_ERROR(Number(j["demo"], path + ".demo", "t", &s.demo_time));
  VIREP_RETURN_IF_ERROR(PoseOf(j, path, "goal", &s.goal));
  VIREP_RETURN_IF_ERROR(PoseOf(j, path, "approach", &s.approach));
  if (j.contains("waypoints")) {
    const std::string wp = path + ".waypoints";
    if (!j["waypoints"].is_array()) return PathError(wp, "expected an array of poses");
    if (j["waypoints"].size() > program::kMaxWaypoints) {
      return PathError(wp, "more than " + std::to_string(program::kMaxWaypoints) + " poses");
    }
    for (size_t i = 0; i < j["waypoints"].size(); ++i) {
      Result<geometry::Pose> X = internal::ReadPose(j["waypoints"][i], wp + "[" + std::to_string(i) + "]");
      if (!X.ok()) return X.status();
      s.waypoints.push_back(*X);
    }
  }
  for (const char* key : {"direction", "rotation", "feature_frame"}) {
    if (!j.contains(key)) return PathError(path + "." + key, "missing (null when absent)");
  }
  VIREP_RETURN_IF_ERROR(Direction(j["direction"], path + ".direction", &s));
  VIREP_RETURN_IF_ERROR(Rotation(j["rotation"], path + ".rotation", &s));
  VIREP_RETURN_IF_ERROR(FeatureFrame(j["feature_frame"], path + ".feature_frame", &s));
  VIREP_RETURN_IF_ERROR(Number(j, path, "speed", &s.speed));
  VIREP_RETURN_IF_ERROR(Number(j, path, "max_travel", &s.max_travel));
  if (j.contains("timeout")) VIREP_RETURN_IF_ERROR(Number(j, path, "timeout", &s.timeout));
  if (!j.contains("features") || !j["features"].is_array()) return PathError(path + ".features", "expected an array");
  for (size_t i = 0; i < j["features"].size(); ++i) {
    Result<program::FeatureRef> f = Feature(j["features"][i], path + ".features[" + std::to_string(i) + "]");
    if (!f.ok()) return f.status();
    s.features.push_back(*f);
  }
  for (const char* key : {"detect", "on_fail"}) {
    if (!j.contains(key)) return PathError(path + "." + key, "missing");
  }
  VIREP_RETURN_IF_ERROR(Detect(j["detect"], path + ".detect", &s.detect));
  VIREP_RETURN_IF_ERROR(OnFail(j["on_fail"], path + ".on_fail", &s.on_fail));
  VIREP_RETURN_IF_ERROR(Bool(j, path, "valid", &s.valid));
  if (j.contains("note")) VIREP_RETURN_IF_ERROR(String(j, path, "note", &s.note));
  return s;
}

Status Provenance(const Json& j, const std::string& path, program::Provenance* p) {
  VIREP_RETURN_IF_ERROR(CheckKeys(j, path, {"scene", "demonstration", "generator", "parameters"}));
  for (const char* key : {"scene", "demonstration", "generator", "parameters"}) {
    if (!j.contains(key) || !j[key].is_object()) return PathError(path + "." + key, "expected an object");
  }
  const Json& sc = j["scene"];
  VIREP_RETURN_IF_ERROR(CheckKeys(sc, path + ".scene", {"name", "sha256"}));
  VIREP_RETURN_IF_ERROR(String(sc, path + ".scene", "name", &p->scene_name));
  VIREP_RETURN_IF_ERROR(String(sc, path + ".scene", "sha256", &p->scene_sha256));
  const Json& d = j["demonstration"];
  VIREP_RETURN_IF_ERROR(CheckKeys(d, path + ".demonstration", {"source", "sha256", "samples"}));
  VIREP_RETURN_IF_ERROR(String(d, path + ".demonstration", "source", &p->demonstration));
  VIREP_RETURN_IF_ERROR(String(d, path + ".demonstration", "sha256", &p->demonstration_sha256));
  VIREP_RETURN_IF_ERROR(Integer(d, path + ".demonstration", "samples", &p->samples));
  const Json& g = j["generator"];
  VIREP_RETURN_IF_ERROR(CheckKeys(g, path + ".generator", {"name", "version"}));
  VIREP_RETURN_IF_ERROR(String(g, path + ".generator", "name", &p->generator));
  VIREP_RETURN_IF_ERROR(String(g, path + ".generator", "version", &p->generator_version));
  for (const auto& [key, value] : j["parameters"].items()) {
    Result<double> v = internal::ReadNumber(value, path + ".parameters." + key);
    if (!v.ok()) return v.status();
    p->parameters[key] = *v;
  }
  return Status::Ok();
}

Result<program::Program> ProgramFrom(const Json& root) {
  VIREP_RETURN_IF_ERROR(CheckKeys(root, "$", {"format", "name", "units", "provenance", "dlo", "steps"}));
  if (!root.contains("format") || root["format"] != program::kFormat) {
    return PathError("$.format", std::string("expected \"") + program::kFormat + "\"");
  }
  program::Program p;
  VIREP_RETURN_IF_ERROR(String(root, "$", "name", &p.name));
  if (!root.contains("provenance")) return PathError("$.provenance", "missing");
  VIREP_RETURN_IF_ERROR(Provenance(root["provenance"], "$.provenance", &p.provenance));
  if (!root.contains("dlo")) return PathError("$.dlo", "missing");
  const Json& d = root["dlo"];
  VIREP_RETURN_IF_ERROR(CheckKeys(d, "$.dlo", {"model", "length", "radius", "grasp"}));
  VIREP_RETURN_IF_ERROR(String(d, "$.dlo", "model", &p.dlo.model));
  VIREP_RETURN_IF_ERROR(Number(d, "$.dlo", "length", &p.dlo.length));
  VIREP_RETURN_IF_ERROR(Number(d, "$.dlo", "radius", &p.dlo.radius));
  VIREP_RETURN_IF_ERROR(Number(d, "$.dlo", "grasp", &p.dlo.grasp));
  if (!root.contains("steps") || !root["steps"].is_array()) return PathError("$.steps", "expected an array");
  if (root["steps"].size() > 10000) return PathError("$.steps", "more than 10000 steps");
  for (size_t i = 0; i < root["steps"].size(); ++i) {
    Result<program::Step> s = StepFrom(root["steps"][i], "$.steps[" + std::to_string(i) + "]");
    if (!s.ok()) return s.status();
    p.steps.push_back(*std::move(s));
  }
  if (Status v = program::ValidateProgram(p); !v.ok()) return Status::InvalidArgument("$: " + v.message());
  return p;
}

}  // namespace

Result<program::Program> ProgramFromJson(std::string_view text, const std::string& source) {
  return internal::ParseWith<program::Program>(text, source, 64u << 20, ProgramFrom);
}

}  // namespace virep::io
