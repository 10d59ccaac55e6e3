#include "common/io/review_json.h"

#include <cmath>

#include "common/io/internal/json_util.h"

namespace virep::io {

using internal::Json;

namespace {

double Round(double x, double unit) { return std::round(x / unit) * unit; }

Json Vec(const Eigen::Vector3d& v, double unit) {
  return Json::array({Round(v.x(), unit), Round(v.y(), unit), Round(v.z(), unit)});
}

constexpr double kLength = 1e-5, kForce = 1e-4, kUnitless = 1e-6;

Json PoseJson(const geometry::Pose& X) {
  const auto q = geometry::QuaternionWxyz(X);
  return {{"p", Vec(X.translation(), kLength)},
          {"q", Json::array({Round(q[0], kUnitless), Round(q[1], kUnitless), Round(q[2], kUnitless),
                             Round(q[3], kUnitless)})}};
}

Json SceneJson(const world::Scene& scene, const std::string& sha) {
  Json objects = Json::array();
  for (const world::SceneObject& o : scene.objects()) {
    Json vertices = Json::array(), faces = Json::array();
    for (const auto& v : o.shape.vertices()) vertices.push_back(Vec(v, kLength));
    for (const auto& f : o.shape.faces()) faces.push_back(f.vertices);
    objects.push_back({{"id", o.id}, {"name", o.name}, {"group", o.group}, {"vertices", vertices}, {"faces", faces}});
  }
  const world::DloSpec& d = scene.dlo();
  return {{"name", scene.name()},
          {"sha256", sha},
          {"objects", objects},
          {"workspace", {{"lo", Vec(scene.workspace().lo, kLength)}, {"hi", Vec(scene.workspace().hi, kLength)}}},
          {"dlo", {{"model", d.model}, {"length", d.length}, {"radius", d.radius}, {"segments", d.segments}}}};
}

Json FrameJson(const teach::ViewFrame& f) {
  Json nodes = Json::array(), contacts = Json::array();
  for (const auto& p : f.nodes) nodes.push_back(Vec(p, kLength));
  for (const auto& c : f.contacts) {
    contacts.push_back({{"p", Vec(c.p_W, kLength)},
                        {"n", Vec(c.n_W, kUnitless)},
                        {"class", contact::ClassName(c.cls)},
                        {"object", c.object_id}});
  }
  return {{"sample", f.index}, {"t", Round(f.t, kUnitless)}, {"nodes", nodes}, {"gripper", PoseJson(f.X_WG)},
          {"device", PoseJson(f.X_WD)}, {"force", Vec(f.force, kForce)}, {"contacts", contacts},
          {"state", f.state}};
}

}  // namespace

std::string ReviewToJson(const world::Scene& scene, const teach::Review& review, const ReviewSource& source) {
  Json frames = Json::array(), force = Json::array();
  for (const auto& f : review.frames) frames.push_back(FrameJson(f));
  for (size_t i = 0; i < review.force_t.size(); ++i) {
    force.push_back(Json::array({Round(review.force_t[i], kUnitless), Round(review.force_norm[i], kForce)}));
  }
  const Json j = {{"format", "virep-review/1"},
                  {"demo", source.demo},
                  {"scene", SceneJson(scene, source.scene_sha256)},
                  {"frame_period", review.frame_period},
                  {"frames", frames},
                  {"force", force},
                  {"analysis", internal::AnalysisJson(review.analysis, true)}};
  return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

}  // namespace virep::io
