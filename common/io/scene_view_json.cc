#include <cmath>

#include "common/io/internal/view_json.h"
#include "common/io/scene_io.h"

namespace virep::io {

namespace internal {

double ViewRound(double x, double unit) { return std::round(x / unit) * unit; }

Json ViewVector(const Eigen::Vector3d& v, double unit) {
  return Json::array({ViewRound(v.x(), unit), ViewRound(v.y(), unit), ViewRound(v.z(), unit)});
}

Json ViewPose(const geometry::Pose& X) {
  const auto q = geometry::QuaternionWxyz(X);
  Json jq = Json::array();
  for (double c : q) jq.push_back(ViewRound(c, kViewUnitless));
  return {{"p", ViewVector(X.translation(), kViewLength)}, {"q", jq}};
}

Json SceneViewJson(const world::Scene& scene, const std::string& sha) {
  Json objects = Json::array();
  for (const world::SceneObject& o : scene.objects()) {
    Json vertices = Json::array(), faces = Json::array();
    for (const auto& v : o.shape.vertices()) vertices.push_back(ViewVector(v, kViewLength));
    for (const auto& f : o.shape.faces()) faces.push_back(f.vertices);
    objects.push_back({{"id", o.id}, {"name", o.name}, {"group", o.group}, {"vertices", vertices}, {"faces", faces}});
  }
  const world::DloSpec& d = scene.dlo();
  return {{"name", scene.name()},
          {"sha256", sha},
          {"objects", objects},
          {"workspace",
           {{"lo", ViewVector(scene.workspace().lo, kViewLength)}, {"hi", ViewVector(scene.workspace().hi, kViewLength)}}},
          {"dlo", {{"model", d.model}, {"length", d.length}, {"radius", d.radius}, {"segments", d.segments}}}};
}

}  // namespace internal

std::string SceneViewToJson(const world::Scene& scene, const std::string& sha256) {
  return internal::SceneViewJson(scene, sha256).dump(-1, ' ', false, internal::Json::error_handler_t::replace);
}

}  // namespace virep::io
