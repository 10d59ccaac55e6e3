#include "storage/archive_json.h"

#include <nlohmann/json.hpp>

namespace virep::storage {

namespace {
using Json = nlohmann::json;

// Text from the archive is stored verbatim; JSON needs UTF-8, so invalid bytes are replaced
// when dumping (the human output prints them as stored).
std::string Dump(const Json& j) { return j.dump(2, ' ', false, Json::error_handler_t::replace); }

// Stored JSON text nests as an object; anything else is kept as a string.
Json NestedOrText(const std::string& text) {
  Json j = Json::parse(text, nullptr, false);
  return j.is_discarded() ? Json(text) : j;
}

Json DemoJson(const DemoInfo& d) {
  return Json{{"id", d.id},
              {"scene", {{"id", d.scene_id}, {"name", d.scene_name}, {"sha256", d.scene_sha256}}},
              {"operator", d.operator_name},
              {"started", d.started},
              {"ended", d.ended ? Json(*d.ended) : Json(nullptr)},
              {"status", ToString(d.status)},
              {"samples", d.num_samples},
              {"notes", d.notes},
              {"source", d.source},
              {"tags", d.tags},
              {"parameters", NestedOrText(d.parameters)}};
}

Json ProgramMeta(const ProgramRecord& p) {
  return Json{{"id", p.id},
              {"demonstration", p.demonstration_id},
              {"version", p.version},
              {"status", ToString(p.status)},
              {"parent", p.parent_id ? Json(*p.parent_id) : Json(nullptr)},
              {"sha256", p.sha256},
              {"generator_version", p.generator_version},
              {"created", p.created},
              {"parameters", NestedOrText(p.parameters)}};
}
}  // namespace

std::string DemoListToJson(const std::vector<DemoInfo>& demos) {
  Json a = Json::array();
  for (const auto& d : demos) a.push_back(DemoJson(d));
  return Dump(Json{{"format", "virep-archive-list/1"}, {"demonstrations", a}});
}

std::string DemoShowToJson(const DemoInfo& demo, const std::vector<RunRow>& runs,
                           const std::vector<ProgramRecord>& programs) {
  Json j = DemoJson(demo);
  Json r = Json::array();
  for (const auto& run : runs) {
    r.push_back({{"first", run.first}, {"last", run.last}, {"state", run.state}, {"stable", run.stable},
                 {"undone_frames", run.undone}, {"rejected_poses", run.rejected}});
  }
  j["runs"] = r;
  Json p = Json::array();
  for (const auto& prog : programs) p.push_back(ProgramMeta(prog));
  j["programs"] = p;
  return Dump(j);
}

std::string ProgramListToJson(const std::vector<ProgramRecord>& programs) {
  Json a = Json::array();
  for (const auto& p : programs) a.push_back(ProgramMeta(p));
  return Dump(Json{{"format", "virep-program-list/1"}, {"programs", a}});
}

std::string ProgramShowToJson(const ProgramRecord& program, const std::vector<StatusChange>& history,
                              const std::vector<ArtifactRecord>& artifacts,
                              const std::vector<SimulationRecord>& simulations) {
  Json j = ProgramMeta(program);
  j["ir"] = NestedOrText(program.ir_json);
  Json h = Json::array();
  for (const StatusChange& c : history) {
    h.push_back({{"from", ToString(c.from)}, {"to", ToString(c.to)}, {"actor", c.actor}, {"at", c.at}});
  }
  j["status_history"] = std::move(h);
  Json exports = Json::array();
  for (const ArtifactRecord& a : artifacts) {
    exports.push_back({{"id", a.id}, {"target", a.target}, {"controller_version", a.controller_version},
                       {"skill_lib_version", a.skill_lib_version}, {"sha256", a.sha256},
                       {"bytes", a.code.size()}, {"at", a.created}, {"actor", a.actor}});
  }
  j["exports"] = std::move(exports);
  Json sims = Json::array();
  for (const SimulationRecord& r : simulations) {
    sims.push_back({{"id", r.id}, {"scene_sha256", r.scene_sha256}, {"perturbation", r.perturbation},
                    {"success", r.success}, {"final_state", r.final_state}, {"failure", r.failure},
                    {"at", r.created}, {"actor", r.actor}});
  }
  j["simulations"] = std::move(sims);
  return Dump(j);
}

}  // namespace virep::storage
