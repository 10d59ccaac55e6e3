#include "common/io/analysis_json.h"

#include "common/io/internal/json_util.h"

namespace virep::io {

using internal::Json;
using internal::PoseToJson;
using internal::Vector3ToJson;

namespace {

Json FeatureToJson(const program::FeatureRef& f) {
  return Json{{"object", f.object_id}, {"kind", f.kind}, {"id", f.id}};
}

Json StepToJson(const program::Step& s) {
  Json j;
  j["index"] = s.index;
  j["skill"] = s.skill;
  j["from"] = s.from_state;
  j["via"] = s.via_state ? Json(*s.via_state) : Json(nullptr);
  j["to"] = s.to_state;
  j["demo"] = {{"sample", s.demo_sample}, {"t", s.demo_time}};
  j["goal"] = PoseToJson(s.goal);
  j["approach"] = PoseToJson(s.approach);
  if (!s.waypoints.empty()) {
    Json w = Json::array();
    for (const auto& X : s.waypoints) w.push_back(PoseToJson(X));
    j["waypoints"] = std::move(w);
  }
  j["direction"] = s.has_direction
                       ? Json{{"world", Vector3ToJson(s.direction_W)},
                              {"feature", Vector3ToJson(s.direction_F)}}
                       : Json(nullptr);
  j["rotation"] = s.has_rotation ? Json{{"axis_world", Vector3ToJson(s.rotation_axis_W)},
                                        {"angle", s.rotation_angle},
                                        {"travel", s.rotation_travel},
                                        {"pivot_tool", Vector3ToJson(s.rotation_pivot_T)},
                                        {"margin", s.turn_margin}}
                                 : Json(nullptr);
  if (s.frame_feature) {
    j["feature_frame"] = {{"feature", FeatureToJson(*s.frame_feature)},
                          {"pose", PoseToJson(s.X_WF)},
                          {"orientation", Json::array({s.orientation_F[0], s.orientation_F[1],
                                                       s.orientation_F[2], s.orientation_F[3]})}};
  } else {
    j["feature_frame"] = nullptr;
  }
  j["speed"] = s.speed;
  j["max_travel"] = s.max_travel;
  j["timeout"] = s.timeout;
  Json features = Json::array();
  for (const auto& f : s.features) features.push_back(FeatureToJson(f));
  j["features"] = features;
  j["detect"] = {{"alpha", s.detect.alpha},       {"lever_length", s.detect.lever_length},
                 {"shape", s.detect.shape},       {"threshold", s.detect.threshold}, {"rule", s.detect.rule},
                 {"abscissa", "travelled_distance"}, {"source", s.detect.source}};
  if (s.detect.rule == "unload") j["detect"]["release_travel"] = s.detect.release_travel;
  if (s.detect.confirm_travel > 0) j["detect"]["confirm_travel"] = s.detect.confirm_travel;
  j["on_fail"] = {{"on_no_transition", s.on_fail.on_no_transition},
                  {"on_unexpected_state", s.on_fail.on_unexpected_state},
                  {"retract_distance", s.on_fail.retract_distance},
                  {"retries", s.on_fail.retries},
                  {"then", s.on_fail.then}};
  j["valid"] = s.valid;
  if (!s.note.empty()) j["note"] = s.note;
  return j;
}

Json ProgramJson(const program::Program& p) {
  Json steps = Json::array();
  for (const auto& s : p.steps) steps.push_back(StepToJson(s));
  Json params = Json::object();
  for (const auto& [k, v] : p.provenance.parameters) params[k] = v;
  return Json{{"format", program::kFormat},
              {"name", p.name},
              {"units", "SI (m, s, rad, N); poses are gripper poses in the scene's world frame"},
              {"provenance",
               {{"scene", {{"name", p.provenance.scene_name}, {"sha256", p.provenance.scene_sha256}}},
                {"demonstration",
                 {{"source", p.provenance.demonstration},
                  {"sha256", p.provenance.demonstration_sha256},
                  {"samples", p.provenance.samples}}},
                {"generator",
                 {{"name", p.provenance.generator}, {"version", p.provenance.generator_version}}},
                {"parameters", params}}},
              {"dlo",
               {{"model", p.dlo.model},
                {"length", p.dlo.length},
                {"radius", p.dlo.radius},
                {"grasp", p.dlo.grasp}}},
              {"steps", steps}};
}

}  // namespace

std::string ProgramToJson(const program::Program& program, int indent) {
  return ProgramJson(program).dump(indent, ' ', false, Json::error_handler_t::replace);
}

namespace internal {
Json AnalysisJson(const teach::AnalysisResult& r, bool per_sample) {
  Json runs = Json::array();
  for (const auto& run : r.runs) {
    runs.push_back(
        {{"first", run.first}, {"last", run.last}, {"state", run.state.ToString()}, {"stable", run.stable},
         {"undone_frames", run.undone}, {"rejected_poses", run.rejected}});
  }
  Json transitions = Json::array();
  for (const auto& t : r.transitions) {
    Json changes = Json::array();
    for (const auto& c : t.changes) {
      const auto cls = [](const auto& k) { return k ? Json(contact::ClassName(k->cls)) : Json(nullptr); };
      const auto feature = [](const auto& k) {
        return k && k->feature >= 0 ? Json(k->feature) : Json(nullptr);
      };
      changes.push_back({{"object", c.object_id},
                         {"before", cls(c.before)},
                         {"after", cls(c.after)},
                         {"before_feature", feature(c.before)},
                         {"after_feature", feature(c.after)}});
    }
    Json jt = {{"from", t.from.ToString()},
               {"via", t.via ? Json(t.via->ToString()) : Json(nullptr)},
               {"to", t.to.ToString()},
               {"first", t.first},
               {"to_first", t.to_first},
               {"skill", t.skill},
               {"valid", t.valid},
               {"changes", changes}};
    if (!t.note.empty()) jt["note"] = t.note;
    transitions.push_back(jt);
  }
  Json j = {{"format", "virep-analysis/1"},
            {"samples", r.samples},
            {"runs", runs},
            {"transitions", transitions},
            {"program", ProgramJson(r.program)},
            {"health", {{"steps", r.health.steps},
                        {"undone_frames", r.health.recovered},
                        {"unsettled_frames", r.health.unsettled},
                        {"rejected_poses", r.health.input_rejected},
                        {"force_clamped", r.health.force_clamped}}},
            {"warnings", r.warnings}};
  if (per_sample) j["states"] = r.states;
  return j;
}
}  // namespace internal

std::string AnalysisToJson(const teach::AnalysisResult& r, bool per_sample) {
  return internal::AnalysisJson(r, per_sample).dump(-1, ' ', false, Json::error_handler_t::replace);
}

}  // namespace virep::io

namespace virep::io {

std::string SimulationToJson(const std::vector<teach::SimFrame>& frames) {
  Json out = Json::array();
  for (const auto& f : frames) {
    Json nodes = Json::array();
    for (const auto& p : f.nodes) nodes.push_back(Vector3ToJson(p));
    Json jf = {{"index", f.index},
               {"t", f.t},
               {"nodes", nodes},
               {"gripper", PoseToJson(f.X_WG)},
               {"wrench", {{"force", Vector3ToJson(f.wrench.force)}, {"torque", Vector3ToJson(f.wrench.torque)}}},
               {"contacts", f.contacts}};
    if (f.recovered) jf["recovered"] = true;
    if (f.unsettled) jf["contacts_unsettled"] = true;
    out.push_back(jf);
  }
  return Json{{"format", "virep-simulation/1"}, {"frames", out}}.dump();
}

}  // namespace virep::io
